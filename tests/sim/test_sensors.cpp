// Sensors as the robot would have them: encoder quantisation, the vision
// system's 60 Hz schedule, 20 ms latency, noise level and seeding, and the
// ground truth's hand contact forces (Newton's third law against the box).
#include "encoders.hpp"
#include "exemplar/planner/plan_pipeline.hpp"
#include "exemplar/planner/problem_json.hpp"
#include "ground_truth.hpp"
#include "sim_test_support.hpp"
#include "vision.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace exemplar::sim {
namespace {

TEST(Encoders, QuantiseToTheResolution) {
  EXPECT_DOUBLE_EQ(quantise(0.12345, 0.001), 0.123);
  EXPECT_DOUBLE_EQ(quantise(-0.0006, 0.001), -0.001);
  EXPECT_DOUBLE_EQ(quantise(0.3, 0), 0.3);
  const SimInputs in = test::shipped_inputs();
  SimWorld w(in.robot, in.q0, in.scene, in.target, in.scenario);
  const EncoderParams params;
  const exemplar::joint_state_t s = Encoders(params).read(w.robot(), w.applied_torque(), 7, 7000, 5);
  EXPECT_EQ(s.step, 7);
  EXPECT_EQ(s.utime, 7000);
  EXPECT_EQ(s.drive_flags, 5);
  ASSERT_EQ(s.num_joints, 17);
  for (int j = 0; j < 17; ++j) {
    const double counts = s.position[j] / params.position_resolution;
    EXPECT_NEAR(counts, std::round(counts), 1e-3) << "joint " << j;
    EXPECT_LE(std::abs(s.position[j] - in.q0(j)), 0.5 * params.position_resolution + 1e-7);
  }
}

struct VisionRun {
  std::vector<exemplar::box_state_t> messages;
  std::vector<int64_t> publish_steps;
};

VisionRun run_vision(const VisionParams& params, uint64_t seed, int steps) {
  const SimInputs in = test::shipped_inputs();
  SimWorld w(in.robot, in.q0, in.scene, in.target, in.scenario);
  Vision v(params, in.scene, seed);
  VisionRun r;
  for (int k = 0; k <= steps; ++k)
    for (const exemplar::box_state_t& m : v.update(k * 1000, 0, w.box())) {
      r.messages.push_back(m);
      r.publish_steps.push_back(k);
    }
  return r;
}

TEST(Vision, SixtyHertzWithTwentyMillisecondsLatency) {
  const VisionRun r = run_vision(VisionParams{}, 1, 1000);
  ASSERT_EQ(r.messages.size(), 59u) << "captures at 0, 16.7, ... 966.7 ms (taken at 967 ms), each out 20 ms later";
  for (size_t i = 0; i < r.messages.size(); ++i) {
    const int64_t capture = std::llround(static_cast<double>(i) * 1e6 / 60);
    const int64_t capture_step_us = ((capture + 999) / 1000) * 1000;  // the first step at or after it
    EXPECT_EQ(r.messages[i].capture_utime, capture_step_us);
    EXPECT_EQ(r.messages[i].utime - r.messages[i].capture_utime, 20000);
    EXPECT_EQ(r.publish_steps[i] * 1000, r.messages[i].utime);
    EXPECT_TRUE(r.messages[i].valid);
  }
}

TEST(Vision, NoiseHasTheConfiguredSpreadAndRepeatsWithTheSeed) {
  VisionParams p;
  p.position_noise = 0.002;
  p.angle_noise = 0.01;
  p.rate = 1000;
  p.latency = 0;
  const VisionRun a = run_vision(p, 3, 4000), b = run_vision(p, 3, 4000), c = run_vision(p, 4, 4000);
  const SimInputs in = test::shipped_inputs();
  double sx = 0, st = 0;
  for (const auto& m : a.messages) {
    sx += std::pow(m.position[0] - in.scene.pivot.x(), 2);
    st += std::pow(static_cast<double>(m.theta), 2);
  }
  const double n = static_cast<double>(a.messages.size());
  EXPECT_NEAR(std::sqrt(sx / n), 0.002, 0.0002);
  EXPECT_NEAR(std::sqrt(st / n), 0.01, 0.0015) << "theta sees the in-plane part of the rotation noise";
  ASSERT_EQ(a.messages.size(), b.messages.size());
  bool differs = false;
  for (size_t i = 0; i < a.messages.size(); ++i) {
    EXPECT_EQ(a.messages[i].position[0], b.messages[i].position[0]);
    EXPECT_EQ(a.messages[i].theta, b.messages[i].theta);
    differs |= a.messages[i].position[0] != c.messages[i].position[0];
  }
  EXPECT_TRUE(differs) << "another seed, other noise";
}

TEST(GroundTruth, HandForceOnTheBoxBalancesThePushWhileItStaysPut) {
  // The plan's first posture puts the right hand on the box's right face; a
  // gentle PD push (below the 7.9 N m that tips it) must show up as the hand's
  // contact force, pointing into the box, while the box stays at rest.
  SimInputs in = test::shipped_inputs();
  const Demonstration demo = parse_demonstration(read_json_file(EXEMPLAR_DATA "/demonstration.json"));
  in.q0 = make_plan(demo, in.target, test::planner_model(), in.scene).q.row(0).transpose();
  in.scenario.arms_with_box = false;  // the shipped plan's left forearm starts inside the box (sim/README.md)
  SimWorld w(in.robot, in.q0, in.scene, in.target, in.scenario);
  test::Gains g = test::plan_gains(in.robot);
  g.kd(7) = g.kd(14) = 0.4;
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(17);
  const Eigen::Vector3d push = 8.0 * -in.scene.plane_x;  // N on the box, into its right face
  const Eigen::VectorXd ff = test::planner_model().contact_torques(in.q0, push, Eigen::Vector3d::Zero());
  for (int k = 0; k < 1000; ++k) w.step(test::pd_hold(w, in.q0, g) + ff);
  const exemplar::sim_truth_t t = ground_truth(w, 1000000);
  ASSERT_TRUE(t.hand_in_contact[0]);
  EXPECT_FALSE(t.hand_in_contact[1]);
  const Eigen::Vector3d f(t.hand_force[0], t.hand_force[1], t.hand_force[2]);
  EXPECT_GT(f.dot(-in.scene.plane_x), 5.0) << f.transpose();
  EXPECT_LT(f.norm(), 15.0);
  EXPECT_LT(std::abs(t.box_theta), 1e-3);
  const Eigen::Vector3d point(t.hand_point[0], t.hand_point[1], t.hand_point[2]);
  EXPECT_NEAR(point.y(), in.scene.pivot.y() - 0.30, 1e-3) << "on the box's right face";
  EXPECT_EQ(t.table_contacts, 4);
  EXPECT_EQ(t.box_num_vertices, 4);
  EXPECT_FLOAT_EQ(t.box_depth, 0.30f);
}

}  // namespace
}  // namespace exemplar::sim
