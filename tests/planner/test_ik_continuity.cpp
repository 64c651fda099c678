// The IK stays on one solution branch (IkOptions::max_step_s): plans on which
// it used to jump between branches (a single 10 ms sample moving waist_yaw
// 0.5 rad, refused as "waist_yaw needs 52 rad/s") give a joint trajectory
// whose every step is within a small multiple of the joints' top speeds, or a
// refusal naming the constraint that ends the branch (one-hand-top of the
// strategy library, data/strategies).
#include "exemplar/planner/plan_pipeline.hpp"
#include "shipped_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <string>

using namespace exemplar;

namespace {

Demonstration one_hand_top() {
  return parse_demonstration(read_json_file(EXEMPLAR_DATA "/strategies/one-hand-top.json"));
}

Target box(double w, double h, double mass, double mu_hand) {
  return parse_target(Json{{"format", "exemplar-target"},
                           {"version", 1},
                           {"object", {{"vertices", {{0.0, 0.0}, {w, 0.0}, {w, h}, {0.0, h}}}, {"mass", mass}, {"depth", 0.3}}},
                           {"mu_hand", mu_hand}});
}

// The stages up to the IK (the dynamics stage's velocity check is not this test's business).
Plan arm_motion(const Demonstration& demo, const Target& target) {
  const test::Shipped& f = test::shipped();
  const PlanInputs in{demo, target, f.robot, f.scene};
  const PlanOptions opt;
  Plan plan;
  plan_stage::regions(in, opt, plan);
  plan_stage::retiming(in, opt, plan);
  plan_stage::forces(in, opt, plan);
  plan_stage::arm_motion(in, opt, plan);
  return plan;
}

// The largest step of any joint in one sample, in units of its top speed over a sample.
double worst_step(const Plan& plan, std::string* joint) {
  const RobotModel& r = test::shipped().robot;
  const double rate = PlanOptions{}.rate_hz;
  double worst = 0;
  for (Eigen::Index k = 1; k < plan.q.rows(); ++k)
    for (Eigen::Index j = 0; j < plan.q.cols(); ++j) {
      const double s = std::abs(plan.q(k, j) - plan.q(k - 1, j)) * rate / r.joints()[static_cast<size_t>(j)].velocity;
      if (s > worst) worst = s, *joint = r.joints()[static_cast<size_t>(j)].name;
    }
  return worst;
}

}  // namespace

// The one-hand-top strategy on a 0.33 x 0.61 m box (tools/ik_branch_sweep.py
// --seed 12, object 14): the first sample's solve could not clear the box and
// kept the closest reachable pose, 77 mm inside it; the old IK then jumped
// out at t = 0.27 s (waist_yaw "12 rad/s", 37 rad/s with the demonstration
// slowed twice: a jump, not a speed). Now it starts clear and stays on its branch.
TEST(ArmIk, StartsClearOfTheBoxAndStaysOnItsBranch) {
  const Plan plan = arm_motion(one_hand_top(), box(0.3288, 0.6134, 5.92, 0.85));
  std::string joint;
  const double step = worst_step(plan, &joint);
  std::printf("[ IK       ] worst step: %.2f x %s's top speed (the old IK: 11.8, waist_roll)\n", step, joint.c_str());
  EXPECT_LT(step, 2.0) << joint;
  // Every hand on its target and every arm at least the clearance floor out of the box.
  const test::Shipped& f = test::shipped();
  for (size_t k = 0; k < plan.hand_targets.size(); ++k) {
    const HandTargets& t = plan.hand_targets[k];
    const Eigen::VectorXd q = plan.q.row(static_cast<Eigen::Index>(k)).transpose();
    if (t.right_active) EXPECT_LT((f.robot.hand_center(q, Hand::Right) - t.right).norm(), 1e-4) << k;
    if (t.left_active) EXPECT_LT((f.robot.hand_center(q, Hand::Left) - t.left).norm(), 1e-4) << k;
    EXPECT_GT(arm_clearance(f.robot, q, t.obstacle), PlanOptions{}.arm_clearance_floor_m - 5e-4) << k;
  }
}

// The one-hand-top strategy on box-30x52: the left forearm's branch ends
// against the box at t = 1.40 s. The old IK jumped to another branch
// (refused as "waist_yaw needs 52 rad/s at t = 1.530 s"); now the refusal names the clearance.
TEST(ArmIk, RefusesNamingTheClearanceWhereTheBranchEnds) {
  try {
    arm_motion(one_hand_top(), test::target_file("box-30x52.json"));
    ADD_FAILURE() << "planned";
  } catch (const PlanError& e) {
    EXPECT_EQ(e.check(), "ik");
    const std::string what = e.what();
    std::printf("[ IK       ] %s\n", what.c_str());
    EXPECT_NE(what.find("IK clearance at sample"), std::string::npos) << what;
    EXPECT_NE(what.find("l_forearm"), std::string::npos) << what;
  }
}
