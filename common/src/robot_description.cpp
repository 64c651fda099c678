// RobotDescription::load: the URDF read once with urdfdom, checked against
// what Exemplar's robot must be, walked depth-first from the root (links in
// the file's tree order), and its revolute joints put in Exemplar's joint order.
#include "exemplar/common/robot_description.hpp"

#include "exemplar/common/input_error.hpp"
#include "exemplar/common/plan_table.hpp"  // plan_crc32: the identity the plan table carries

#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <array>
#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

namespace exemplar {
namespace {

constexpr size_t kDof = 17, kWaist = 3, kArm = 7;
const char* const kRoot = "pelvis";
const std::array<const char*, 2> kHandLink = {"r_hand", "l_hand"};

[[noreturn]] void bad(const std::string& what) { throw InputError("robot", what); }

Eigen::Isometry3d to_isometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  return t;
}

CollisionShape to_shape(const urdf::Collision& c, const std::string& link) {
  CollisionShape s;
  s.origin = to_isometry(c.origin);
  if (!c.geometry) bad("link '" + link + "': collision without geometry");
  switch (c.geometry->type) {
    case urdf::Geometry::SPHERE:
      s.kind = CollisionShape::Kind::Sphere;
      s.radius = static_cast<const urdf::Sphere&>(*c.geometry).radius;
      break;
    case urdf::Geometry::BOX: {
      const auto& b = static_cast<const urdf::Box&>(*c.geometry);
      s.kind = CollisionShape::Kind::Box;
      s.box_size = Eigen::Vector3d(b.dim.x, b.dim.y, b.dim.z);
      break;
    }
    case urdf::Geometry::CYLINDER: {
      const auto& y = static_cast<const urdf::Cylinder&>(*c.geometry);
      s.kind = CollisionShape::Kind::Cylinder;
      s.radius = y.radius;
      s.length = y.length;
      break;
    }
    default:
      s.kind = CollisionShape::Kind::Other;
  }
  return s;
}

// The revolute joints from the root down to `link`, root first.
std::vector<std::string> chain_joint_names(const urdf::ModelInterface& model, const std::string& link) {
  std::vector<std::string> names;
  for (urdf::LinkConstSharedPtr l = model.getLink(link); l && l->parent_joint; l = model.getLink(l->parent_joint->parent_link_name))
    if (l->parent_joint->type != urdf::Joint::FIXED) names.push_back(l->parent_joint->name);
  std::reverse(names.begin(), names.end());
  return names;
}

}  // namespace

