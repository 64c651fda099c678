// Small planar geometry and wrench helpers shared by the planner's sources.
#pragma once

#include "exemplar/regions.hpp"

#include <cmath>
#include <vector>

namespace exemplar {

inline double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double polygon_area(const std::vector<Vec2>& v);      // signed, > 0 when counter-clockwise
Vec2 polygon_centroid(const std::vector<Vec2>& v);    // area centroid

// World "up" seen in the object frame at orientation theta.
inline Vec2 up(double theta) { return Vec2(std::sin(theta), std::cos(theta)); }

// The spec's wrench of force f at point p on object `obj`: [f, ((p - c) x f) / ell].
inline Vec3 wrench(const Object& obj, const Vec2& p, const Vec2& f) {
  return Vec3(f.x(), f.y(), cross2(p - obj.com, f) / obj.ell);
}

// A contact (point, inward unit normal, friction) and its pyramid edge wrenches,
// in the spec's order: n + mu t, n - mu t (one edge, n, when mu == 0).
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
