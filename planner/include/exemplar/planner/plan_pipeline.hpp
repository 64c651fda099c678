// The whole offline plan (Sec 3.4 and the Appendix), one function per stage
// over one Plan: regions -> retimed object motion (Eq 13) and contact windows
// -> contact forces over time -> arm motion (IK) -> feedforward torques
// (inverse dynamics + J^T f) and their limits -> the binary plan table.
// make_plan runs the stages in that order; every tuning constant is a
// PlanOptions field, its unit at the end of its name.
#pragma once

#include "exemplar/common/demonstration.hpp"
#include "exemplar/common/plan_table.hpp"
#include "exemplar/common/scene.hpp"
#include "exemplar/planner/contact_forces.hpp"
#include "exemplar/planner/regions.hpp"
#include "exemplar/planner/retime.hpp"
#include "exemplar/robot/arm_ik.hpp"
#include "exemplar/robot/robot_model.hpp"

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
  double approach_clearance_m = 0.06;  // hand stand-off from its contact while inactive
  double approach_time_s = 0.4;        // time to close that stand-off before activation
  // Where there is time, the approach then lands: its last landing_distance_m
  // at landing_speed_mps, so a face a few mm early is met slowly (standoff.hpp).
  double landing_distance_m = 0.004;
  double landing_speed_mps = 0.02;
  double landing_moment_fade_rad = 0.2;  // the hands' friction moment fades out over this much of the tumble's end
  double contact_lead_s = 0.1;         // a plan's contact opens this much before the demonstrated one
  // Time at the start of the plan, before the demonstrated motion, in which the box
  // stands still and every hand closes on it from its stand-off (standoff.hpp), landing
  // slowly: no hand then touches the box at the plan's first row, so the firmware's
  // joint-space ARM approach ends 6 cm off it instead of on it. 0: the plan starts with
  // the demonstration (exemplar-plan's default; python -m exemplar.run asks for 0.8 s).
  double preroll_s = 0.0;
  // Time at the end of the plan, after the demonstrated motion, in which the box
  // lies where it landed and the hands still on it let go of holding it up
  // (landed_ramp_s): a demonstration's motion ends as the box lands, and a plan
  // that ended there left the firmware holding the LP's last forces, which hold
  // the box up about the pivot alone (boxes rocked on their new face at 5 Hz).
  double postroll_s = 0.5;
  // Where the robot stands when the plan is loaded (joint vector in the robot's
  // order; empty: unknown). Given, the plan starts there: its pre-roll is
  // start_blend_s longer, and over that time the joints go to the plan's own
  // first posture, straight or over a via posture with the hands higher,
  // whichever keeps the arms and hands clear of the box (plan_pipeline.cpp
  // lead_in_joints). The firmware's joint-space ARM approach then has
  // nothing to do. Measured without it (200 objects, seed 20261218): that
  // straight joint-space line from the robot's waiting posture to a plan made
  // for a box placed up to 8 cm off swept the left forearm to 29-47 mm of the
  // box's face, within its 35 mm radius, and pushed the box before START
  // (7 of the 22 failed runs).
  Eigen::VectorXd start_q;
  double start_blend_s = 1.5;  // two legs of 0.75 s: the first postures differ by up to 1.2 rad a joint (exemplar.run)
  // force/torque ratio uses |tau| >= this * m g ell (dimensionless). It bounds the box servo's
  // authority where the planned hand torque crosses zero (the critical point):
  // at 0.05 a 1 deg error there swung the force scale from 0 to 2 within 20 ms
  // in closed loop (box-wide), and the hands let go and slapped back at 86 N.
  double torque_floor = 0.25;
  // Keep the arm capsules 1 cm out of the box in the IK (without it the left
  // forearm passes 63 mm through box-30x52 and the simulator's arm-box
  // contacts keep the press hand off the box).
  bool arm_clearance = true;
  // With arm_clearance, IkOptions::waist_factor (dimensionless). Keeping the
  // arms clear of the box leans on the waist: at the IK's default factor its
  // yaw reaches the soft limit zone (0.53 rad mid-tumble on box-30x52) and can
  // no longer follow a demonstrator's waist.
  double arm_clearance_waist_factor = 10.0;
  // IK continuity (IkOptions::max_step_s = ik_max_step_speeds / rate_hz): no
  // joint moves more than this many times its velocity limit in one sample.
  // A solve that would is redone on the previous sample's branch, with the arm
  // clearance relaxed down to arm_clearance_floor_m, or the IK refuses naming
  // the constraint that ends the branch. Without it the IK jumped between
  // branches (a demonstration on a 0.26 x 0.52 box: 0.48 rad of waist yaw in
  // one 10 ms sample, refused as "waist_yaw needs 48 rad/s").
  double ik_max_step_speeds = 4.0;
  double arm_clearance_floor_m = 0.005;
  // Least normal force of every active hand in the plan. With 0 (the pure
  // optimum) a contact whose force the optimum leaves at zero is not touched:
  // in closed loop the press hand met the box 0.5 s late, and the push hand
  // left it after the critical point; 10 N keeps both on (all 7 shipped targets).
  double preload_n = 10.0;
  double preload_ramp_s = 0.15;  // the preload rises over this from a contact's activation
  double landed_ramp_s = 0.4;    // once the box has landed, its hands' forces fall over this to what leaves it standing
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
  double servo_bandwidth_rad_per_s = 80.0;  // every joint's PD natural frequency
  double servo_damping = 1.0;               // damping ratio
  double stiffness_cap_rad = 0.05;          // rad of error that is a joint's whole effort (caps kp)
  int servo_gain_postures = 30;             // about this many postures of the plan give each joint's least inertia
  // Box servo (Fig 11), in "weight torques" m g ell of the target: the fallen
  // box's gravity stiffness is -m g ell at the critical point, so the servo
  // must exceed it. At 1 m g ell per rad (the first cut) the box ran 1-3 deg
  // off the plan in closed loop. Its damping is 0.2 s of that stiffness.
  double box_kp_weight_torques_per_rad = 3.0;
  double box_kd_weight_torque_s_per_rad = 0.6;
  // Where the plan at the demonstration's pace needs a joint faster than its
  // URDF velocity limit, make_plan slows the whole plan by a uniform time scale
  // s >= 1 (every time x s: velocities / s, accelerations / s^2, forces
  // re-solved) up to this; beyond it the plan is refused. 2 (a 3 s tumble in at
  // most 6 s): of 400 random targets the velocity refusals that slowing cures
  // needed 1.03-1.12, the others (IK jumps of 13-20 rad/s) are not cured at 2
  // either; slower still, the box lingers near its critical point, where the
  // plan holds it balanced, and a run's time budget grows with s.
  double max_time_scale = 2.0;
  // Where the plan with the hands at their demonstrated places across the face
  // (Demonstration lateral, scaled to the target's depth) is refused for IK or
  // joint torque, make_plan moves both hands together along the pivot axis,
  // in steps of contact_shift_step_m up to this, towards the robot's base
  // first, and takes the first shift that plans; 0 never shifts. The planar
  // regions and forces do not depend on it: the hands keep their separation,
  // and each sphere stays contact_shift_margin_m inside the face.
  // Measured (campaign seed 777123, 9 objects refused only as seen, the box
  // placed 4-7.5 cm nearer or farther than expected, each planning with a
  // shift; two series, steps of 1 and 2 cm): the runs shifted 1-2 cm succeeded
  // in 9 of 10, those shifted 3-4 cm in 3 of 8 (hand slip, force bound: the
  // planar plan does not see the moments of hands off the mid-plane). Hence 2 cm.
  double max_contact_shift_m = 0.02;
  double contact_shift_step_m = 0.01;
  double contact_shift_margin_m = 0.01;
  double contact_shift_m = 0.0;  // the shift to plan with (make_plan sets it; a caller may fix it with max 0)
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
  // [sample]: the preload's scale there, 1 unless the object cannot take the
  // whole preload (then kPreloadShare of the most it takes, plan_pipeline.cpp)
  std::vector<double> preload_scale;
  std::vector<Vec2> points, normals;         // per contact, object frame
  std::vector<std::vector<bool>> active;     // [sample][contact]
  std::vector<ForceSolution> forces;         // per sample
  double t_critical = 0;                     // s, COM above the pivot
};

