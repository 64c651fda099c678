// Table: the slab geometry from the scene (its top is also used directly by the
// box-table contacts, which need only the height and the extent).
#include "table.hpp"

namespace exemplar::sim {

TableTop table_from_scene(const Scene& scene) {
  TableTop t;
  t.height = scene.table_height;
  t.lo = Eigen::Vector2d(scene.pivot.x() - 0.25, scene.pivot.y() - 0.70);
  t.hi = Eigen::Vector2d(scene.pivot.x() + 0.45, scene.pivot.y() + 0.70);
  return t;
}

Table::Table(const Scene& scene) : top_(table_from_scene(scene)) {
  const Eigen::Vector2d size = top_.hi - top_.lo, mid = 0.5 * (top_.hi + top_.lo);
  geom_ = dCreateBox(nullptr, size.x(), size.y(), kThickness);
  dGeomSetPosition(geom_, mid.x(), mid.y(), top_.height - 0.5 * kThickness);
}

Table::~Table() { dGeomDestroy(geom_); }

}  // namespace exemplar::sim
