// Scene and ArmIk: the scene file's frame, and inverse kinematics over
// synthetic tumbling trajectories in that scene (the typical push / press
// contacts, the box rotated 0..90 degrees about its pivot): every active hand
// on its target, joints within limits, joint velocities (100 Hz finite
// differences) within the velocity limits, and IkError naming the sample
// where a target is out of reach.
#include "exemplar/robot/arm_ik.hpp"
#include "exemplar/common/input_error.hpp"
#include "exemplar/common/scene.hpp"

#include <Eigen/Geometry>
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>

using namespace exemplar;

namespace {

const RobotModel& robot() {
  static const RobotModel r = RobotModel::load(EXEMPLAR_DATA "/robot/humanoid.urdf");
  return r;
}
const Scene& scene() {
  static const Scene s = Scene::load(EXEMPLAR_DATA "/scene.json");
  return s;
}

constexpr double kRate = 100.0;  // Hz

// The typical contacts on a w x h box tumbled by theta about its pivot: right
// hand "push" on the right face at 0.8 h (lateral -0.06), left hand "press"
// on the top at 0.75 w (lateral +0.06). Hand-centre target = contact point +
// hand radius along the outward surface normal, mapped to world by the scene.
HandTargets tumble_targets(const Scene& s, double w, double h, double theta) {
  const Eigen::Rotation2Dd R(theta);
  const double r = robot().hand_radius();
  const Eigen::Vector2d push(w, 0.8 * h), push_out(1, 0);
  const Eigen::Vector2d press(0.75 * w, h), press_out(0, 1);
  HandTargets t;
  t.right = s.to_world(R * push, -0.06) + r * s.dir_to_world(R * push_out);
  t.left = s.to_world(R * press, 0.06) + r * s.dir_to_world(R * press_out);
  t.right_active = t.left_active = true;
  return t;
}

std::vector<HandTargets> tumble(const Scene& s, double w, double h, int samples) {
  std::vector<HandTargets> out;
  for (int k = 0; k < samples; ++k) out.push_back(tumble_targets(s, w, h, M_PI / 2 * k / (samples - 1)));
  return out;
}

IkOptions scene_options() {
  IkOptions o;
  o.posture = scene().home_pose(robot().description());
  return o;
}

// Every check the next stage relies on; returns the worst velocity / limit ratio.
double check_plan(const std::vector<HandTargets>& targets, const std::vector<Eigen::VectorXd>& q,
                  const std::string& what) {
  const RobotModel& r = robot();
  EXPECT_EQ(q.size(), targets.size()) << what;
  double worst_v = 0;
  for (size_t k = 0; k < q.size(); ++k) {
    if (targets[k].right_active) {
      EXPECT_LT((r.hand_center(q[k], Hand::Right) - targets[k].right).norm(), 1e-4) << what << " sample " << k;
    }
    if (targets[k].left_active) {
      EXPECT_LT((r.hand_center(q[k], Hand::Left) - targets[k].left).norm(), 1e-4) << what << " sample " << k;
    }
    for (size_t j = 0; j < r.dof(); ++j) {
      const JointInfo& J = r.joints()[j];
      const auto i = static_cast<Eigen::Index>(j);
      EXPECT_GE(q[k](i), J.lower) << what << " " << J.name << " sample " << k;
      EXPECT_LE(q[k](i), J.upper) << what << " " << J.name << " sample " << k;
      if (k) {
        const double v = std::abs(q[k](i) - q[k - 1](i)) * kRate;
        worst_v = std::max(worst_v, v / J.velocity);
        EXPECT_LE(v, J.velocity) << what << " " << J.name << " sample " << k;
      }
    }
  }
  return worst_v;
}

}  // namespace