// What a plan is made from.
struct PlanInputs {
  const Demonstration& demo;
  const Target& target;
  const RobotModel& robot;
  const Scene& scene;
};

// The one struct every stage fills in (each stage reads what the earlier ones wrote).
struct Plan {
  Problem problem;                             // regions: the region problem
  RegionResult regions;                        // regions: contact regions and chosen points
  Retiming retiming;                           // retiming: Eq 13
  ForceTrack example, target;                  // forces: the demonstration's own (Fig 3 top) and the new plan's
  std::vector<int> hand_of;                    // retiming: per contact, 0 right, 1 left
  std::vector<DemoContact> windows;            // retiming: the plan's contact windows (contact_lead_s earlier)
  std::vector<double> theta_dot;               // retiming: target rotation rate per plan sample
  std::vector<HandTargets> hand_targets;       // arm motion: the IK's targets per sample
  Eigen::MatrixXd q, qd, qdd, tau_id, tau_contact;  // arm motion, dynamics: samples x dof
  Eigen::MatrixXd hand_force;                  // dynamics: samples x 6, world (right xyz, left xyz)
  std::vector<double> ratio[2];                // dynamics: |f_h| / |box torque| (floored)
  PlanTable table;                             // table
  std::vector<uint8_t> bytes;                  // table: encoded
  std::vector<double> quant_error;             // table: per channel, max |decoded - value|
  std::vector<std::pair<std::string, double>> stage_ms;  // make_plan: wall time per stage
  // make_plan: the uniform time scale (>= 1) the plan was slowed by to keep
  // every joint within its velocity limit, and why (empty at 1). The stages
  // from retiming on read it: the plan spans time_scale x the demonstration.
  double time_scale = 1.0;
  std::string time_scale_reason;
  // make_plan: how far both hands were moved along the pivot axis from their
  // demonstrated places (PlanOptions::max_contact_shift_m; m, + towards the
  // scene's axis), and the refusal without it (empty at 0).
  double contact_shift_m = 0.0;
  std::string contact_shift_reason;
  double postroll_s = 0.0;  // retiming: PlanOptions::postroll_s in whole samples, after the demonstrated motion
  double preroll_s = 0.0;  // retiming: PlanOptions::preroll_s (+ start_blend_s with a start posture) in whole samples; the demonstrated motion starts then
  size_t lead_in_samples = 0;  // of it, the lead-in from PlanOptions::start_q (0 without one): retiming decides, IK and gains read
  double lead_in_s = 0.0;      // the same in s
  double lead_in_lift_m = 0.0;       // its via posture's hands this much higher than at the plan proper's start (0: straight)
  double lead_in_clearance_m = 0.0;  // the least of the arms' clearance and the hands' gap from the box over it
};

