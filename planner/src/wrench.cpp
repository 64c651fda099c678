// The contact wrench constructions of docs/planar-regions.md: a point
// contact's friction-pyramid edge wrenches, and the affine wrench of a contact
// sliding along one edge.
#include "wrench.hpp"

namespace exemplar {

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