TEST(Scene, LoadsTheTaskFrame) {
  const Scene& s = scene();
  EXPECT_LT((s.up - Eigen::Vector3d::UnitZ()).norm(), 1e-12);
  EXPECT_LT((s.plane_x - Eigen::Vector3d(0, -1, 0)).norm(), 1e-12);  // frontal plane, tipping to the left
  EXPECT_LT((s.axis - s.plane_x.cross(s.up)).norm(), 1e-12);
  EXPECT_DOUBLE_EQ(s.pivot.z(), s.table_height);
  EXPECT_DOUBLE_EQ(s.gravity, 9.81);
  EXPECT_LT((s.to_world({0, 0}, 0) - s.pivot).norm(), 1e-15);
  EXPECT_LT((s.to_world({0.3, 0.2}, 0.05) - (s.pivot + 0.3 * s.plane_x + 0.2 * s.up + 0.05 * s.axis)).norm(), 1e-15);
  EXPECT_LT((s.dir_to_world({1, 0}) - s.plane_x).norm(), 1e-15);
  // Counter-clockwise in the planar frame is a right-handed turn about the axis.
  const Eigen::Vector2d p(0.3, 0.4);
  const Eigen::Vector3d turned = s.to_world(Eigen::Rotation2Dd(0.3) * p, 0) - s.pivot;
  EXPECT_LT((turned - Eigen::AngleAxisd(0.3, s.axis) * (s.to_world(p, 0) - s.pivot)).norm(), 1e-12);

  const Eigen::VectorXd home = s.home_pose(robot().description());
  ASSERT_EQ(home.size(), 17);
  EXPECT_DOUBLE_EQ(home(robot().joint_index("r_elbow")), 1.6);
  EXPECT_DOUBLE_EQ(home(robot().joint_index("l_shoulder_pitch")), -0.2);
  // The ready pose keeps the hands in front of the belly, clear of the table and of a 0.30 m deep box.
  for (Hand hand : {Hand::Right, Hand::Left}) {
    const Eigen::Vector3d c = robot().hand_center(home, hand);
    EXPECT_LT(c.x() + robot().hand_radius(), s.pivot.x() - 0.15 - 0.03);
    EXPECT_GT(c.z() - robot().hand_radius(), s.table_height + 0.1);
  }
  EXPECT_GT((robot().hand_center(home, Hand::Right) - robot().hand_center(home, Hand::Left)).norm(), 0.15);
}

TEST(Scene, LoadErrorsNameTheScene) {
  const std::string path = testing::TempDir() + "/exemplar_bad_scene_" +
                           testing::UnitTest::GetInstance()->current_test_info()->name() + ".json";  // per test: ctest runs them in parallel
  auto error = [&](const std::string& text) -> std::string {
    std::ofstream(path) << text;
    try {
      Scene::load(path);
    } catch (const InputError& e) {
      EXPECT_EQ(e.field(), "scene");
      return e.what();
    }
    return "loaded";
  };
  const std::string good = R"({"format": "exemplar-scene", "version": 1, "table_height": -0.15,
      "pivot": [0.4, 0.05, -0.15], "plane_x": [0, -1, 0], "up": [0, 0, 1], "axis": [-1, 0, 0],
      "gravity": 9.81, "home": {"r_elbow": 1.0}})";
  EXPECT_EQ(error(good), "loaded");
  auto with = [&](const std::string& from, const std::string& to) {
    std::string t = good;
    t.replace(t.find(from), from.size(), to);
    return error(t);
  };
  EXPECT_NE(error("{").find("not valid JSON"), std::string::npos);
  EXPECT_NE(with("exemplar-scene", "scene").find("format"), std::string::npos);
  EXPECT_NE(with("\"version\": 1", "\"version\": 2").find("version"), std::string::npos);
  EXPECT_NE(with("\"axis\": [-1, 0, 0]", "\"axis\": [1, 0, 0]").find("plane_x x up"), std::string::npos);
  EXPECT_NE(with("\"plane_x\": [0, -1, 0]", "\"plane_x\": [0, -2, 0]").find("unit"), std::string::npos);
  EXPECT_NE(with("[0.4, 0.05, -0.15]", "[0.4, 0.05, 0]").find("table top"), std::string::npos);
  EXPECT_NE(with("\"gravity\": 9.81, ", "").find("missing \"gravity\""), std::string::npos);
  try {
    Scene::load("/nonexistent/scene.json");
    ADD_FAILURE() << "loaded a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "scene");
  }
  // Home names are checked against the robot, and angles against its limits.
  std::string knee = good;
  knee.replace(knee.find("\"r_elbow\""), 9, "\"r_knee\"");
  std::ofstream(path) << knee;
  EXPECT_THROW(Scene::load(path).home_pose(robot().description()), InputError);
  std::string bent = good;
  bent.replace(bent.find("1.0}"), 3, "3.0");
  std::ofstream(path) << bent;
  EXPECT_THROW(Scene::load(path).home_pose(robot().description()), InputError);
}

