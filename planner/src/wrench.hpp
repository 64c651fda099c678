// Contact wrenches of the region planner (docs/planar-regions.md): the wrench
// of a force at a point of an object, a point contact's friction pyramid, and
// the wrench of a contact along one edge, affine in (u, sigma).
#pragma once

#include "exemplar/common/geometry.hpp"
#include "exemplar/common/object.hpp"

#include <vector>

namespace exemplar {

// The wrench of force f at point p on object `obj`: [f, ((p - c) x f) / ell].
inline Vec3 wrench(const Object& obj, const Vec2& p, const Vec2& f) {
  return Vec3(f.x(), f.y(), cross2(p - obj.com, f) / obj.ell);
}

// A contact (point, inward unit normal, friction) and its pyramid edge wrenches,
// in this order: n + mu t, n - mu t (one edge, n, when mu == 0).
struct PointContact {
  Vec2 p;
  Vec2 n;
  double mu;
};
std::vector<Vec3> pyramid_wrenches(const Object& obj, const PointContact& c);

// The candidate wrench of a contact on one edge is affine in (u, sigma):
//   w(u, sigma) = a + u b + sigma s,   u in [0, 1], sigma in [-1, 1]
// (force n + sigma mu t at p(u)); the u*sigma term vanishes because the edge
// direction is parallel to t. With mu == 0, s is zero.
struct EdgeWrench {
  Vec3 a, b, s;
  Vec3 at(double u, double sigma) const { return a + u * b + sigma * s; }
};
EdgeWrench edge_wrench(const Object& obj, int edge, double mu);

// The ground contact at the pivot of `obj` at orientation theta.
inline PointContact ground_contact(const Object& obj, double theta, double mu) {
  return PointContact{obj.pivot(), up(theta), mu};
}

}  // namespace exemplar
