// The IK stays on one solution branch (IkOptions::max_step_s): demonstrations
// on which it used to jump between branches (a single 10 ms sample moving
// waist_yaw 0.48 rad, refused as "waist_yaw needs 48 rad/s") give a joint
// trajectory whose every step is within a small multiple of the joints' top
// speeds, or a refusal naming the constraint that ends the branch.
#include "exemplar/planner/plan_pipeline.hpp"
#include "shipped_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <string>

using namespace exemplar;

namespace {

double min_jerk(double x) { return x * x * x * (10 + x * (-15 + 6 * x)); }

// A demonstration like tools/make_demonstration.py's on a w x h box (its
// profile: theta = (pi/2) s((1-a) tau + a tau^2), the centre of mass over the
// pivot at `critical` of T = 3 s), with a right-hand push on the right face
// and a left-hand press on the top.
Demonstration demonstration(double w, double h, double critical, double push_u, double push_end_s, double press_u,
                            double press_start_s) {
  const double T = 3.0, rate = 120.0, tumble = M_PI / 2;
  const double theta_c = M_PI / 2 - std::atan2(h, w);
  double lo = 0, hi = 1;
  for (int i = 0; i < 100; ++i) (min_jerk(0.5 * (lo + hi)) < theta_c / tumble ? lo : hi) = 0.5 * (lo + hi);
  const double a = (critical - 0.5 * (lo + hi)) / (critical - critical * critical);
  Json t = Json::array(), theta = Json::array();
  for (int k = 0; k <= static_cast<int>(T * rate); ++k) {
    const double tau = k / (T * rate);
    t.push_back(k / rate);
    theta.push_back(k == static_cast<int>(T * rate) ? tumble : tumble * min_jerk((1 - a) * tau + a * tau * tau));
  }
  const Json doc = {
      {"format", "exemplar-demonstration"},
      {"version", 1},
      {"object", {{"vertices", {{0.0, 0.0}, {w, 0.0}, {w, h}, {0.0, h}}}, {"mass", 4.5}, {"depth", 0.3}}},
      {"capture_rate", rate},
      {"trajectory", {{"t", t}, {"theta", theta}}},
      {"contacts",
       {{{"name", "push"}, {"hand", "right"}, {"edge", 1}, {"u", push_u}, {"lateral", -0.06}, {"active", {0.0, push_end_s}}},
        {{"name", "press"}, {"hand", "left"}, {"edge", 2}, {"u", press_u}, {"lateral", 0.06}, {"active", {press_start_s, T}}}}},
      {"mu_hand", 0.5},
      {"mu_ground", 6.0}};
  return parse_demonstration(doc);
}

Target box(double w, double h, double mass) {
  return parse_target(Json{{"format", "exemplar-target"},
                           {"version", 1},
                           {"object", {{"vertices", {{0.0, 0.0}, {w, 0.0}, {w, h}, {0.0, h}}}, {"mass", mass}, {"depth", 0.3}}}});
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

// A 0.26 x 0.52 m demonstration planned for its own box: the left forearm
// cannot keep 1 cm from the box on its branch from t = 0.87 s; the old IK
// kept the closest reachable pose (clearance ignored) and at t = 1.02 s
// snapped to another branch (r_elbow 0.93 rad, waist_yaw 0.48 rad in one sample).
TEST(ArmIk, StaysOnItsBranchWhereTheClearanceTightens) {
  const Demonstration demo = demonstration(0.26, 0.52, 0.4, 0.7, 1.65, 0.2, 0.3);
  const Plan plan = arm_motion(demo, box(0.26, 0.52, 4.5));
  std::string joint;
  const double step = worst_step(plan, &joint);
  std::printf("[ IK       ] worst step: %.2f x %s's top speed (before: 15)\n", step, joint.c_str());
  EXPECT_LT(step, 2.5) << joint;  // the old IK: 15 (r_elbow), and waist_yaw 16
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

// A tall-box demonstration (0.24 x 0.50 m) planned for a 0.24 x 0.56 m box:
// the left forearm's branch ends against the box at t = 0.87 s. The old IK
// jumped (waist_yaw "48.6 rad/s at t = 1.010 s"); now the refusal names the clearance.
TEST(ArmIk, RefusesNamingTheClearanceWhereTheBranchEnds) {
  const Demonstration demo = demonstration(0.24, 0.50, 0.4, 0.7, 1.65, 0.25, 0.3);
  try {
    const Plan plan = arm_motion(demo, box(0.24, 0.56, 4.0));
    std::string joint;
    const double step = worst_step(plan, &joint);
    std::printf("[ IK       ] planned, worst step: %.2f x %s's top speed\n", step, joint.c_str());
    EXPECT_LT(step, 2.5) << joint;  // planned: then continuously
  } catch (const PlanError& e) {
    EXPECT_EQ(e.check(), "ik");
    const std::string what = e.what();
    std::printf("[ IK       ] %s\n", what.c_str());
    EXPECT_NE(what.find("IK clearance at sample"), std::string::npos) << what;
    EXPECT_NE(what.find("forearm"), std::string::npos) << what;
  }
}
