// The humanoid as the simulator needs it, read with urdfdom from the one URDF
// file the planner also reads: links (mass, inertia, collision shapes) and the
// revolute joints in the order the caller names (Exemplar's joint order is the
// planner's, exemplar::RobotModel::joints(): waist 3, right arm 7, left arm 7),
// plus the forward kinematics of every link frame.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace exemplar::sim {

struct CollisionShape {
  enum class Kind { Sphere, Box, Cylinder };
  Kind kind = Kind::Sphere;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // in the link frame
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();        // Box: full edge lengths
  double radius = 0;                                         // Sphere, Cylinder
  double length = 0;                                         // Cylinder, along its z
};

struct LinkDescription {
  std::string name;
  int parent_joint = -1;  // index into joints; -1 for the root
  double mass = 0;        // kg
  Eigen::Isometry3d inertial_origin = Eigen::Isometry3d::Identity();  // COM frame in the link frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  // about the COM, in the inertial frame
  std::vector<CollisionShape> collisions;
};

struct JointDescription {
  std::string name;
  int parent_link = -1, child_link = -1;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // child frame at q = 0, in the parent frame
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();           // unit, in the joint (child) frame
  double lower = 0, upper = 0, velocity = 0, effort = 0;     // rad, rad, rad/s, N m
  double damping = 0, friction = 0;                          // URDF <dynamics>, N m s/rad, N m
};

struct RobotDescription {
  std::string name;
  std::vector<LinkDescription> links;    // links[0] is the root; a parent precedes its children
  std::vector<JointDescription> joints;  // the actuated joints, in Exemplar's joint order

  // Throws std::runtime_error naming the file for a missing or unparsable file,
  // a joint that is not revolute, a link with no mass, or a joint_order that is
  // not a permutation of the file's joints. Empty joint_order: depth-first order
  // (urdfdom lists a link's child joints alphabetically).
  static RobotDescription load(const std::string& urdf_path, const std::vector<std::string>& joint_order = {});

  int link_index(const std::string& name) const;   // -1 if none
  int joint_index(const std::string& name) const;  // -1 if none
  size_t dof() const { return joints.size(); }

  // World pose of every link frame at joint angles q (root at the world origin).
  std::vector<Eigen::Isometry3d> link_poses(const Eigen::VectorXd& q) const;
};

}  // namespace exemplar::sim
