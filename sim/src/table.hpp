// The table: a static slab whose top is at the scene's table height, in front
// of the robot under the box. Its size is fixed relative to the scene's pivot:
// from 0.25 m on the robot's side of the pivot to 0.45 m beyond it along x,
// and 0.70 m to either side of it along y, 0.05 m thick.
#pragma once

#include "exemplar/common/scene.hpp"

#include <ode/ode.h>

#include <Eigen/Core>

namespace exemplar::sim {

struct TableTop {
  double height = 0;                     // world z of the top
  Eigen::Vector2d lo = Eigen::Vector2d::Zero(), hi = Eigen::Vector2d::Zero();  // world x, y extent
  bool contains(double x, double y) const { return x >= lo.x() && x <= hi.x() && y >= lo.y() && y <= hi.y(); }
};

TableTop table_from_scene(const Scene& scene);

class Table {
 public:
  explicit Table(const Scene& scene);
  ~Table();
  Table(const Table&) = delete;
  Table& operator=(const Table&) = delete;

  const TableTop& top() const { return top_; }
  dGeomID geom() const { return geom_; }  // the slab, for the robot's links
  static constexpr double kThickness = 0.05;

 private:
  TableTop top_;
  dGeomID geom_ = nullptr;
};

}  // namespace exemplar::sim
