// Joint torque control (issue 5): a limp arm falls under gravity, and a single
// arm under the plans' joint PD gains at 1 kHz, fed back through the quantised
// encoders as the firmware sees them, follows a smooth move and settles.
//
// Finding (sim/README.md, "Joint PD at 1 kHz"): an explicit (sampled) PD is
// stable only while h kd / I < 2, I the joint's effective inertia. The wrist
// yaw's is tiny (the hand's spin, 0.41 g m^2, before the URDF gave the drive's
// reflected rotor inertia, now 2.4 g m^2); at kd 0.8 it sat at 1.95 and
// limit-cycled at its 20 N m effort limit after an arm move. The plans now set
// every joint's gains from its effective inertia (plan_pipeline.cpp), far
// inside the bound; one test checks that, another keeps the limit cycle at
// h kd / I = 1.95 on record, so the simulator's fidelity on it is checked too.
#include "sim_test_support.hpp"

#include "encoders.hpp"
#include "exemplar/planner/plan_pipeline.hpp"
#include "exemplar/planner/problem_json.hpp"

#include <gtest/gtest.h>

namespace exemplar::sim {
namespace {

constexpr int kRightArm = 3;     // r_shoulder_pitch .. r_wrist_roll are joints 3..9
constexpr int kWristYaw = 7;     // r_wrist_yaw

// Effective inertia of each joint (1 / (M^-1)_jj) at q, from the planner's model.
Eigen::VectorXd effective_inertia(const Eigen::VectorXd& q) {
  const Eigen::Index n = q.size();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd gravity = test::planner_model().inverse_dynamics(q, zero, zero);
  Eigen::MatrixXd mass(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    mass.col(i) = test::planner_model().inverse_dynamics(q, zero, Eigen::VectorXd::Unit(n, i)) - gravity;
  return mass.inverse().diagonal().cwiseInverse();
}

// The joint gains the planner writes into its tables (the shipped demonstration).
test::Gains plan_table_gains(const SimInputs& in) {
  const Demonstration demo = parse_demonstration(read_json_file(EXEMPLAR_DATA "/demonstration.json"));
  const Plan plan = make_plan(demo, in.target, test::planner_model(), in.scene);
  test::Gains g{Eigen::VectorXd(in.robot.dof()), Eigen::VectorXd(in.robot.dof())};
  for (size_t j = 0; j < in.robot.dof(); ++j) {
    g.kp(static_cast<Eigen::Index>(j)) = plan.table.kp[j];
    g.kd(static_cast<Eigen::Index>(j)) = plan.table.kd[j];
  }
  return g;
}

struct Settle {
  double late_error = 0;  // rad, worst right-arm joint over the last second
  double late_speed = 0;  // rad/s, the same
};

// The right arm moves (minimum jerk, 1 s) to an offset pose clear of the box,
// the rest of the robot holds; PD from the quantised encoders + gravity terms.
Settle move_right_arm(const SimInputs& in, const test::Gains& g) {
  SimWorld w(in.robot, in.q0, in.scene, in.target, in.scenario);
  const Encoders encoders{EncoderParams{}};
  Eigen::VectorXd goal = in.q0;
  const double offset[7] = {-0.3, 0.3, -0.3, -0.4, 0.3, 0.3, 0.2};
  for (int i = 0; i < 7; ++i) goal(kRightArm + i) += offset[i];
  const Eigen::Index n = static_cast<Eigen::Index>(in.robot.dof());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
  Settle r;
  for (int k = 0; k < 3000; ++k) {
    const double s = std::min(1.0, k * w.dt()), m = s * s * s * (10 - 15 * s + 6 * s * s);
    const Eigen::VectorXd target = in.q0 + m * (goal - in.q0);
    const exemplar::joint_state_t st = encoders.read(w.robot(), w.applied_torque(), k, 0, 0);
    Eigen::VectorXd q(n), qd(n);
    for (Eigen::Index j = 0; j < n; ++j) { q(j) = st.position[j]; qd(j) = st.velocity[j]; }
    w.step(g.kp.cwiseProduct(target - q) - g.kd.cwiseProduct(qd) + test::planner_model().inverse_dynamics(q, zero, zero));
    EXPECT_FALSE(w.contacts().hands()[0].active) << "the move must stay clear of the box";
    if (k >= 2000) {
      r.late_error = std::max(r.late_error, (w.robot().q() - goal).segment(kRightArm, 7).cwiseAbs().maxCoeff());
      r.late_speed = std::max(r.late_speed, w.robot().qd().segment(kRightArm, 7).cwiseAbs().maxCoeff());
    }
  }
  return r;
}

TEST(JointControl, ALimpArmFallsUnderGravity) {
  SimInputs in = test::shipped_inputs();
  in.q0(kRightArm + 0) = 1.4;  // shoulder pitch: the arm raised forward
  in.q0(kRightArm + 3) = 0.2;  // elbow nearly straight
  SimWorld w(in.robot, in.q0, in.scene, in.target, in.scenario);
  const test::Gains g = test::plan_gains(in.robot);
  const double z0 = w.robot().hand_center(0).z();
  double previous = in.q0(kRightArm);
  bool monotonic = true;
  for (int k = 0; k < 400; ++k) {
    Eigen::VectorXd tau = test::pd_hold(w, in.q0, g);
    tau.segment(kRightArm, 7).setZero();  // the right arm limp, the rest held
    w.step(tau);
    const double pitch = w.robot().q()(kRightArm);
    if (pitch > previous + 1e-9) monotonic = false;
    previous = pitch;
  }
  EXPECT_TRUE(monotonic) << "the shoulder must swing down, not up, for the first 0.4 s";
  EXPECT_LT(w.robot().q()(kRightArm), 0.6);
  EXPECT_LT(w.robot().hand_center(0).z(), z0 - 0.3);
  EXPECT_NEAR(w.robot().q()(kRightArm + 7), in.q0(kRightArm + 7), 0.02) << "the held left arm stays";
}

TEST(JointControl, SingleArmPdAtThePlanGainsIsStable) {
  const SimInputs in = test::shipped_inputs();
  const test::Gains g = plan_table_gains(in);
  const Eigen::VectorXd inertia = effective_inertia(in.q0);
  for (Eigen::Index j = 0; j < inertia.size(); ++j)
    EXPECT_LT(0.001 * g.kd(j) / inertia(j), 0.5) << "joint " << j << ": h kd / I against the sampled limit 2";
  const Settle r = move_right_arm(in, g);
  EXPECT_LT(r.late_error, 0.01) << "rad, worst arm joint over the last second";
  EXPECT_LT(r.late_speed, 0.02) << "rad/s: no sustained oscillation";
}

TEST(JointControl, WristYawAtTheSampledDampingLimitLimitCycles) {
  // kd put at h kd / I = 1.95 for r_wrist_yaw's effective inertia at the home pose.
  const SimInputs in = test::shipped_inputs();
  const double inertia = effective_inertia(in.q0)(kWristYaw);
  EXPECT_NEAR(inertia, 2.4e-3, 0.1e-3) << "kg m^2: the hand's spin plus the drive's rotor (URDF)";
  test::Gains g = test::plan_gains(in.robot);
  g.kd(kWristYaw) = 1.95 * inertia / 0.001;
  EXPECT_GT(move_right_arm(in, g).late_speed, 1.0) << "expected the limit cycle of an over-damped sampled servo";
}

}  // namespace
}  // namespace exemplar::sim

namespace exemplar::sim {
namespace {

TEST(JointControl, BrakesHoldTheRobotUntilReleasedThenItFalls) {
  // Drives with holding brakes: with no torque at all the raised arm stays put
  // while the brakes are on, and falls once they are released.
  SimInputs in = test::shipped_inputs();
  in.q0(kRightArm + 0) = 1.4;
  in.q0(kRightArm + 3) = 0.2;
  SimWorld w(in.robot, in.q0, in.scene, in.target, in.scenario);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(in.robot.dof()));
  w.robot().set_brakes(true);
  for (int k = 0; k < 500; ++k) w.step(zero);
  EXPECT_LT((w.robot().q() - in.q0).cwiseAbs().maxCoeff(), 1e-3) << "rad after 0.5 s on the brakes";
  w.robot().set_brakes(false);
  for (int k = 0; k < 300; ++k) w.step(zero);
  EXPECT_LT(w.robot().q()(kRightArm), 1.4 - 0.2) << "released, the arm swings down";
}

}  // namespace
}  // namespace exemplar::sim
