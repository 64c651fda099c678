// The arms keep out of the box: RobotModel's link points and their Jacobians
// (against finite differences and the hand centre), the arm capsules read from
// the URDF, and, for every shipped feasible target, the IK with the box as the
// obstacle keeps the arm capsules at least IkOptions::arm_clearance outside it at every sample
// (the box's faces rebuilt here from the plan's object and angles) while each
// hand stays on the plan's own hand path.
#include "exemplar/robot/arm_ik.hpp"
#include "exemplar/planner/plan_pipeline.hpp"
#include "exemplar/common/geometry.hpp"
#include "shipped_fixture.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

using namespace exemplar;

namespace {

using test::box_faces;
const test::Shipped& fx() { return test::shipped(); }

}  // namespace

TEST(RobotModel, LinkPointsAndTheirJacobians) {
  const RobotModel& r = fx().robot;
  const auto& caps = r.arm_capsules();
  ASSERT_EQ(caps.size(), 4u);  // upper arm and forearm of each arm
  for (const LinkCapsule& c : caps) {
    EXPECT_TRUE(c.link == "r_upper_arm" || c.link == "r_forearm" || c.link == "l_upper_arm" || c.link == "l_forearm") << c.link;
    EXPECT_GT(c.radius, 0.03);
    EXPECT_GT((c.b - c.a).norm(), 0.15);
  }
  Eigen::VectorXd q = fx().scene.home_pose(r.description());
  for (Eigen::Index i = 0; i < q.size(); ++i) q(i) += 0.1 * std::sin(1.7 * static_cast<double>(i));
  // The hand link's sphere offset is the hand centre.
  EXPECT_LT((r.point_position(q, "l_hand", Eigen::Vector3d(0, 0, -0.08)) - r.hand_center(q, Hand::Left)).norm(), 1e-12);
  for (const char* link : {"r_forearm", "l_upper_arm", "torso"}) {
    const Eigen::Vector3d off(0.01, -0.02, -0.12);
    const Eigen::Matrix3Xd J = r.point_jacobian(q, link, off);
    ASSERT_EQ(J.cols(), 17);
    for (Eigen::Index j = 0; j < q.size(); ++j) {
      Eigen::VectorXd qp = q, qm = q;
      qp(j) += 1e-6;
      qm(j) -= 1e-6;
      const Eigen::Vector3d fd = (r.point_position(qp, link, off) - r.point_position(qm, link, off)) / 2e-6;
      EXPECT_LT((fd - J.col(j)).norm(), 1e-6) << link << " joint " << j;
    }
  }
  EXPECT_THROW(r.point_position(q, "no_such_link", Eigen::Vector3d::Zero()), std::invalid_argument);
}

// The shipped plans' own hand paths (the hand centres of their joint
// trajectories, stand-offs included) with the tumbling box as the obstacle.
TEST(ArmIk, KeepsTheArmsOutOfTheBoxForEveryShippedTarget) {
  const test::Shipped& f = fx();
  IkOptions o;
  o.posture = f.scene.home_pose(f.robot.description());
  o.waist_factor = 10.0;  // keeps the waist off its soft limit zone while the arms clear the box
  const ArmIk ik(f.robot, o);
  const double margin = o.arm_clearance;
  for (const char* name : {"box-30x52", "box-tall", "box-wide", "box-heavy", "prism-pentagon"}) {
    const Target target = parse_target(read_json_file(std::string(EXEMPLAR_DATA "/targets/") + name + ".json"));
    const Plan plan = make_plan(f.demo, target, f.robot, f.scene);
    const ForceTrack& tg = plan.target;
    std::vector<HandTargets> targets(tg.t.size());
    double before = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < tg.t.size(); ++k) {
      const Eigen::VectorXd q = plan.q.row(static_cast<Eigen::Index>(k)).transpose();
      HandTargets& h = targets[k];
      h.right = f.robot.hand_center(q, Hand::Right);
      h.left = f.robot.hand_center(q, Hand::Left);
      h.right_active = h.left_active = true;
      h.obstacle = box_faces(*tg.object, target.object.depth, tg.theta[k], f.scene);
      before = std::min(before, arm_clearance(f.robot, q, h.obstacle, o.capsule_points));
    }
    const auto t0 = std::chrono::steady_clock::now();
    const auto qs = ik.solve(targets);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(qs.size(), targets.size());
    double after = std::numeric_limits<double>::infinity(), worst_hand = 0;
    for (size_t k = 0; k < qs.size(); ++k) {
      const double c = arm_clearance(f.robot, qs[k], targets[k].obstacle, o.capsule_points);
      after = std::min(after, c);
      EXPECT_GE(c, margin - 1e-4) << name << " sample " << k;
      for (Hand hand : {Hand::Right, Hand::Left}) {
        const double d = (f.robot.hand_center(qs[k], hand) - (hand == Hand::Right ? targets[k].right : targets[k].left)).norm();
        worst_hand = std::max(worst_hand, d);
        EXPECT_LT(d, 1e-4) << name << " sample " << k;
      }
    }
    double ik_ms = 0;
    for (const auto& [stage, t] : plan.stage_ms)
      if (stage == "ik") ik_ms = t;
    std::printf("[ CLEAR    ] %s: arm clearance %.1f mm in the plan (ik %.1f ms), %.1f mm with the box as obstacle "
                "(hands within %.1e m, ik %.1f ms)\n", name, 1e3 * before, ik_ms, 1e3 * after, worst_hand, ms);
    // A pathological slowdown only, as a ratio to the plan's own IK stage measured in this
    // process (re-solving from the plan's hand positions took 0.6-0.7 of it on a quiet machine,
    // 0.5-1.1 in the sanitized build beside two closed-loop batches, where an absolute 1 s failed:
    // both took 0.4-1.3 s there).
    EXPECT_LT(ms, 3.0 * ik_ms) << "ms";
  }
}
