// Planar polygon measures and the contact wrench constructions of the spec.
#include "geometry.hpp"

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

std::vector<Vec3> pyramid_wrenches(const Object& obj, const PointContact& c) {
  if (c.mu == 0.0) return {wrench(obj, c.p, c.n)};
  const Vec2 t(-c.n.y(), c.n.x());
  return {wrench(obj, c.p, c.n + c.mu * t), wrench(obj, c.p, c.n - c.mu * t)};
}

EdgeWrench edge_wrench(const Object& obj, int edge, double mu) {
  const Vec2 v = obj.edge_start(edge), e = obj.edge_vector(edge), n = obj.inward_normal(edge);
  const Vec2 t(-n.y(), n.x());
  EdgeWrench w;
  w.a = wrench(obj, v, n);
  w.b = Vec3(0, 0, cross2(e, n) / obj.ell);
  w.s = Vec3(mu * t.x(), mu * t.y(), mu * cross2(v - obj.com, t) / obj.ell);
  return w;
}

}  // namespace exemplar
