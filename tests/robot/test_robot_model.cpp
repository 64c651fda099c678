// RobotModel: the humanoid URDF as loaded through KDL. Forward kinematics
// against hand-computed poses (which also pin the documented sign
// conventions), Jacobians against finite differences, inverse dynamics against
// the gradient of the potential energy and the structure of the mass matrix,
// contact torques against J^T f, and the load errors.
#include "exemplar/common/input_error.hpp"
#include "exemplar/robot/robot_model.hpp"

#include <Eigen/Cholesky>
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>
#include <random>
#include <sstream>

using namespace exemplar;

namespace {

const std::string kUrdf = EXEMPLAR_DATA "/robot/humanoid.urdf";

const RobotModel& humanoid() {
  static const RobotModel r = RobotModel::load(kUrdf);
  return r;
}

Eigen::VectorXd zero() { return Eigen::VectorXd::Zero(17); }

Eigen::VectorXd with(std::initializer_list<std::pair<const char*, double>> set) {
  Eigen::VectorXd q = zero();
  for (const auto& [name, v] : set) {
    const int i = humanoid().joint_index(name);
    EXPECT_GE(i, 0) << name;
    q(i) = v;
  }
  return q;
}

Eigen::VectorXd random_pose(std::mt19937& rng) {
  Eigen::VectorXd q(17);
  for (int i = 0; i < 17; ++i) {
    const JointInfo& j = humanoid().joints()[static_cast<size_t>(i)];
    q(i) = std::uniform_real_distribution<double>(j.lower, j.upper)(rng);
  }
  return q;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

uint32_t crc32_bitwise(const std::string& bytes) {  // independent of the table-driven one
  uint32_t c = 0xFFFFFFFFu;
  for (unsigned char b : bytes) {
    c ^= b;
    for (int k = 0; k < 8; ++k) c = (c >> 1) ^ (0xEDB88320u & (0u - (c & 1u)));
  }
  return ~c;
}

// Loads a variant of the humanoid with `from` replaced by `to` (the first
// match, or every one); returns the InputError's message.
std::string load_error(const std::string& from, const std::string& to, bool all = false) {
  std::string xml = slurp(kUrdf);
  size_t at = xml.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  for (; at != std::string::npos; at = all ? xml.find(from, at + to.size()) : std::string::npos)
    xml.replace(at, from.size(), to);
  const std::string path = testing::TempDir() + "/exemplar_bad_robot_" +
                           testing::UnitTest::GetInstance()->current_test_info()->name() + ".urdf";  // per test: ctest runs them in parallel
  std::ofstream(path, std::ios::binary) << xml;
  try {
    RobotModel::load(path);
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "robot");
    return e.what();
  }
  return "loaded";
}

#define EXPECT_VEC_NEAR(a, b, tol) EXPECT_LT(((a) - (b)).norm(), tol) << "got " << (a).transpose() << " want " << (b).transpose()

}  // namespace

TEST(RobotModel, LoadsTheHumanoidInItsJointOrder) {
  const RobotModel& r = humanoid();
  EXPECT_EQ(r.name(), "exemplar_humanoid");
  ASSERT_EQ(r.dof(), 17u);
  const char* names[] = {"waist_yaw", "waist_pitch", "waist_roll",
                         "r_shoulder_pitch", "r_shoulder_roll", "r_shoulder_yaw", "r_elbow",
                         "r_wrist_yaw", "r_wrist_pitch", "r_wrist_roll",
                         "l_shoulder_pitch", "l_shoulder_roll", "l_shoulder_yaw", "l_elbow",
                         "l_wrist_yaw", "l_wrist_pitch", "l_wrist_roll"};
  for (size_t i = 0; i < 17; ++i) {
    const JointInfo& j = r.joints()[i];
    EXPECT_EQ(j.name, names[i]);
    EXPECT_EQ(r.joint_index(names[i]), static_cast<int>(i));
    EXPECT_LT(j.lower, 0.0 + 1e-12) << j.name;
    EXPECT_GE(j.upper, 0.0) << j.name;
    EXPECT_GE(j.velocity, 3.0) << j.name;
    EXPECT_LE(j.velocity, 6.0) << j.name;
    EXPECT_GE(j.effort, 20.0) << j.name;
    EXPECT_LE(j.effort, 150.0) << j.name;
  }
  EXPECT_EQ(r.joint_index("nope"), -1);
  EXPECT_DOUBLE_EQ(r.hand_radius(), 0.04);
  EXPECT_EQ(r.identity(), crc32_bitwise(slurp(kUrdf)));
  EXPECT_NEAR(r.mass(), 38.1, 1e-9);  // all links but the welded pelvis
  EXPECT_VEC_NEAR(r.home(), zero(), 1e-15);
}

