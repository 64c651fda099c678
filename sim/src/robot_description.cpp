// RobotDescription::load: urdfdom's model of the URDF, walked depth-first from
// the root so that joints come out in the file's (and Exemplar's) order.
#include "robot_description.hpp"

#include <urdf_parser/urdf_parser.h>

#include <functional>
#include <stdexcept>

namespace exemplar::sim {
namespace {

Eigen::Isometry3d to_isometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p.position.x, p.position.y, p.position.z);
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  return t;
}

CollisionShape to_shape(const urdf::Collision& c, const std::string& where) {
  CollisionShape s;
  s.origin = to_isometry(c.origin);
  if (!c.geometry) throw std::runtime_error(where + ": collision without geometry");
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
      throw std::runtime_error(where + ": only sphere, box and cylinder collisions are simulated");
  }
  return s;
}

}  // namespace

RobotDescription RobotDescription::load(const std::string& urdf_path, const std::vector<std::string>& joint_order) {
  const std::string where = "robot '" + urdf_path + "'";
  urdf::ModelInterfaceSharedPtr model = urdf::parseURDFFile(urdf_path);
  if (!model) throw std::runtime_error(where + ": cannot read or parse the URDF");
  urdf::LinkConstSharedPtr root = model->getRoot();
  if (!root) throw std::runtime_error(where + ": no root link");

  RobotDescription d;
  d.name = model->getName();
  std::function<void(const urdf::LinkConstSharedPtr&, int)> visit = [&](const urdf::LinkConstSharedPtr& link,
                                                                        int parent_joint) {
    LinkDescription l;
    l.name = link->name;
    l.parent_joint = parent_joint;
    if (link->inertial) {
      l.mass = link->inertial->mass;
      l.inertial_origin = to_isometry(link->inertial->origin);
      const auto& i = *link->inertial;
      l.inertia << i.ixx, i.ixy, i.ixz, i.ixy, i.iyy, i.iyz, i.ixz, i.iyz, i.izz;
    }
    if (parent_joint >= 0 && !(l.mass > 0)) throw std::runtime_error(where + ": link '" + l.name + "' has no mass");
    for (const auto& c : link->collision_array) l.collisions.push_back(to_shape(*c, where + " link '" + l.name + "'"));
    const int self = static_cast<int>(d.links.size());
    d.links.push_back(l);
    for (const auto& j : link->child_joints) {
      if (j->type != urdf::Joint::REVOLUTE)
        throw std::runtime_error(where + ": joint '" + j->name + "' is not revolute (the simulator drives revolute joints only)");
      if (!j->limits) throw std::runtime_error(where + ": joint '" + j->name + "' has no <limit>");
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
      if (!(jd.effort > 0)) throw std::runtime_error(where + ": joint '" + j->name + "' has no effort limit");
      const int index = static_cast<int>(d.joints.size());
      d.joints.push_back(jd);
      d.joints[static_cast<size_t>(index)].child_link = static_cast<int>(d.links.size());
      visit(model->getLink(j->child_link_name), index);
    }
  };
  visit(root, -1);
  if (joint_order.empty()) return d;

  if (joint_order.size() != d.joints.size())
    throw std::runtime_error(where + ": has " + std::to_string(d.joints.size()) + " joints, expected " +
                             std::to_string(joint_order.size()));
  std::vector<JointDescription> ordered;
  std::vector<int> new_index(d.joints.size(), -1);
  for (const std::string& name : joint_order) {
    const int old = d.joint_index(name);
    if (old < 0 || new_index[static_cast<size_t>(old)] >= 0)
      throw std::runtime_error(where + ": no joint '" + name + "' (or named twice)");
    new_index[static_cast<size_t>(old)] = static_cast<int>(ordered.size());
    ordered.push_back(d.joints[static_cast<size_t>(old)]);
  }
  d.joints = std::move(ordered);
  for (LinkDescription& l : d.links)
    if (l.parent_joint >= 0) l.parent_joint = new_index[static_cast<size_t>(l.parent_joint)];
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

std::vector<Eigen::Isometry3d> RobotDescription::link_poses(const Eigen::VectorXd& q) const {
  std::vector<Eigen::Isometry3d> pose(links.size(), Eigen::Isometry3d::Identity());
  for (size_t i = 1; i < links.size(); ++i) {
    const JointDescription& j = joints[static_cast<size_t>(links[i].parent_joint)];
    const double angle = q(links[i].parent_joint);
    pose[i] = pose[static_cast<size_t>(j.parent_link)] * j.origin * Eigen::AngleAxisd(angle, j.axis);
  }
  return pose;
}

}  // namespace exemplar::sim
