// The target object as a rigid body: its planar convex polygon extruded by its
// depth along the tumble axis, centred on the polygon's plane, with the
// target's mass and centre of mass. Everything here is in the object frame:
// origin at the COM, x and y the polygon's planar axes, z the tumble axis.
#pragma once

#include "exemplar/common/demonstration.hpp"

#include <Eigen/Core>

#include <vector>

namespace exemplar::sim {

struct BoxPrism {
  std::vector<Eigen::Vector2d> polygon;  // CCW vertices relative to the COM
  std::vector<Eigen::Vector2d> normals;  // outward unit normal of edge i (vertex i to i+1)
  std::vector<double> offsets;           // normals[i] . p <= offsets[i] inside
  double depth = 0;                      // m, along z, from -depth/2 to +depth/2
  double mass = 0;                       // kg
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM
  Eigen::Vector2d pivot = Eigen::Vector2d::Zero();    // pivot vertex, relative to the COM
  Eigen::Vector2d com = Eigen::Vector2d::Zero();      // the COM in the target's own coordinates
  int pivot_index = 0;

  // The 2n corners: (polygon[i], -depth/2) for i < n, then (polygon[i], +depth/2).
  std::vector<Eigen::Vector3d> corners() const;
};

// Uniform density over the polygon, shifted so that the COM is the target's
// (when the target gives a COM off the centroid, the inertia is that of the
// uniform prism about that point). `mass` > 0 overrides the target's.
BoxPrism make_box_prism(const Body& body, double mass = 0);

}  // namespace exemplar::sim
