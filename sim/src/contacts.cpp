// ContactModel: contact generation, surfaces and hand-force feedback.
#include "contacts.hpp"

#include "prism_colliders.hpp"

#include <algorithm>
#include <cmath>

namespace exemplar::sim {
namespace {

// ODE's dCollide does no broad phase of its own: skip pairs whose boxes are apart.
bool aabbs_overlap(dGeomID a, dGeomID b) {
  dReal x[6], y[6];
  dGeomGetAABB(a, x);
  dGeomGetAABB(b, y);
  return x[0] <= y[1] && y[0] <= x[1] && x[2] <= y[3] && y[2] <= x[3] && x[4] <= y[5] && y[4] <= x[5];
}

}  // namespace

ContactModel::ContactModel(const ContactParams& params, double step, const Eigen::Vector3d& tumble_x,
                           const Eigen::Vector3d& tumble_axis)
    : params_(params), step_(step), tumble_x_(tumble_x), tumble_axis_(tumble_axis) {}

dSurfaceParameters ContactModel::surface(double mu, const ContactSpring& spring) const {
  dSurfaceParameters s{};
  s.mode = dContactApprox1 | dContactSoftERP | dContactSoftCFM | dContactFDir1;
  s.mu = mu;
  const double hk = step_ * spring.stiffness;
  s.soft_erp = hk / (hk + spring.damping);
  s.soft_cfm = 1.0 / (hk + spring.damping);
  return s;
}

void ContactModel::add(dWorldID world, dJointGroupID group, dBodyID b1, dBodyID b2, const dSurfaceParameters& s,
                       const Eigen::Vector3d& position, const Eigen::Vector3d& normal, double depth,
                       dJointFeedback* feedback) {
  dContact c{};
  c.surface = s;
  for (int i = 0; i < 3; ++i) {
    c.geom.pos[i] = position(i);
    c.geom.normal[i] = normal(i);
  }
  c.geom.depth = depth;
  // First friction direction: the tumble plane's x (or its axis) in the tangent plane.
  Eigen::Vector3d t = tumble_x_ - tumble_x_.dot(normal) * normal;
  if (t.norm() < 0.3) t = tumble_axis_ - tumble_axis_.dot(normal) * normal;
  t.normalize();
  for (int i = 0; i < 3; ++i) c.fdir1[i] = t(i);
  dJointID j = dJointCreateContact(world, group, &c);
  dJointAttach(j, b1, b2);
  if (feedback) dJointSetFeedback(j, feedback);
}

void ContactModel::collide(dWorldID world, dJointGroupID group, const OdeRobot& robot, const BoxBody& box,
                           const Table& table) {
  const Eigen::Isometry3d pose = box.pose();
  const dSurfaceParameters hand_surface = surface(params_.mu_hand_box, params_.hand_box);
  for (int h = 0; h < 2; ++h) {
    hands_[static_cast<size_t>(h)] = HandContact{};
    hand_joint_[static_cast<size_t>(h)] = false;
    const auto c = sphere_prism_contact(robot.hand_center(h), robot.hand_radius(h), box.prism(), pose);
    if (!c) continue;
    HandContact& hc = hands_[static_cast<size_t>(h)];
    hc.active = true;
    hc.point = c->position;
    hc.depth = c->depth;
    add(world, group, robot.hand_body(h), box.body(), hand_surface, c->position, c->normal, c->depth,
        &hand_feedback_[static_cast<size_t>(h)]);
    hand_joint_[static_cast<size_t>(h)] = true;
  }

  const dSurfaceParameters table_surface = surface(params_.mu_box_table, params_.box_table);
  const std::vector<ContactPoint> corners = prism_table_contacts(box.prism(), pose, table.top());
  table_contacts_ = static_cast<int>(corners.size());
  for (const ContactPoint& c : corners)
    add(world, group, box.body(), nullptr, table_surface, c.position, c.normal, c.depth, nullptr);

  // Everything else the robot may touch, through ODE's own colliders.
  robot_contacts_ = 0;
  const dSurfaceParameters robot_surface = surface(params_.mu_robot, params_.robot);
  constexpr int kMax = 4;
  dContactGeom g[kMax];
  for (const RobotGeom& rg : robot.geoms()) {
    dBodyID b = dGeomGetBody(rg.id);
    if (!b) continue;  // the pelvis is welded to the world
    // A hand meets the box through the exact collider above.
    const int others = rg.hand >= 0 || !params_.arms_with_box ? 1 : 2;
    const dGeomID other[2] = {table.geom(), box.geom()};
    for (int k = 0; k < others; ++k) {
      if (!aabbs_overlap(rg.id, other[k])) continue;
      const int n = dCollide(rg.id, other[k], kMax, g, sizeof(dContactGeom));
      for (int i = 0; i < n; ++i) {
        const Eigen::Vector3d pos(g[i].pos[0], g[i].pos[1], g[i].pos[2]);
        const Eigen::Vector3d nrm(g[i].normal[0], g[i].normal[1], g[i].normal[2]);
        add(world, group, b, k == 0 ? nullptr : box.body(), robot_surface, pos, nrm, g[i].depth, nullptr);
        ++robot_contacts_;
      }
    }
  }
}

std::vector<Penetration> arm_box_penetrations(const OdeRobot& robot, const BoxBody& box) {
  std::vector<Penetration> out;
  dContactGeom g[4];
  for (const RobotGeom& rg : robot.geoms()) {
    if (rg.hand >= 0) continue;
    const int n = dCollide(rg.id, box.geom(), 4, g, sizeof(dContactGeom));
    double depth = 0;
    for (int i = 0; i < n; ++i) depth = std::max(depth, static_cast<double>(g[i].depth));
    if (n > 0) out.push_back({robot.description().links[static_cast<size_t>(rg.link)].name, depth});
  }
  std::sort(out.begin(), out.end(), [](const Penetration& a, const Penetration& b) { return a.depth > b.depth; });
  return out;
}

void ContactModel::read_feedback() {
  for (size_t h = 0; h < 2; ++h) {
    if (!hand_joint_[h]) continue;
    const dJointFeedback& f = hand_feedback_[h];
    hands_[h].force = Eigen::Vector3d(f.f2[0], f.f2[1], f.f2[2]);  // body2 is the box
  }
}

}  // namespace exemplar::sim
