// The box in ODE: a rigid body at the prism's COM, a convex geom of the prism
// (for contacts with the robot's arms and torso), its placement on the table
// from scene + scenario, and the quantities the sensors report: the pivot-edge
// midpoint and theta, the rotation about the tumble axis, CCW from rest.
#pragma once

#include "box_prism.hpp"
#include "exemplar/common/scene.hpp"

#include <ode/ode.h>

#include <Eigen/Geometry>

#include <vector>

namespace exemplar::sim {

struct BoxPlacement {
  double along = 0;   // m, pivot moved along the scene's plane_x (the tumble plane's x)
  double across = 0;  // m, pivot moved along the scene's tumble axis
  double yaw = 0;     // rad, rotation about up through the pivot
  double theta = 0;   // rad, initial tilt about the pivot edge, CCW (the tumble direction)
};

// The COM pose of the box resting on the table top: the pivot vertex at the
// scene's pivot (moved by along/across), planar x along plane_x, planar y up,
// z along the tumble axis, then yawed and tilted about the pivot; lifted so
// that its lowest corner touches the table.
Eigen::Isometry3d box_rest_pose(const Scene& scene, const BoxPrism& prism, const BoxPlacement& placement);

// theta of an orientation (object frame -> world): the rotation about the
// box's own tumble axis (its z), CCW from resting, i.e. the angle of its planar
// x axis above the horizontal direction up x z (the scene's plane_x when the
// box is not yawed). Out-of-plane tilts are ignored, as in the paper.
double box_theta(const Scene& scene, const Eigen::Matrix3d& orientation);

class BoxBody {
 public:
  BoxBody(dWorldID world, const BoxPrism& prism, const Scene& scene, const Eigen::Isometry3d& pose);
  ~BoxBody();
  BoxBody(const BoxBody&) = delete;
  BoxBody& operator=(const BoxBody&) = delete;

  dBodyID body() const { return body_; }
  dGeomID geom() const { return geom_; }
  const BoxPrism& prism() const { return prism_; }

  Eigen::Isometry3d pose() const;  // object frame (at the COM) -> world
  Eigen::Vector3d linear_velocity() const;
  Eigen::Vector3d angular_velocity() const;  // world
  Eigen::Vector3d pivot_world() const;       // the pivot edge's midpoint
  double theta() const { return box_theta(scene_, pose().linear()); }

 private:
  BoxPrism prism_;
  Scene scene_;
  dBodyID body_ = nullptr;
  dGeomID geom_ = nullptr;
  std::vector<dReal> planes_, points_;  // ODE keeps pointers to the convex data
  std::vector<unsigned> polygons_;
};

}  // namespace exemplar::sim
