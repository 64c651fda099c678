// Physics sanity of the box on the table (issue 5): left alone it stays put;
// tilted past its critical angle it falls onto its next face; tilted less it
// returns. The robot holds its home pose meanwhile (PD + gravity compensation).
#include "sim_test_support.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace exemplar::sim {
namespace {

using test::pd_hold;
using test::plan_gains;
using test::shipped_inputs;

constexpr double kPi = 3.14159265358979323846;

struct BoxRun {
  double max_drift = 0;      // m, COM displacement from the start
  double pivot_slip = 0;     // m, final horizontal displacement of the pivot-edge midpoint
  double final_theta = 0;
  double final_speed = 0;
  int final_table_contacts = 0;
  int max_robot_contacts = 0;
};

BoxRun run_box(SimInputs in, double theta0, double seconds) {
  in.scenario.box.theta = theta0;
  SimWorld w(in.robot, in.q0, in.scene, in.target, in.scenario);
  const test::Gains g = plan_gains(in.robot);
  const Eigen::Vector3d c0 = w.box().pose().translation(), p0 = w.box().pivot_world();
  BoxRun r;
  const int n = static_cast<int>(std::lround(seconds / w.dt()));
  for (int k = 0; k < n; ++k) {
    w.step(pd_hold(w, in.q0, g));
    r.max_drift = std::max(r.max_drift, (w.box().pose().translation() - c0).norm());
    r.max_robot_contacts = std::max(r.max_robot_contacts, w.contacts().robot_contacts());
  }
  r.pivot_slip = (w.box().pivot_world() - p0).head<2>().norm();
  r.final_theta = w.box().theta();
  r.final_speed = w.box().linear_velocity().norm() + w.box().angular_velocity().norm();
  r.final_table_contacts = w.contacts().table_contacts();
  return r;
}

// The critical tilt of the shipped 0.30 x 0.52 m box: the COM above the pivot.
double critical_angle(const SimInputs& in) {
  const Object& o = in.target.object.shape;
  const Eigen::Vector2d d = o.com - o.pivot();
  return std::atan2(d.x(), d.y());
}

TEST(BoxPhysics, LeftAloneDriftsLessThanOneMillimetreInTenSeconds) {
  const BoxRun r = run_box(shipped_inputs(), 0.0, 10.0);
  EXPECT_LT(r.max_drift, 1e-3);
  EXPECT_LT(std::abs(r.final_theta), 1e-4);
  EXPECT_EQ(r.final_table_contacts, 4);
  EXPECT_EQ(r.max_robot_contacts, 0);
}

TEST(BoxPhysics, OverhangingTheTableEdgeItStillRests) {
  // Placed 32 cm farther from the robot, the shipped box's far bottom edge is
  // 2 cm past the table's far edge (0.45 m beyond the pivot; the box is 0.30 m
  // deep), well clear of the robot: the table's edge holds it and it stays flat
  // and put. With contacts at the corners only it kept the two near ones and
  // tipped over the edge.
  SimInputs in = shipped_inputs();
  in.scenario.box.across = -0.32;
  const BoxRun r = run_box(in, 0.0, 2.0);
  EXPECT_EQ(r.max_robot_contacts, 0);
  EXPECT_EQ(r.final_table_contacts, 4) << "two corners and two points on the table's edge";
  EXPECT_LT(std::abs(r.final_theta), 1e-3) << "rad";
  EXPECT_LT(r.max_drift, 1e-3) << "m";
  EXPECT_LT(r.final_speed, 1e-3);
}

TEST(BoxPhysics, TiltedPastItsCriticalAngleFallsOntoItsNextFace) {
  const SimInputs in = shipped_inputs();
  const double crit = critical_angle(in);
  EXPECT_NEAR(crit, std::atan2(0.15, 0.26), 1e-12);
  const BoxRun r = run_box(in, crit + 4 * kPi / 180, 3.0);
  EXPECT_NEAR(r.final_theta, kPi / 2, 0.02);  // resting on the face that was on the left
  EXPECT_EQ(r.final_table_contacts, 4);
  EXPECT_LT(r.final_speed, 1e-2);
  EXPECT_LT(r.pivot_slip, 2e-3);  // mu 6: it rolls over the pivot edge, it does not slide
}

TEST(BoxPhysics, TiltedLessThanItsCriticalAngleReturns) {
  const SimInputs in = shipped_inputs();
  const BoxRun r = run_box(in, critical_angle(in) - 4 * kPi / 180, 3.0);
  EXPECT_NEAR(r.final_theta, 0.0, 0.01);
  EXPECT_EQ(r.final_table_contacts, 4);
  EXPECT_LT(r.final_speed, 1e-2);
  EXPECT_LT(r.pivot_slip, 1e-3);  // it rocks back over the far edge (physically) and settles in place
}

TEST(BoxPhysics, ThePentagonTumblesOntoItsLeaningFaceToo) {
  // prism-pentagon: the left face leans in, so the next face lands at 95.7 deg.
  const SimInputs in = shipped_inputs("prism-pentagon.json");
  const BoxRun r = run_box(in, critical_angle(in) + 4 * kPi / 180, 3.0);
  const Object& o = in.target.object.shape;
  EXPECT_NEAR(r.final_theta, o.tumble_angle, 0.02);
  EXPECT_LT(r.final_speed, 1e-2);
}

}  // namespace
}  // namespace exemplar::sim
