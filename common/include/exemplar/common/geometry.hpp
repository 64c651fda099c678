// Small planar geometry: the vector types, the 2-D cross product, polygon
// area and centroid, and world "up" in a rotated object's frame.
#pragma once

#include <Eigen/Core>

#include <cmath>
#include <vector>

namespace exemplar {

using Vec2 = Eigen::Vector2d;
using Vec3 = Eigen::Vector3d;

inline double cross2(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

double polygon_area(const std::vector<Vec2>& v);      // signed, > 0 when counter-clockwise
Vec2 polygon_centroid(const std::vector<Vec2>& v);    // area centroid

// World "up" seen in the object frame at orientation theta.
inline Vec2 up(double theta) { return Vec2(std::sin(theta), std::cos(theta)); }

// Rotation by theta.
inline Vec2 rotate(const Vec2& v, double theta) {
  const double c = std::cos(theta), s = std::sin(theta);
  return Vec2(c * v.x() - s * v.y(), s * v.x() + c * v.y());
}

}  // namespace exemplar
