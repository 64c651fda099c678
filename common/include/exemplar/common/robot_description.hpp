// The robot as every part of Exemplar reads it, from ONE read of the URDF
// (data/robot/humanoid.urdf) with urdfdom: its name and identity (CRC-32 of
// the file's bytes, which a plan table carries), Exemplar's joint order
// (waist 3, right arm 7, left arm 7: the joints both hand chains share, root
// first, then each arm's), each joint's limits, axis and origin, the links'
// masses, inertias and collision shapes, the hand spheres, and the forward
// kinematics of every link frame. The planner's KDL model (exemplar_robot)
// and the simulator's ODE model are both built from it.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace urdf {
class ModelInterface;
}

namespace exemplar {

// A joint's limits, in joint order.
struct JointInfo {
  std::string name;
  double lower, upper;  // position limits (rad)
  double velocity;      // |qd| limit (rad/s)
  double effort;        // |tau| limit (N m)
};

struct CollisionShape {
  enum class Kind { Sphere, Box, Cylinder, Other };  // Other: a mesh (nothing here reads meshes)
  Kind kind = Kind::Sphere;
  Eigen::Isometry3d origin = Eigen::Isometry3d::Identity();  // in the link frame
  Eigen::Vector3d box_size = Eigen::Vector3d::Zero();        // Box: full edge lengths
  double radius = 0;                                         // Sphere, Cylinder
  double length = 0;                                         // Cylinder, along its z
};

struct LinkDescription {
  std::string name;
  int parent_link = -1;   // index into links; -1 for the root
  int parent_joint = -1;  // index into joints; -1 for the root and for a link on a fixed joint
  Eigen::Isometry3d fixed_origin = Eigen::Isometry3d::Identity();  // on a fixed joint: its frame in the parent's
  double mass = 0;        // kg (0: the URDF gives no <inertial>)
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
  std::string name;                      // the URDF's robot name
  uint32_t identity = 0;                 // CRC-32 (zlib) of the URDF file's bytes
  double hand_radius = 0;                // of the r_hand / l_hand collision spheres (m)
  std::vector<LinkDescription> links;    // links[0] is the root; a parent precedes its children (depth first)
  std::vector<JointDescription> joints;  // the revolute joints, in Exemplar's joint order
  std::vector<std::string> fixed_joints; // names of the fixed joints (none in the shipped robot)

  // Throws InputError("robot", ...) if the file is missing or not a URDF of a
  // pelvis-rooted robot with 17 revolute (and any fixed) joints, 3 shared by
  // both hand chains and 7 on each, ending in r_hand / l_hand links with a
  // sphere collision of one radius, every joint with positive velocity and
  // effort limits and lower < upper.
  static RobotDescription load(const std::string& urdf_path);

  int link_index(const std::string& name) const;   // -1 if none
  int joint_index(const std::string& name) const;  // -1 if none
  size_t dof() const { return joints.size(); }
  std::vector<JointInfo> joint_infos() const;      // name and limits, in joint order

  // The zero pose (torso upright, arms hanging) clamped into the limits.
  Eigen::VectorXd home() const;

  // World pose of every link frame at joint angles q (root at the world origin).
  std::vector<Eigen::Isometry3d> link_poses(const Eigen::VectorXd& q) const;

  // urdfdom's model of the same read, for kdl_parser (exemplar_robot). The
  // root's <inertial> is dropped from it (the root is welded to the world and
  // KDL cannot hold a root inertia); links[0] keeps it.
  const std::shared_ptr<const urdf::ModelInterface>& urdf_model() const { return urdf_; }

 private:
  std::shared_ptr<const urdf::ModelInterface> urdf_;
};

}  // namespace exemplar
