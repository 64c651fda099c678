// Planar polygon measures: signed area and area centroid.
#include "exemplar/common/geometry.hpp"

namespace exemplar {

double polygon_area(const std::vector<Vec2>& v) {
  double a = 0;
  for (size_t i = 0; i < v.size(); ++i) a += cross2(v[i], v[(i + 1) % v.size()]);
  return 0.5 * a;
}

Vec2 polygon_centroid(const std::vector<Vec2>& v) {
  // Shoelace centroid about the first vertex (better conditioned far from the origin).
  const Vec2 o = v[0];
  double a = 0;
  Vec2 c = Vec2::Zero();
  for (size_t i = 0; i < v.size(); ++i) {
    const Vec2 p = v[i] - o, q = v[(i + 1) % v.size()] - o;
    const double w = cross2(p, q);
    a += w;
    c += w * (p + q);
  }
  return o + c / (3.0 * a);
}

}  // namespace exemplar
