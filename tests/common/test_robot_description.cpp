// RobotDescription, the one read of the URDF: Exemplar's joint order, the
// identity a plan table carries, limits, masses, the hand spheres, link poses,
// and a fixed joint kept in the link tree (the planner accepts one, the
// simulator refuses it).
#include "exemplar/common/input_error.hpp"
#include "exemplar/common/plan_table.hpp"
#include "exemplar/common/robot_description.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <fstream>
#include <sstream>

namespace exemplar {
namespace {

const char* const kUrdf = EXEMPLAR_DATA "/robot/humanoid.urdf";

TEST(RobotDescription, JointOrderIsWaistThenRightArmThenLeftArm) {
  const RobotDescription d = RobotDescription::load(kUrdf);
  ASSERT_EQ(d.dof(), 17u);
  EXPECT_EQ(d.joints[0].name, "waist_yaw");
  EXPECT_EQ(d.joints[2].name, "waist_roll");
  EXPECT_EQ(d.joints[3].name, "r_shoulder_pitch");
  EXPECT_EQ(d.joints[9].name, "r_wrist_roll");
  EXPECT_EQ(d.joints[10].name, "l_shoulder_pitch");
  EXPECT_EQ(d.joints[16].name, "l_wrist_roll");
  EXPECT_EQ(d.name, "exemplar_humanoid");
  EXPECT_EQ(d.identity, file_crc32(kUrdf));
  EXPECT_TRUE(d.fixed_joints.empty());
  EXPECT_GT(d.hand_radius, 0.0);
  ASSERT_EQ(d.joint_infos().size(), d.dof());
  for (size_t j = 0; j < d.dof(); ++j) {
    const JointDescription& jd = d.joints[j];
    EXPECT_LT(jd.lower, jd.upper) << jd.name;
    EXPECT_GT(jd.velocity, 0.0) << jd.name;
    EXPECT_GT(jd.effort, 0.0) << jd.name;
    EXPECT_EQ(d.links[static_cast<size_t>(jd.child_link)].parent_joint, static_cast<int>(j)) << jd.name;
    EXPECT_EQ(d.joint_infos()[j].name, jd.name);
    EXPECT_EQ(d.home()(static_cast<Eigen::Index>(j)), std::clamp(0.0, jd.lower, jd.upper));
  }
  EXPECT_EQ(d.links[0].name, "pelvis");
  for (size_t i = 1; i < d.links.size(); ++i) {
    EXPECT_GT(d.links[i].mass, 0.0) << d.links[i].name;
    EXPECT_LT(d.links[i].parent_link, static_cast<int>(i)) << "a parent precedes its children";
  }
  ASSERT_TRUE(d.urdf_model());
}

TEST(RobotDescription, LinkPosesAtZeroAreTheJointOrigins) {
  const RobotDescription d = RobotDescription::load(kUrdf);
  const auto pose = d.link_poses(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(d.dof())));
  ASSERT_EQ(pose.size(), d.links.size());
  EXPECT_TRUE(pose[0].isApprox(Eigen::Isometry3d::Identity()));
  for (const JointDescription& j : d.joints) {
    const Eigen::Isometry3d expect = pose[static_cast<size_t>(j.parent_link)] * j.origin;
    EXPECT_TRUE(pose[static_cast<size_t>(j.child_link)].isApprox(expect, 1e-12)) << j.name;
  }
}

std::string with_replaced(const std::string& from, const std::string& to) {
  std::ifstream in(kUrdf, std::ios::binary);
  std::ostringstream buf;
  buf << in.rdbuf();
  std::string xml = buf.str();
  const size_t at = xml.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  xml.replace(at, from.size(), to);
  // One file per test: ctest runs each test in its own process, in parallel.
  const std::string path = testing::TempDir() + "/exemplar_robot_description_" +
                           testing::UnitTest::GetInstance()->current_test_info()->name() + ".urdf";
  std::ofstream(path, std::ios::binary) << xml;
  return path;
}

// The shipped robot with a camera link fixed to the torso.
std::string with_fixed_camera() {
  return with_replaced("</robot>", R"(  <link name="camera">
    <inertial><origin xyz="0 0 0" rpy="0 0 0"/><mass value="0.1"/>
      <inertia ixx="1e-5" ixy="0" ixz="0" iyy="1e-5" iyz="0" izz="1e-5"/></inertial>
  </link>
  <joint name="camera_mount" type="fixed">
    <parent link="torso"/><child link="camera"/><origin xyz="0.05 0 0.3" rpy="0 0 0"/>
  </joint>
</robot>)");
}

TEST(RobotDescription, AFixedJointStaysInTheLinkTree) {
  const RobotDescription d = RobotDescription::load(with_fixed_camera());
  ASSERT_EQ(d.dof(), 17u);
  ASSERT_EQ(d.fixed_joints, std::vector<std::string>{"camera_mount"});
  const int cam = d.link_index("camera"), torso = d.link_index("torso");
  ASSERT_GE(cam, 0);
  const LinkDescription& l = d.links[static_cast<size_t>(cam)];
  EXPECT_EQ(l.parent_link, torso);
  EXPECT_EQ(l.parent_joint, -1);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(17);
  q(0) = 0.3;  // waist yaw turns the torso and the camera with it
  const auto pose = d.link_poses(q);
  EXPECT_TRUE(pose[static_cast<size_t>(cam)].isApprox(pose[static_cast<size_t>(torso)] * l.fixed_origin, 1e-12));
  EXPECT_NEAR((pose[static_cast<size_t>(torso)].inverse() * pose[static_cast<size_t>(cam)]).translation().z(), 0.3, 1e-12);
}

TEST(RobotDescription, SixteenRevoluteJointsAreRefused) {
  const std::string path = with_replaced("<joint name=\"r_wrist_roll\" type=\"revolute\">",
                                         "<joint name=\"r_wrist_roll\" type=\"fixed\">");
  try {
    RobotDescription::load(path);
    FAIL() << "loaded 16 revolute joints";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "robot");
    EXPECT_NE(std::string(e.what()).find("found 16"), std::string::npos) << e.what();
  }
}

TEST(RobotDescription, LoadErrorsNameTheRobot) {
  try {
    RobotDescription::load("/nonexistent/robot.urdf");
    FAIL() << "loaded a missing file";
  } catch (const InputError& e) {
    EXPECT_EQ(e.field(), "robot");
    EXPECT_NE(std::string(e.what()).find("cannot read"), std::string::npos) << e.what();
  }
  EXPECT_THROW(RobotDescription::load(with_replaced("<robot name", "<robt name")), InputError);
}

}  // namespace
}  // namespace exemplar