TEST(RobotModel, ForwardKinematicsMatchesHandComputedPoses) {
  const RobotModel& r = humanoid();
  // Shoulders 0.45 m up and 0.20 m out; shoulder to hand centre 0.30 + 0.27 + 0.08.
  EXPECT_VEC_NEAR(r.hand_center(zero(), Hand::Right), Eigen::Vector3d(0, -0.2, -0.2), 1e-12);
  EXPECT_VEC_NEAR(r.hand_center(zero(), Hand::Left), Eigen::Vector3d(0, 0.2, -0.2), 1e-12);
  const double h = M_PI / 2;
  // Shoulder flexion raises the arm forward (+x) on both sides.
  EXPECT_VEC_NEAR(r.hand_center(with({{"r_shoulder_pitch", h}}), Hand::Right), Eigen::Vector3d(0.65, -0.2, 0.45), 1e-12);
  EXPECT_VEC_NEAR(r.hand_center(with({{"l_shoulder_pitch", h}}), Hand::Left), Eigen::Vector3d(0.65, 0.2, 0.45), 1e-12);
  // Abduction raises each arm out to its own side.
  EXPECT_VEC_NEAR(r.hand_center(with({{"r_shoulder_roll", h}}), Hand::Right), Eigen::Vector3d(0, -0.85, 0.45), 1e-12);
  EXPECT_VEC_NEAR(r.hand_center(with({{"l_shoulder_roll", h}}), Hand::Left), Eigen::Vector3d(0, 0.85, 0.45), 1e-12);
  // Elbow flexion brings the forearm forward; internal rotation then swings it inward.
  EXPECT_VEC_NEAR(r.hand_center(with({{"r_elbow", h}}), Hand::Right), Eigen::Vector3d(0.35, -0.2, 0.15), 1e-12);
  EXPECT_VEC_NEAR(r.hand_center(with({{"r_elbow", h}, {"r_shoulder_yaw", h}}), Hand::Right),
                  Eigen::Vector3d(0, 0.15, 0.15), 1e-12);
  EXPECT_VEC_NEAR(r.hand_center(with({{"l_elbow", h}, {"l_shoulder_yaw", h}}), Hand::Left),
                  Eigen::Vector3d(0, -0.15, 0.15), 1e-12);
  // Wrist pitch swings the hand forward about the wrist (0.08 to the sphere centre).
  EXPECT_VEC_NEAR(r.hand_center(with({{"r_wrist_pitch", 1.0}}), Hand::Right),
                  Eigen::Vector3d(0.08 * std::sin(1.0), -0.2, 0.45 - 0.57 - 0.08 * std::cos(1.0)), 1e-12);
  // Waist: yaw turns left about z; pitch bends forward about the waist (0.10 up).
  EXPECT_VEC_NEAR(r.hand_center(with({{"waist_yaw", h}}), Hand::Right), Eigen::Vector3d(0.2, 0, -0.2), 1e-12);
  const Eigen::VectorXd bend = with({{"waist_pitch", 0.5}, {"r_shoulder_pitch", h}});
  // Shoulder at 0.35 above the waist leans forward; the arm, horizontal before, points 0.5 rad down.
  const Eigen::Vector3d shoulder(0.35 * std::sin(0.5), -0.2, 0.1 + 0.35 * std::cos(0.5));
  EXPECT_VEC_NEAR(r.hand_center(bend, Hand::Right),
                  shoulder + 0.65 * Eigen::Vector3d(std::cos(0.5), 0, -std::sin(0.5)), 1e-12);
  // Waist roll leans right (+x axis): the shoulders move to -y.
  EXPECT_LT(r.hand_center(with({{"waist_roll", 0.3}, {"l_shoulder_roll", h}}), Hand::Left).y(), 0.85);
}

TEST(RobotModel, JacobianMatchesFiniteDifferences) {
  const RobotModel& r = humanoid();
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const Eigen::VectorXd q = random_pose(rng);
    for (Hand hand : {Hand::Right, Hand::Left}) {
      const Eigen::Matrix3Xd J = r.hand_jacobian(q, hand);
      ASSERT_EQ(J.cols(), 17);
      for (int i = 0; i < 17; ++i) {
        Eigen::VectorXd a = q, b = q;
        a(i) += 1e-6;
        b(i) -= 1e-6;
        const Eigen::Vector3d fd = (r.hand_center(a, hand) - r.hand_center(b, hand)) / 2e-6;
        EXPECT_LT((J.col(i) - fd).norm(), 1e-8) << "joint " << i << " trial " << trial;
      }
      // The other arm's columns are exactly zero.
      const int other = hand == Hand::Right ? 10 : 3;
      EXPECT_EQ(J.middleCols(other, 7).norm(), 0.0);
    }
  }
}