// The stages, in make_plan's order. Each throws InputError for bad input and
// PlanError when no plan exists.
namespace plan_stage {
void regions(const PlanInputs& in, const PlanOptions& opt, Plan& plan);     // Eqs 1-12; the chosen contacts
void retiming(const PlanInputs& in, const PlanOptions& opt, Plan& plan);    // Eq 13 on the plan grid; contact windows
void forces(const PlanInputs& in, const PlanOptions& opt, Plan& plan);      // the demonstration's and the plan's
void arm_motion(const PlanInputs& in, const PlanOptions& opt, Plan& plan);  // hand targets -> IK -> q, qd, qdd
void dynamics(const PlanInputs& in, const PlanOptions& opt, Plan& plan);    // tau_id, tau_contact, ratios; limits
void table(const PlanInputs& in, const PlanOptions& opt, Plan& plan);       // gains, channels, encoded bytes
}  // namespace plan_stage

// Joint speed against its limit over a plan's arm motion (plan.qd): the
// largest |qd| / velocity limit over joints and samples, and that joint and time.
struct JointSpeed {
  double ratio = 0;  // dimensionless; > 1 breaks a limit
  size_t joint = 0;
  double speed = 0, limit = 0, t = 0;  // rad/s, rad/s, s
};
JointSpeed fastest_joint(const RobotModel& robot, const Plan& plan);

// All stages. Where the arm motion breaks a joint velocity limit, the stages
// from retiming on run again slowed by a uniform time scale (Plan::time_scale,
// at most PlanOptions::max_time_scale). Where IK or a joint torque refuses,
// all run again with the hands shifted across the face (Plan::contact_shift_m,
// at most PlanOptions::max_contact_shift_m). Throws InputError for bad input
// and PlanError when no plan exists (the refusal with the hands where the
// demonstration put them, and the last shift's).
Plan make_plan(const Demonstration& demo, const Target& target, const RobotModel& robot, const Scene& scene,
               const PlanOptions& options = {});

}  // namespace exemplar
