// The whole offline plan (Sec 3.4 and the Appendix): regions -> contacts ->
// retimed object motion (Eq 13) -> contact forces over time -> arm motion (IK)
// -> feedforward torques (inverse dynamics + J^T f) -> the binary plan table.
#pragma once

#include "exemplar/contact_forces.hpp"
#include "exemplar/demonstration.hpp"
#include "exemplar/plan_table.hpp"
#include "exemplar/regions.hpp"
#include "exemplar/retime.hpp"
#include "exemplar/robot.hpp"
#include "exemplar/scene.hpp"

#include <Eigen/Core>

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace exemplar {

struct PlanOptions {
  double rate_hz = 100;         // table sample rate
  // Conservative hand friction = mu_factor * mu_hand. The force LP puts hand
  // forces on that cone's edge; in closed loop at 0.8 the press hand's lateral
  // force then took it past the true cone (slid 1.1 cm on box-30x52); 0.65 leaves room.
  double mu_factor = 0.65;
  double beta = 0.5;            // region quality
  Select select = Select::Nearest;
  double clearance = 0.06;      // m: hand stand-off from its contact while inactive
  double approach = 0.4;        // s: time to close that stand-off before activation
  double contact_lead = 0.1;    // s: a plan's contact opens this much before the demonstrated one
  // force/torque ratio uses |tau| >= this * m g ell. It bounds the box servo's
  // authority where the planned hand torque crosses zero (the critical point):
  // at 0.05 a 1 deg error there swung the force scale from 0 to 2 within 20 ms
  // in closed loop (box-wide), and the hands let go and slapped back at 86 N.
  double torque_floor = 0.25;
  // Keep the arm capsules 1 cm out of the box in the IK (without it the left
  // forearm passes 63 mm through box-30x52 and the simulator's arm-box
  // contacts keep the press hand off the box).
  bool arm_clearance = true;
  // N: least normal force of every active hand in the plan. With 0 (the pure
  // optimum) a contact whose force the optimum leaves at zero is not touched:
  // in closed loop the press hand met the box 0.5 s late, and the push hand
  // left it after the critical point; 10 N keeps both on (all 7 shipped targets).
  double preload = 10.0;
  double preload_ramp = 0.15;   // s: the preload rises over this from a contact's activation
  // The plan's forces also accelerate the box along the retimed motion (its
  // inertia about the pivot), not only hold it (the paper's quasistatic
  // Sec 3.4). Measured in closed loop on box-30x52: quasistatic forces leave the
  // box 1.2 deg behind before the critical point and 3.3 deg ahead at the end.
  bool box_dynamics = true;
  // Active hands turn with the box (IkOptions::w_carry) instead of rolling on
  // it. Measured in closed loop on box-30x52: without it the press hand's
  // sphere rolled 45 mm along the top face over the tumble.
  bool carry_hands = true;
  double carry_weight = 1.0;    // IkOptions::w_carry (at 2 and more prism-pentagon's left wrist exceeds its speed limit)
  // Joint servo gains from the joints' effective inertia (plan_pipeline.cpp joint_gains).
  double servo_bandwidth = 80.0;   // rad/s, every joint's PD natural frequency
  double servo_damping = 1.0;      // damping ratio
  double stiffness_cap_rad = 0.05; // rad of error that is a joint's whole effort (caps kp)
};

// A plan that cannot be made: `check` names what failed ("ground role",
// "empty region", "forces", "ik", "joint velocity", "joint torque").
class PlanError : public std::runtime_error {
 public:
  PlanError(std::string check, const std::string& what)
      : std::runtime_error(check + ": " + what), check_(std::move(check)) {}
  const std::string& check() const { return check_; }

 private:
  std::string check_;
};

// Contact forces of one object along a trajectory.
struct ForceTrack {
  const Object* object = nullptr;
  double mass = 0;
  std::vector<double> t, theta;              // s, rad
  std::vector<double> theta_dot, theta_ddot; // rad/s, rad/s^2 (empty: quasistatic forces)
  double inertia = 0;                        // kg m^2 about the COM (tumble axis)
  double mu_hand = 0, mu_ground = 0;         // the coefficients the forces were solved with
  std::vector<std::vector<double>> min_normal;  // N, [sample][contact]: each hand's least normal force
  std::vector<Vec2> points, normals;         // per contact, object frame
  std::vector<std::vector<bool>> active;     // [sample][contact]
  std::vector<ForceSolution> forces;         // per sample
  double t_critical = 0;                     // s, COM above the pivot
};

struct Plan {
  Problem problem;
  RegionResult regions;
  Retiming retiming;
  ForceTrack example, target;  // the demonstration's own forces (Fig 3 top) and the new plan's
  std::vector<int> hand_of;    // per contact: 0 right, 1 left
  std::vector<double> theta_dot;               // target rotation rate per plan sample
  Eigen::MatrixXd q, qd, qdd, tau_id, tau_contact;  // samples x dof
  Eigen::MatrixXd hand_force;                  // samples x 6, world (right xyz, left xyz)
  std::vector<double> ratio[2];                // |f_h| / |box torque| (floored)
  PlanTable table;
  std::vector<uint8_t> bytes;
  std::vector<double> quant_error;             // per channel, max |decoded - value|
  std::vector<std::pair<std::string, double>> stage_ms;
};

// Throws InputError for bad input and PlanError when no plan exists.
Plan make_plan(const Demonstration& demo, const Target& target, const RobotModel& robot, const Scene& scene,
               const PlanOptions& options = {});

// Report documents (host/README.md): the summary, and the inputs of the
// exemplar.plot_forces (Fig 3) and exemplar.plot_joints plots.
Json plan_summary_json(const Plan& plan, const RobotModel& robot);
Json plan_forces_json(const Plan& plan, const Demonstration& demo, const Target& target, double gravity);
Json plan_joints_json(const Plan& plan, const RobotModel& robot);

}  // namespace exemplar