RobotDescription RobotDescription::load(const std::string& urdf_path) {
  std::ifstream in(urdf_path, std::ios::binary);
  if (!in) bad("cannot read '" + urdf_path + "'");
  std::ostringstream buf;
  buf << in.rdbuf();
  const std::string xml = buf.str();

  RobotDescription d;
  d.identity = plan_crc32(reinterpret_cast<const uint8_t*>(xml.data()), xml.size());
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDF(xml);
  if (!model) bad("'" + urdf_path + "' is not a valid URDF");
  d.name = model->getName();
  if (!model->getRoot() || model->getRoot()->name != kRoot)
    bad("the root link must be '" + std::string(kRoot) + "', not '" +
        (model->getRoot() ? model->getRoot()->name : std::string("?")) + "'");

  size_t revolute = 0;
  for (const auto& [jname, joint] : model->joints_) {
    switch (joint->type) {
      case urdf::Joint::REVOLUTE: ++revolute; break;
      case urdf::Joint::FIXED: break;
      default: bad("joint '" + jname + "': only revolute and fixed joints are supported");
    }
  }
  if (revolute != kDof)
    bad("expected " + std::to_string(kDof) + " revolute joints (waist 3, each arm 7), found " +
        std::to_string(revolute));

  // Hand spheres (the contact surfaces) and the joints of each hand's chain.
  std::array<std::vector<std::string>, 2> names;
  for (size_t h = 0; h < 2; ++h) {
    const std::string hand = kHandLink[h];
    urdf::LinkConstSharedPtr link = model->getLink(hand);
    if (!link) bad("there is no link '" + hand + "'");
    const urdf::Collision* sphere = nullptr;
    for (const auto& c : link->collision_array)
      if (c && c->geometry && c->geometry->type == urdf::Geometry::SPHERE) sphere = c.get();
    if (!sphere) bad("link '" + hand + "' needs a sphere collision (the contact surface)");
    const double r = static_cast<const urdf::Sphere&>(*sphere->geometry).radius;
    if (!(r > 0)) bad("link '" + hand + "': the sphere radius must be positive");
    if (h == 1 && std::abs(r - d.hand_radius) > 1e-12) bad("the two hand spheres must have the same radius");
    d.hand_radius = r;
    names[h] = chain_joint_names(*model, hand);
  }

  // Joint order: the joints both hand chains share (the waist), root first,
  // then the right arm's, then the left arm's.
  size_t shared = 0;
  while (shared < names[0].size() && shared < names[1].size() && names[0][shared] == names[1][shared]) ++shared;
  if (shared != kWaist || names[0].size() != kWaist + kArm || names[1].size() != kWaist + kArm)
    bad("expected 3 waist joints shared by both arms and 7 joints per arm; found " + std::to_string(shared) +
        " shared, " + std::to_string(names[0].size() - shared) + " right, " +
        std::to_string(names[1].size() - shared) + " left");
  std::vector<std::string> order(names[0]);
  order.insert(order.end(), names[1].begin() + static_cast<long>(shared), names[1].end());
  for (const std::string& jn : order) {
    const urdf::JointConstSharedPtr& j = model->getJoint(jn);
    if (!j || !j->limits) bad("joint '" + jn + "' has no <limit>");
    const auto& l = *j->limits;
    if (!(l.lower < l.upper)) bad("joint '" + jn + "': lower limit must be below upper");
    if (!(l.velocity > 0)) bad("joint '" + jn + "': velocity limit must be positive");
    if (!(l.effort > 0)) bad("joint '" + jn + "': effort limit must be positive");
  }

  // Links depth first (urdfdom lists a link's child joints alphabetically),
  // joints as they are met, then put in `order`.
  std::function<void(const urdf::LinkConstSharedPtr&, int, int)> visit = [&](const urdf::LinkConstSharedPtr& link,
                                                                             int parent_link, int parent_joint) {
    LinkDescription l;
    l.name = link->name;
    l.parent_link = parent_link;
    l.parent_joint = parent_joint;
    if (parent_link >= 0 && parent_joint < 0) l.fixed_origin = to_isometry(link->parent_joint->parent_to_joint_origin_transform);
    if (link->inertial) {
      l.mass = link->inertial->mass;
      l.inertial_origin = to_isometry(link->inertial->origin);
      const auto& i = *link->inertial;
      l.inertia << i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz;
    }
    for (const auto& c : link->collision_array) l.collisions.push_back(to_shape(*c, l.name));
    const int self = static_cast<int>(d.links.size());
    d.links.push_back(l);
    for (const auto& j : link->child_joints) {
      if (j->type == urdf::Joint::FIXED) {
        d.fixed_joints.push_back(j->name);
        visit(model->getLink(j->child_link_name), self, -1);
        continue;
      }
      JointDescription jd;
      jd.name = j->name;
      jd.parent_link = self;
      jd.origin = to_isometry(j->parent_to_joint_origin_transform);
      jd.axis = Eigen::Vector3d(j->axis.x, j->axis.y, j->axis.z).normalized();
      jd.lower = j->limits->lower;
      jd.upper = j->limits->upper;
      jd.velocity = j->limits->velocity;
      jd.effort = j->limits->effort;
      if (j->dynamics) {
        jd.damping = j->dynamics->damping;
        jd.friction = j->dynamics->friction;
      }
      const int index = static_cast<int>(d.joints.size());
      d.joints.push_back(jd);
      d.joints[static_cast<size_t>(index)].child_link = static_cast<int>(d.links.size());
      visit(model->getLink(j->child_link_name), self, index);
    }
  };
  visit(model->getRoot(), -1, -1);

  std::vector<JointDescription> ordered;
  std::vector<int> new_index(d.joints.size(), -1);
  for (const std::string& name : order) {
    const int old = d.joint_index(name);
    new_index[static_cast<size_t>(old)] = static_cast<int>(ordered.size());
    ordered.push_back(d.joints[static_cast<size_t>(old)]);
  }
  d.joints = std::move(ordered);
  for (LinkDescription& l : d.links)
    if (l.parent_joint >= 0) l.parent_joint = new_index[static_cast<size_t>(l.parent_joint)];

  // The pelvis is welded to the world: its inertia plays no part (and KDL
  // cannot hold a root inertia; kdl_parser would warn about it).
  model->root_link_->inertial.reset();
  d.urdf_ = std::move(model);
  return d;
}

int RobotDescription::link_index(const std::string& name) const {
  for (size_t i = 0; i < links.size(); ++i)
    if (links[i].name == name) return static_cast<int>(i);
  return -1;
}

int RobotDescription::joint_index(const std::string& name) const {
  for (size_t i = 0; i < joints.size(); ++i)
    if (joints[i].name == name) return static_cast<int>(i);
  return -1;
}

std::vector<JointInfo> RobotDescription::joint_infos() const {
  std::vector<JointInfo> out;
  for (const JointDescription& j : joints) out.push_back({j.name, j.lower, j.upper, j.velocity, j.effort});
  return out;
}

Eigen::VectorXd RobotDescription::home() const {
  Eigen::VectorXd q(static_cast<Eigen::Index>(dof()));
  for (size_t i = 0; i < dof(); ++i) q(static_cast<Eigen::Index>(i)) = std::clamp(0.0, joints[i].lower, joints[i].upper);
  return q;
}

std::vector<Eigen::Isometry3d> RobotDescription::link_poses(const Eigen::VectorXd& q) const {
  std::vector<Eigen::Isometry3d> pose(links.size(), Eigen::Isometry3d::Identity());
  for (size_t i = 1; i < links.size(); ++i) {
    const LinkDescription& l = links[i];
    if (l.parent_joint < 0) {
      pose[i] = pose[static_cast<size_t>(l.parent_link)] * l.fixed_origin;
      continue;
    }
    const JointDescription& j = joints[static_cast<size_t>(l.parent_joint)];
    const double angle = q(l.parent_joint);
    pose[i] = pose[static_cast<size_t>(j.parent_link)] * j.origin * Eigen::AngleAxisd(angle, j.axis);
  }
  return pose;
}

}  // namespace exemplar
