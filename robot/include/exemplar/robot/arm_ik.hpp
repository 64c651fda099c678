// Inverse kinematics over a whole trajectory (issue 3): for each sample, the
// joint vector nearest a reference posture and the previous samples' motion
// that puts every active hand's sphere centre on its target, within the joint
// limits (NLopt SLSQP, analytic gradients, warm-started from the previous
// samples). Uses the RobotModel's solvers: one solve at a time per model.
#pragma once

#include "exemplar/robot/robot_model.hpp"

#include <Eigen/Core>

#include <stdexcept>
#include <vector>

namespace exemplar {

struct HandTargets {
  Eigen::Vector3d right = Eigen::Vector3d::Zero(), left = Eigen::Vector3d::Zero();  // world, hand centres
  bool right_active = false, left_active = false;
  // Optional obstacle for the arms at this sample (e.g. the box): a convex
  // body as outward half-spaces n.x <= d, one (n, d) per entry, n unit, world
  // frame. Every arm capsule (RobotModel::arm_capsules, not the hand spheres)
  // keeps IkOptions::arm_clearance outside it. Empty: no obstacle.
  std::vector<Eigen::Vector4d> obstacle;
  // Hands carried by the box: from its first carried sample on, such a hand
  // keeps its orientation relative to the box's surface normal at its contact
  // (`*_normal`, world, unit), free to spin only about that normal, so its
  // sphere does not roll on the surface (rolling moves the contact point as
  // slipping would). A soft target (IkOptions::w_carry).
  bool right_carried = false, left_carried = false;
  Eigen::Vector3d right_normal = Eigen::Vector3d::UnitZ(), left_normal = Eigen::Vector3d::UnitZ();
};

struct IkOptions {
  double tolerance = 1e-4;      // m: an active hand further than this from its target fails
  // Weights, per sample (all relative to the reference's own motion):
  double w_posture = 0.01;      // |q - q_ref|^2, per joint; the waist's x waist_factor
  double w_smooth = 1.0;        // |q - q_prev|^2 (velocity)
  double w_accel = 5.0;         // |q - (2 q_prev - q_prev2)|^2 (acceleration)
  double waist_factor = 5.0;    // the waist keeps to its reference this much more than the arms
  double limit_margin = 0.02;   // rad kept clear of every position limit (hard bound)
  double limit_zone = 0.15;     // rad inside the margin where a soft penalty pushes off the limit
  double w_limit = 0.05;        // weight of that penalty
  int max_evaluations = 300;    // per sample and attempt
  double arm_clearance = 0.01;  // m kept between every arm capsule and the sample's obstacle
  int capsule_points = 5;       // points checked along each capsule's axis (ends included)
  double w_carry = 20.0;        // |R m - n|^2 for a carried hand's normal misalignment (HandTargets)
  Eigen::VectorXd posture;      // reference when no trajectory is given; empty: robot.home()
  // Continuity: no joint moves more than max_step_s x its velocity limit from
  // one sample to the next (rad; 0: unbounded). A solve that would jump
  // further (to another solution branch, which the next stage reads as a
  // joint velocity far above any physical motion) is redone within that
  // bound, from the previous sample, with the targets sub-sampled, and with
  // the arm clearance relaxed down to clearance_floor (m) where the arms
  // cannot keep the full clearance on a continuous motion; if no continuous
  // solution is found, IkError names why (reason: "clearance", "joint limit",
  // "continuity").
  double max_step_s = 0.0;
  double clearance_floor = 0.0;
};

// Thrown when some active hand cannot get within tolerance of its target, or
// (IkOptions::max_step_s) cannot on a continuous motion.
class IkError : public std::runtime_error {
 public:
  IkError(size_t sample, Hand hand, double distance, const std::string& what, std::string reason = "reach");
  size_t sample;    // index into the targets
  Hand hand;        // the hand furthest from its target
  double distance;  // its best distance found (m); 0 if the hands reach but the arms do not clear the box
  std::string reason;  // "reach", "clearance", "joint limit" or "continuity"
};

// The arms' clearance from an obstacle (HandTargets::obstacle) at q: over
// `points` points along each arm capsule's axis, the smallest of
// max_faces(n.p - d) - capsule radius (m; negative: inside). +inf without an obstacle.
double arm_clearance(const RobotModel& robot, const Eigen::VectorXd& q, const std::vector<Eigen::Vector4d>& obstacle,
                     int points = 5);

class ArmIk {
 public:
  explicit ArmIk(const RobotModel& robot, IkOptions options = {});

  // One joint vector per sample. `reference`, if given, has one joint vector
  // per sample (e.g. the demonstrator's retimed joint trajectory) and replaces
  // the fixed posture. The first sample starts from its reference. Throws
  // IkError naming the first unreachable sample.
  std::vector<Eigen::VectorXd> solve(const std::vector<HandTargets>& targets,
                                     const std::vector<Eigen::VectorXd>* reference = nullptr) const;

 private:
  const RobotModel& robot_;
  IkOptions options_;
};

}  // namespace exemplar
