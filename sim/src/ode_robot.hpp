// The humanoid in ODE, built from a RobotDescription: one body per moving link
// (its frame at the link's centre of mass), the root (pelvis) welded to the
// world as static geometry, one dHingeJoint per revolute joint with the URDF
// position limits as stops, driven only by joint torques (dJointAddHingeTorque)
// clamped to the URDF effort limits. Collision geoms carry the URDF shapes;
// the hand spheres are found on r_hand (hand 0) and l_hand (hand 1).
#pragma once

#include "exemplar/common/robot_description.hpp"

#include <ode/ode.h>

#include <array>
#include <vector>

namespace exemplar::sim {

struct RobotGeom {
  dGeomID id = nullptr;
  int link = 0;     // index into RobotDescription::links
  int hand = -1;    // 0 right, 1 left for the hand spheres, else -1
};

class OdeRobot {
 public:
  // Builds the bodies and joints at q = 0 (where ODE's hinge angles are zero)
  // and then places the robot at rest at q0.
  OdeRobot(dWorldID world, const RobotDescription& description, const Eigen::VectorXd& q0);
  ~OdeRobot();
  OdeRobot(const OdeRobot&) = delete;
  OdeRobot& operator=(const OdeRobot&) = delete;

  const RobotDescription& description() const { return desc_; }
  size_t dof() const { return desc_.joints.size(); }

  // Every body placed by forward kinematics at q, all velocities zero.
  void set_pose(const Eigen::VectorXd& q);
  Eigen::VectorXd q() const;   // rad, ODE's hinge angles
  Eigen::VectorXd qd() const;  // rad/s

  // Clamps each torque to +-effort (NaN counts as 0), adds it (plus the URDF's
  // passive damping, if any) to the hinge for the coming step and returns the
  // clamped actuator torques.
  Eigen::VectorXd apply_torques(const Eigen::VectorXd& tau);

  // Holding brakes, like a real robot's drives have: while on, each hinge's
  // motor holds zero velocity with up to the joint's effort limit (ODE's
  // velocity motor, so the hold is exact and stable); off releases them.
  void set_brakes(bool on);

  dBodyID body(int link) const { return bodies_[static_cast<size_t>(link)]; }  // nullptr: the root
  dJointID joint(int j) const { return joints_[static_cast<size_t>(j)]; }
  const std::vector<RobotGeom>& geoms() const { return geoms_; }
  dGeomID hand_geom(int hand) const { return hand_geom_[static_cast<size_t>(hand)]; }
  dBodyID hand_body(int hand) const { return dGeomGetBody(hand_geom(hand)); }
  double hand_radius(int hand) const { return dGeomSphereGetRadius(hand_geom(hand)); }
  Eigen::Vector3d hand_center(int hand) const;  // world centre of the hand sphere

  // World pose of every link frame, from the ODE bodies (the root: identity).
  std::vector<Eigen::Isometry3d> link_poses() const;

 private:
  RobotDescription desc_;
  std::vector<dBodyID> bodies_;
  std::vector<dJointID> joints_;
  std::vector<RobotGeom> geoms_;
  std::array<dGeomID, 2> hand_geom_{{nullptr, nullptr}};
};

}  // namespace exemplar::sim
