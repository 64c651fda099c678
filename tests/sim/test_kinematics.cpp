// The ODE humanoid against the planner's KDL model of the same URDF: hand
// centres agree to 1 mm at random poses (placed, and reached by motion under
// PD), the hinges read back the angles they were set to and stay assembled,
// and from rest the limp robot's first-step accelerations are KDL's M^-1 (-g).
// A robot the simulator cannot build (a fixed joint) is refused naming the file.
#include "sim_test_support.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <random>
#include <sstream>

namespace exemplar::sim {
namespace {

using test::planner_model;

Eigen::VectorXd random_pose(const RobotDescription& r, std::mt19937_64& gen, double margin = 0.05) {
  Eigen::VectorXd q(r.dof());
  for (size_t j = 0; j < r.dof(); ++j) {
    std::uniform_real_distribution<double> u(r.joints[j].lower + margin, r.joints[j].upper - margin);
    q(static_cast<Eigen::Index>(j)) = u(gen);
  }
  return q;
}

double worst_anchor_gap(const OdeRobot& robot) {
  double worst = 0;
  for (size_t j = 0; j < robot.dof(); ++j) {
    dVector3 a, b;
    dJointGetHingeAnchor(robot.joint(static_cast<int>(j)), a);
    dJointGetHingeAnchor2(robot.joint(static_cast<int>(j)), b);
    worst = std::max(worst, Eigen::Vector3d(a[0] - b[0], a[1] - b[1], a[2] - b[2]).norm());
  }
  return worst;
}

TEST(Kinematics, JointOrderAndMassAreThePlannersOnes) {
  const SimInputs in = test::shipped_inputs();
  ASSERT_EQ(in.robot.dof(), planner_model().dof());
  for (size_t j = 0; j < in.robot.dof(); ++j) {
    EXPECT_EQ(in.robot.joints[j].name, planner_model().joints()[j].name);
    EXPECT_DOUBLE_EQ(in.robot.joints[j].effort, planner_model().joints()[j].effort);
  }
  double mass = 0;
  for (size_t i = 1; i < in.robot.links.size(); ++i) mass += in.robot.links[i].mass;
  EXPECT_NEAR(mass, planner_model().mass(), 1e-9);
}

TEST(Kinematics, HandCentresAgreeWithRobotModelAtRandomPoses) {
  const SimInputs in = test::shipped_inputs();
  SimWorld w(in.robot, in.q0, in.scene, in.target, in.scenario);
  std::mt19937_64 gen(5);
  for (int trial = 0; trial < 200; ++trial) {
    const Eigen::VectorXd q = random_pose(in.robot, gen);
    w.robot().set_pose(q);
    EXPECT_LT((w.robot().q() - q).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_LT(worst_anchor_gap(w.robot()), 1e-9);
    for (int h = 0; h < 2; ++h) {
      const Eigen::Vector3d kdl = planner_model().hand_center(q, h == 0 ? Hand::Right : Hand::Left);
      EXPECT_LT((w.robot().hand_center(h) - kdl).norm(), 1e-3) << "trial " << trial << " hand " << h;
    }
  }
  EXPECT_DOUBLE_EQ(w.robot().hand_radius(0), planner_model().hand_radius());
}

TEST(Kinematics, HandCentresStillAgreeAfterMotionUnderPd) {
  // Smooth moves (minimum jerk, 0.4 s) between random poses within 0.5 rad of
  // home under the plans' PD gains: the joints must not come apart (anchor
  // gap) and ODE's bodies must sit where KDL puts the measured angles.
  const SimInputs in = test::shipped_inputs();
  SimWorld w(in.robot, in.q0, in.scene, in.target, in.scenario);
  test::Gains g = test::plan_gains(in.robot);
  g.kd(7) = g.kd(14) = 0.4;  // wrist_yaw within its 1 kHz damping limit (test_joint_control.cpp)
  std::mt19937_64 gen(11);
  double worst_hand = 0, worst_gap = 0;
  for (int leg = 0; leg < 4; ++leg) {
    Eigen::VectorXd goal(in.robot.dof());
    for (size_t j = 0; j < in.robot.dof(); ++j) {
      const Eigen::Index i = static_cast<Eigen::Index>(j);
      std::uniform_real_distribution<double> u(std::max(in.robot.joints[j].lower + 0.1, in.q0(i) - 0.5),
                                               std::min(in.robot.joints[j].upper - 0.1, in.q0(i) + 0.5));
      goal(i) = u(gen);
    }
    const Eigen::VectorXd start = w.robot().q();
    for (int k = 0; k < 500; ++k) {
      const double s = std::min(1.0, k / 400.0), m = s * s * s * (10 - 15 * s + 6 * s * s);
      w.step(test::pd_hold(w, start + m * (goal - start), g));
      if (k % 10 != 0) continue;
      const Eigen::VectorXd q = w.robot().q();
      for (int h = 0; h < 2; ++h)
        worst_hand = std::max(worst_hand, (w.robot().hand_center(h) -
                                           planner_model().hand_center(q, h == 0 ? Hand::Right : Hand::Left)).norm());
      worst_gap = std::max(worst_gap, worst_anchor_gap(w.robot()));
    }
  }
  EXPECT_LT(worst_hand, 1e-3);
  EXPECT_LT(worst_gap, 1e-4);
}

TEST(Kinematics, FirstStepAccelerationOfTheLimpRobotIsKdlsForwardDynamics) {
  const SimInputs in = test::shipped_inputs();
  SimWorld w(in.robot, in.q0, in.scene, in.target, in.scenario);
  const Eigen::Index n = static_cast<Eigen::Index>(in.robot.dof());
  const Eigen::VectorXd q = in.q0, zero = Eigen::VectorXd::Zero(n);
  const Eigen::VectorXd gravity = planner_model().inverse_dynamics(q, zero, zero);
  Eigen::MatrixXd mass(n, n);
  for (Eigen::Index i = 0; i < n; ++i)
    mass.col(i) = planner_model().inverse_dynamics(q, zero, Eigen::VectorXd::Unit(n, i)) - gravity;
  const Eigen::VectorXd qdd = mass.ldlt().solve(-gravity);
  w.step(zero);
  const Eigen::VectorXd ode_qdd = w.robot().qd() / w.dt();
  EXPECT_LT((ode_qdd - qdd).norm(), 0.01 * qdd.norm()) << "ODE " << ode_qdd.transpose() << "\nKDL " << qdd.transpose();
}

TEST(Kinematics, TorquesAreClampedToTheEffortLimits) {
  const SimInputs in = test::shipped_inputs();
  SimWorld w(in.robot, in.q0, in.scene, in.target, in.scenario);
  Eigen::VectorXd tau = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(in.robot.dof()), 1e4);
  tau(3) = -1e4;
  tau(4) = NAN;
  w.step(tau);
  for (size_t j = 0; j < in.robot.dof(); ++j) {
    const double expected = j == 3 ? -in.robot.joints[j].effort : (j == 4 ? 0.0 : in.robot.joints[j].effort);
    EXPECT_DOUBLE_EQ(w.applied_torque()(static_cast<Eigen::Index>(j)), expected) << in.robot.joints[j].name;
  }
}

// The robot comes from exemplar_common's RobotDescription (the one read of
// the URDF); what the simulator cannot build is refused with the file's name.
TEST(Kinematics, RobotsTheSimulatorCannotBuildAreRefused) {
  std::ifstream in(EXEMPLAR_DATA "/robot/humanoid.urdf", std::ios::binary);
  std::ostringstream buf;
  buf << in.rdbuf();
  std::string xml = buf.str();
  xml.replace(xml.find("</robot>"), 8, R"(  <link name="camera"/>
  <joint name="camera_mount" type="fixed">
    <parent link="torso"/><child link="camera"/><origin xyz="0 0 0.3" rpy="0 0 0"/>
  </joint>
</robot>)");
  const std::string path = testing::TempDir() + "/exemplar_sim_fixed_camera_" +
                           testing::UnitTest::GetInstance()->current_test_info()->name() + ".urdf";  // per test: ctest runs them in parallel
  std::ofstream(path, std::ios::binary) << xml;
  const RobotDescription d = RobotDescription::load(path);  // the planner's rules allow a fixed joint
  try {
    check_simulable(d, path);
    FAIL() << "accepted a fixed joint";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("'camera_mount' is not revolute"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  InputPaths p = test::shipped_paths();
  p.robot = path;
  EXPECT_THROW(load_inputs(p), std::runtime_error);
  EXPECT_NO_THROW(check_simulable(test::shipped_inputs().robot, "shipped"));
}

}  // namespace
}  // namespace exemplar::sim