// The paper's two boxes (and the tall and wide shipped targets) through the
// whole tumble at 100 Hz (300 samples, 3 s).
TEST(ArmIk, TracksTheTumblingContactsOfThePapersBoxes) {
  const ArmIk ik(robot(), scene_options());
  for (const auto& [w, h] : {std::pair{0.32, 0.44}, std::pair{0.30, 0.52}, std::pair{0.30, 0.60}, std::pair{0.45, 0.40}}) {
    const auto targets = tumble(scene(), w, h, 301);
    const auto t0 = std::chrono::steady_clock::now();
    const auto q = ik.solve(targets);
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    char name[64];
    std::snprintf(name, sizeof name, "box %.2f x %.2f", w, h);
    const double v = check_plan(targets, q, name);
    std::printf("[ IK       ] %s: 301 samples in %.1f ms, peak |qd| = %.2f of its limit\n", name, ms, v);
    EXPECT_LT(ms, 1000.0);  // typically ~20 ms; the bound only catches a pathological slowdown
  }
}

// Every box from 0.25 to 0.55 m in either dimension, with the box placed up
// to 4 cm off the scene's pivot and the table 3 cm off its height.
TEST(ArmIk, ReachesEveryBoxSizeAroundTheScenePivot) {
  const ArmIk ik(robot(), scene_options());
  for (double dz : {-0.03, 0.03})
    for (double dx : {-0.04, 0.04})
      for (double dy : {-0.04, 0.04}) {
        Scene s = scene();
        s.table_height += dz;
        s.pivot += Eigen::Vector3d(dx, dy, dz);
        for (double w : {0.25, 0.55})
          for (double h : {0.25, 0.55}) {
            const auto targets = tumble(s, w, h, 151);
            char name[96];
            std::snprintf(name, sizeof name, "box %.2f x %.2f, pivot %+.2f %+.2f %+.2f", w, h, dx, dy, dz);
            try {
              const auto q = ik.solve(targets);
              // 151 samples over the 90 degrees: a 1.5 s tumble; velocities checked at 100 Hz.
              check_plan(targets, q, name);
            } catch (const IkError& e) {
              ADD_FAILURE() << name << ": " << e.what();
            }
          }
      }
}

TEST(ArmIk, InactiveHandKeepsANaturalPoseNearItsLastOne) {
  const RobotModel& r = robot();
  const IkOptions o = scene_options();
  const ArmIk ik(r, o);
  auto targets = tumble(scene(), 0.32, 0.44, 301);
  for (size_t k = 100; k < targets.size(); ++k) targets[k].left_active = false;  // left lets go at 1 s
  const auto q = ik.solve(targets);
  check_plan(targets, q, "left hand released");
  // Its arm relaxes toward the home pose within the next 2 s: no jump in
  // position or velocity, and near where it was for the first 0.1 s.
  double v_max = 0, a_max = 0;
  for (size_t k = 100; k + 1 < q.size(); ++k) {
    v_max = std::max(v_max, (q[k] - q[k - 1]).segment(10, 7).cwiseAbs().maxCoeff() * kRate);
    a_max = std::max(a_max, (q[k + 1] - 2 * q[k] + q[k - 1]).segment(10, 7).cwiseAbs().maxCoeff() * kRate * kRate);
  }
  EXPECT_LT(v_max, 1.0);
  EXPECT_LT(a_max, 25.0);
  EXPECT_LT((q[110] - q[99]).segment(10, 7).cwiseAbs().maxCoeff(), 0.1);
  EXPECT_LT((q.back() - o.posture).segment(10, 7).norm(), 0.25 * (q[99] - o.posture).segment(10, 7).norm());
}

