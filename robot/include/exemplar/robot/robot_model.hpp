// The robot model for planning (issue 3): the pelvis-fixed humanoid of
// data/robot/humanoid.urdf (common's RobotDescription: the one read of the
// URDF, its joint order and limits) as a KDL tree built by kdl_parser from
// that read, with forward kinematics and
// Jacobians of the two hand-sphere centres, inverse dynamics (RNE) and contact
// torques. Joint vectors are always in joints() order: waist 3, right arm 7,
// left arm 7. KDL stays behind the pimpl; one instance is not safe to call
// from two threads at once (its solvers keep scratch space), copies are.
#pragma once

#include "exemplar/common/robot_description.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <memory>
#include <string>
#include <vector>

namespace exemplar {

enum class Hand { Right = 0, Left = 1 };

// A collision cylinder of an arm link, taken as the capsule of segment a-b
// (link frame, the cylinder's end-cap centres) and radius: it contains the cylinder.
struct LinkCapsule {
  std::string link;
  Eigen::Vector3d a, b;
  double radius;
};

class RobotModel {
 public:
  // Throws InputError("robot", ...) if the file is missing or not a URDF of a
  // pelvis-rooted robot with 17 revolute joints (3 shared by both hand chains,
  // 7 on each) ending in r_hand / l_hand links with a sphere collision.
  static RobotModel load(const std::string& urdf_path);
  // The same from a description already read (RobotDescription::load checks all of the above).
  explicit RobotModel(const RobotDescription& description);

  RobotModel(const RobotModel&);
  RobotModel(RobotModel&&) noexcept;
  RobotModel& operator=(const RobotModel&);
  RobotModel& operator=(RobotModel&&) noexcept;
  ~RobotModel();

  const RobotDescription& description() const;  // the URDF as read, in the same joint order
  size_t dof() const;
  const std::vector<JointInfo>& joints() const;
  int joint_index(const std::string& name) const;  // -1 if there is none
  const std::string& name() const;                 // the URDF's robot name
  uint32_t identity() const;                       // CRC-32 (zlib) of the URDF bytes
  double hand_radius() const;                      // of the hand collision spheres (m)

  // World position of the hand sphere's centre, and its 3 x dof Jacobian.
  Eigen::Vector3d hand_center(const Eigen::VectorXd& q, Hand h) const;
  Eigen::Matrix3Xd hand_jacobian(const Eigen::VectorXd& q, Hand h) const;

  // World positions of points fixed in `link` (offsets in the link frame, one
  // per column) and, if `jacobian` is given, their 3 x dof Jacobians stacked
  // (rows 3i..3i+2 for point i). The link must be on a hand chain (KDL chain
  // solvers to that segment); std::invalid_argument otherwise.
  Eigen::Matrix3Xd point_positions(const Eigen::VectorXd& q, const std::string& link,
                                   const Eigen::Matrix3Xd& offsets, Eigen::MatrixXd* jacobian = nullptr) const;
  Eigen::Vector3d point_position(const Eigen::VectorXd& q, const std::string& link, const Eigen::Vector3d& offset) const;
  Eigen::Matrix3Xd point_jacobian(const Eigen::VectorXd& q, const std::string& link, const Eigen::Vector3d& offset) const;

  // The cylinder collisions of the arm links between the waist and the hands
  // (upper arms and forearms of data/robot/humanoid.urdf).
  const std::vector<LinkCapsule>& arm_capsules() const;

  // Joint torques for motion (q, qd, qdd) with gravity 9.81 m/s^2 along -z and
  // no contact (recursive Newton-Euler over the whole tree).
  Eigen::VectorXd inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                   const Eigen::VectorXd& qdd) const;
  // The torques to ADD so that each hand pushes on the object with force f
  // (world frame, newtons, force ON the object) at the point `arm` (m, world)
  // from its sphere's centre: J_v^T f + J_w^T (arm x f) per hand. With the
  // arms zero, f acts at the centres (J_r^T f_right + J_l^T f_left).
  Eigen::VectorXd contact_torques(const Eigen::VectorXd& q, const Eigen::Vector3d& f_right,
                                  const Eigen::Vector3d& f_left,
                                  const Eigen::Vector3d& arm_right = Eigen::Vector3d::Zero(),
                                  const Eigen::Vector3d& arm_left = Eigen::Vector3d::Zero()) const;

  // Mass and world centre of mass of the moving links (all but the pelvis).
  double mass() const;
  Eigen::Vector3d center_of_mass(const Eigen::VectorXd& q) const;

  // The zero pose (torso upright, arms hanging) clamped into the limits. The
  // task's ready pose is the scene's (Scene::home_pose).
  Eigen::VectorXd home() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace exemplar