TEST(RobotModel, GravityTorquesAreTheGradientOfPotentialEnergy) {
  const RobotModel& r = humanoid();
  const double g = 9.81;
  auto potential = [&](const Eigen::VectorXd& q) { return r.mass() * g * r.center_of_mass(q).z(); };
  std::mt19937 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    const Eigen::VectorXd q = random_pose(rng);
    const Eigen::VectorXd tau = r.inverse_dynamics(q, zero(), zero());
    for (int i = 0; i < 17; ++i) {
      Eigen::VectorXd a = q, b = q;
      a(i) += 1e-6;
      b(i) -= 1e-6;
      EXPECT_NEAR(tau(i), (potential(a) - potential(b)) / 2e-6, 1e-6) << "joint " << i;
    }
  }
  // By hand: right arm held straight forward. Moments about the shoulder:
  // upper arm 2.5 kg at 0.13, forearm 1.5 at 0.42, wrist links 0.25 at 0.57, hand 0.5 at 0.65.
  const Eigen::VectorXd tau = r.inverse_dynamics(with({{"r_shoulder_pitch", M_PI / 2}}), zero(), zero());
  const double moment = 2.5 * 0.13 + 1.5 * 0.42 + 0.25 * 0.57 + 0.5 * 0.65;
  EXPECT_NEAR(tau(r.joint_index("r_shoulder_pitch")), g * moment, 1e-9);  // + flexion holds it up
  EXPECT_NEAR(tau(r.joint_index("waist_pitch")), -g * moment, 1e-9);      // and the waist leans back
  EXPECT_NEAR(tau(r.joint_index("r_elbow")), g * (1.5 * 0.12 + 0.25 * 0.27 + 0.5 * 0.35), 1e-9);
  EXPECT_NEAR(tau(r.joint_index("l_shoulder_pitch")), 0.0, 1e-12);
}

TEST(RobotModel, InverseDynamicsHasASymmetricPositiveMassMatrix) {
  const RobotModel& r = humanoid();
  std::mt19937 rng(3);
  for (int trial = 0; trial < 5; ++trial) {
    const Eigen::VectorXd q = random_pose(rng);
    const Eigen::VectorXd gq = r.inverse_dynamics(q, zero(), zero());
    Eigen::MatrixXd M(17, 17);
    for (int j = 0; j < 17; ++j) M.col(j) = r.inverse_dynamics(q, zero(), Eigen::VectorXd::Unit(17, j)) - gq;
    EXPECT_LT((M - M.transpose()).norm(), 1e-10 * M.norm());
    EXPECT_EQ(Eigen::LLT<Eigen::MatrixXd>(M).info(), Eigen::Success);
    // Velocity terms are quadratic in qd.
    Eigen::VectorXd qd(17);
    for (int i = 0; i < 17; ++i) qd(i) = std::uniform_real_distribution<double>(-2, 2)(rng);
    const Eigen::VectorXd c1 = r.inverse_dynamics(q, qd, zero()) - gq;
    const Eigen::VectorXd c2 = r.inverse_dynamics(q, 2 * qd, zero()) - gq;
    EXPECT_LT((c2 - 4 * c1).norm(), 1e-9 * (1 + c2.norm()));
    // Power balance: qd . C(q, qd) = 0.5 qd . Mdot qd, with Mdot by finite differences along qd.
    const double eps = 1e-6;
    Eigen::MatrixXd Mp(17, 17), Mm(17, 17);
    const Eigen::VectorXd qp = q + eps * qd, qm = q - eps * qd;
    const Eigen::VectorXd gp = r.inverse_dynamics(qp, zero(), zero()), gm = r.inverse_dynamics(qm, zero(), zero());
    for (int j = 0; j < 17; ++j) {
      Mp.col(j) = r.inverse_dynamics(qp, zero(), Eigen::VectorXd::Unit(17, j)) - gp;
      Mm.col(j) = r.inverse_dynamics(qm, zero(), Eigen::VectorXd::Unit(17, j)) - gm;
    }
    const Eigen::MatrixXd Mdot = (Mp - Mm) / (2 * eps);
    EXPECT_NEAR(qd.dot(c1), 0.5 * qd.dot(Mdot * qd), 1e-5 * (1 + std::abs(qd.dot(c1))));
  }
}