TEST(ArmIk, FollowsAReferenceTrajectory) {
  const RobotModel& r = robot();
  const Eigen::VectorXd home = scene().home_pose(r.description());
  std::vector<Eigen::VectorXd> ref;
  std::vector<HandTargets> none(200);
  for (int k = 0; k < 200; ++k) {
    Eigen::VectorXd q = home;
    q(r.joint_index("waist_yaw")) = 0.3 * std::sin(k / 30.0);
    q(r.joint_index("l_elbow")) = 1.3 + 0.4 * std::sin(k / 20.0);
    ref.push_back(q);
  }
  // No contact: the reference itself, without lag.
  const auto free = ArmIk(r).solve(none, &ref);
  for (size_t k = 0; k < ref.size(); ++k) EXPECT_LT((free[k] - ref[k]).norm(), 1e-5) << k;
  // With the right hand held on a point, the left arm still follows its reference.
  std::vector<HandTargets> hold(200);
  for (auto& t : hold) t.right = r.hand_center(home, Hand::Right), t.right_active = true;
  const auto q = ArmIk(r).solve(hold, &ref);
  check_plan(hold, q, "hold");
  for (size_t k = 0; k < ref.size(); ++k)
    EXPECT_NEAR(q[k](r.joint_index("l_elbow")), ref[k](r.joint_index("l_elbow")), 0.02) << k;
  ref.pop_back();
  EXPECT_THROW(ArmIk(r).solve(hold, &ref), std::invalid_argument);  // one reference per sample
}

TEST(ArmIk, UnreachableTargetNamesTheSampleAndHand) {
  const ArmIk ik(robot(), scene_options());
  auto targets = tumble(scene(), 0.32, 0.44, 301);
  targets[150].right += Eigen::Vector3d(0.8, 0, 0);  // 0.8 m beyond the box
  try {
    ik.solve(targets);
    FAIL() << "solved an unreachable target";
  } catch (const IkError& e) {
    EXPECT_EQ(e.sample, 150u);
    EXPECT_EQ(e.hand, Hand::Right);
    EXPECT_GT(e.distance, 0.1);
    EXPECT_LT(e.distance, 0.8);
    const std::string what = e.what();
    EXPECT_EQ(what.rfind("IK unreachable at sample 150: right hand ", 0), 0u) << what;
    EXPECT_NE(what.find(" mm from its contact point"), std::string::npos) << what;
    EXPECT_EQ(what.find("left"), std::string::npos) << what;
  }
  // A target drifting out of reach fails at the first sample beyond the arm.
  std::vector<HandTargets> drift(100);
  for (size_t k = 0; k < drift.size(); ++k) {
    drift[k].left = Eigen::Vector3d(0.3 + 0.01 * static_cast<double>(k), 0.3, 0.2);
    drift[k].left_active = true;
  }
  try {
    ArmIk(robot()).solve(drift);
    FAIL() << "reached 1.3 m ahead";
  } catch (const IkError& e) {
    EXPECT_EQ(e.hand, Hand::Left);
    EXPECT_GT(e.sample, 20u);
    EXPECT_LT(e.sample, 99u);
    EXPECT_LT(e.distance, 0.02);  // it fails as soon as the target leaves the workspace
    EXPECT_NE(std::string(e.what()).find("left hand"), std::string::npos) << e.what();
  }
}