TEST(RobotModel, ContactTorquesAreJacobianTransposeForce) {
  const RobotModel& r = humanoid();
  std::mt19937 rng(5);
  const Eigen::VectorXd q = random_pose(rng);
  const Eigen::Vector3d fr(3, -20, 7), fl(-4, 1, -30);
  const Eigen::VectorXd tau = r.contact_torques(q, fr, fl);
  EXPECT_LT((tau - (r.hand_jacobian(q, Hand::Right).transpose() * fr +
                    r.hand_jacobian(q, Hand::Left).transpose() * fl)).norm(), 1e-12);
  // Virtual work: tau . dq = f . dx for a small motion.
  Eigen::VectorXd dq(17);
  for (int i = 0; i < 17; ++i) dq(i) = std::uniform_real_distribution<double>(-1e-6, 1e-6)(rng);
  const double work = fr.dot(r.hand_center(q + dq, Hand::Right) - r.hand_center(q, Hand::Right)) +
                      fl.dot(r.hand_center(q + dq, Hand::Left) - r.hand_center(q, Hand::Left));
  EXPECT_NEAR(tau.dot(dq), work, 1e-10);
  // Sign: arm straight forward pressing down on an object with 10 N needs
  // extension torque (negative flexion) of 10 N x 0.65 m at the shoulder.
  const Eigen::VectorXd t2 = r.contact_torques(with({{"r_shoulder_pitch", M_PI / 2}}), Eigen::Vector3d(0, 0, -10),
                                               Eigen::Vector3d::Zero());
  EXPECT_NEAR(t2(r.joint_index("r_shoulder_pitch")), -6.5, 1e-12);
  EXPECT_NEAR(t2(r.joint_index("l_shoulder_pitch")), 0.0, 1e-15);
}

TEST(RobotModel, CopiesAreIndependentAndAgree) {
  RobotModel copy = humanoid();
  std::mt19937 rng(9);
  const Eigen::VectorXd q = random_pose(rng);
  EXPECT_VEC_NEAR(copy.hand_center(q, Hand::Left), humanoid().hand_center(q, Hand::Left), 0.0 + 1e-15);
  EXPECT_LT((copy.inverse_dynamics(q, q, q) - humanoid().inverse_dynamics(q, q, q)).norm(), 1e-12);
  RobotModel moved = std::move(copy);
  EXPECT_EQ(moved.identity(), humanoid().identity());
  EXPECT_THROW(humanoid().hand_center(Eigen::VectorXd::Zero(3), Hand::Right), std::invalid_argument);
}

TEST(RobotModel, LoadErrorsSayWhatIsWrong) {
  try {
    RobotModel::load("/nonexistent/robot.urdf");
    FAIL() << "loaded a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "robot");
    EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos) << e.what();
  }
  EXPECT_NE(load_error("<robot name", "<robt name").find("not a valid URDF"), std::string::npos);
  EXPECT_NE(load_error("<joint name=\"r_wrist_roll\" type=\"revolute\">", "<joint name=\"r_wrist_roll\" type=\"fixed\">")
                .find("found 16"), std::string::npos);
  EXPECT_NE(load_error("<joint name=\"l_elbow\" type=\"revolute\">", "<joint name=\"l_elbow\" type=\"continuous\">")
                .find("only revolute and fixed"), std::string::npos);
  EXPECT_NE(load_error("<geometry><sphere radius=\"0.04\"/></geometry>\n    </collision>\n  </link>",
                       "<geometry><box size=\"0.08 0.08 0.08\"/></geometry>\n    </collision>\n  </link>")
                .find("needs a sphere collision"), std::string::npos);
  EXPECT_NE(load_error("velocity=\"5\" effort=\"100\"", "velocity=\"0\" effort=\"100\"").find("velocity limit"),
            std::string::npos);
  EXPECT_NE(load_error("lower=\"-0.7\" upper=\"0.7\"", "lower=\"0.7\" upper=\"-0.7\"").find("lower limit"),
            std::string::npos);
  EXPECT_NE(load_error("\"r_hand\"", "\"r_paw\"", true).find("no link 'r_hand'"), std::string::npos);
  EXPECT_NE(load_error("\"pelvis\"", "\"base\"", true).find("root link must be 'pelvis'"), std::string::npos);
}
