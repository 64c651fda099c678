// OdeRobot: URDF links -> ODE bodies (COM frames, URDF inertia), revolute
// joints -> torque-driven dHingeJoints with stops, collisions -> ODE geoms.
#include "ode_robot.hpp"

#include <cmath>
#include <stdexcept>

namespace exemplar::sim {
namespace {

void set_body_pose(dBodyID b, const Eigen::Isometry3d& t) {
  dBodySetPosition(b, t.translation().x(), t.translation().y(), t.translation().z());
  const Eigen::Matrix3d& r = t.linear();
  dMatrix3 m = {r(0, 0), r(0, 1), r(0, 2), 0, r(1, 0), r(1, 1), r(1, 2), 0, r(2, 0), r(2, 1), r(2, 2), 0};
  dBodySetRotation(b, m);
  dBodySetLinearVel(b, 0, 0, 0);
  dBodySetAngularVel(b, 0, 0, 0);
}

Eigen::Isometry3d body_pose(dBodyID b) {
  const dReal* p = dBodyGetPosition(b);
  const dReal* r = dBodyGetRotation(b);
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.translation() = Eigen::Vector3d(p[0], p[1], p[2]);
  t.linear() << r[0], r[1], r[2], r[4], r[5], r[6], r[8], r[9], r[10];
  return t;
}

void set_rotation(dMatrix3 m, const Eigen::Matrix3d& r) {
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) m[4 * i + j] = r(i, j);
    m[4 * i + 3] = 0;
  }
}

dGeomID make_geom(const CollisionShape& s) {
  switch (s.kind) {
    case CollisionShape::Kind::Sphere: return dCreateSphere(nullptr, s.radius);
    case CollisionShape::Kind::Box: return dCreateBox(nullptr, s.box_size.x(), s.box_size.y(), s.box_size.z());
    case CollisionShape::Kind::Cylinder: return dCreateCylinder(nullptr, s.radius, s.length);
    case CollisionShape::Kind::Other: break;  // refused by check_simulable (sim_inputs.cpp)
  }
  throw std::runtime_error("robot: only sphere, box and cylinder collisions are simulated");
}

}  // namespace

OdeRobot::OdeRobot(dWorldID world, const RobotDescription& description, const Eigen::VectorXd& q0)
    : desc_(description) {
  const size_t nl = desc_.links.size();
  if (static_cast<size_t>(q0.size()) != desc_.joints.size())
    throw std::invalid_argument("OdeRobot: q0 has " + std::to_string(q0.size()) + " angles for " +
                                std::to_string(desc_.joints.size()) + " joints");
  const std::vector<Eigen::Isometry3d> zero = desc_.link_poses(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(desc_.dof())));
  bodies_.assign(nl, nullptr);
  for (size_t i = 1; i < nl; ++i) {
    const LinkDescription& l = desc_.links[i];
    dBodyID b = dBodyCreate(world);
    dMass m;
    const Eigen::Matrix3d& I = l.inertia;
    dMassSetParameters(&m, l.mass, 0, 0, 0, I(0, 0), I(1, 1), I(2, 2), I(0, 1), I(0, 2), I(1, 2));
    dBodySetMass(b, &m);
    dBodySetGyroscopicMode(b, 1);
    set_body_pose(b, zero[i] * l.inertial_origin);
    bodies_[i] = b;
  }
  for (size_t i = 0; i < nl; ++i) {
    const LinkDescription& l = desc_.links[i];
    for (const CollisionShape& s : l.collisions) {
      dGeomID g = make_geom(s);
      if (i == 0) {  // the root is welded to the world: static geometry at its link pose
        const Eigen::Isometry3d t = s.origin;
        dGeomSetPosition(g, t.translation().x(), t.translation().y(), t.translation().z());
        dMatrix3 m;
        set_rotation(m, t.linear());
        dGeomSetRotation(g, m);
      } else {
        dGeomSetBody(g, bodies_[i]);
        const Eigen::Isometry3d off = l.inertial_origin.inverse() * s.origin;  // in the COM frame
        dGeomSetOffsetPosition(g, off.translation().x(), off.translation().y(), off.translation().z());
        dMatrix3 m;
        set_rotation(m, off.linear());
        dGeomSetOffsetRotation(g, m);
      }
      RobotGeom rg;
      rg.id = g;
      rg.link = static_cast<int>(i);
      if (s.kind == CollisionShape::Kind::Sphere && (l.name == "r_hand" || l.name == "l_hand")) {
        rg.hand = l.name == "r_hand" ? 0 : 1;
        hand_geom_[static_cast<size_t>(rg.hand)] = g;
      }
      geoms_.push_back(rg);
    }
  }
  if (!hand_geom_[0] || !hand_geom_[1])
    throw std::runtime_error("robot: links r_hand and l_hand need a sphere collision (the hands)");

  for (size_t j = 0; j < desc_.joints.size(); ++j) {
    const JointDescription& jd = desc_.joints[j];
    dJointID h = dJointCreateHinge(world, nullptr);
    // body1 = child, body2 = parent: a positive angle / torque turns the child
    // about +axis relative to the parent, as in the URDF.
    dJointAttach(h, bodies_[static_cast<size_t>(jd.child_link)], bodies_[static_cast<size_t>(jd.parent_link)]);
    const Eigen::Isometry3d& frame = zero[static_cast<size_t>(jd.child_link)];
    const Eigen::Vector3d anchor = frame.translation(), axis = frame.linear() * jd.axis;
    dJointSetHingeAnchor(h, anchor.x(), anchor.y(), anchor.z());
    dJointSetHingeAxis(h, axis.x(), axis.y(), axis.z());
    dJointSetHingeParam(h, dParamLoStop, jd.lower);
    dJointSetHingeParam(h, dParamHiStop, jd.upper);
    joints_.push_back(h);
  }
  set_pose(q0);
}

OdeRobot::~OdeRobot() {
  for (RobotGeom& g : geoms_) dGeomDestroy(g.id);
  for (dJointID j : joints_) dJointDestroy(j);
  for (dBodyID b : bodies_)
    if (b) dBodyDestroy(b);
}

void OdeRobot::set_pose(const Eigen::VectorXd& q) {
  const std::vector<Eigen::Isometry3d> pose = desc_.link_poses(q);
  for (size_t i = 1; i < bodies_.size(); ++i) set_body_pose(bodies_[i], pose[i] * desc_.links[i].inertial_origin);
}

Eigen::VectorXd OdeRobot::q() const {
  Eigen::VectorXd q(static_cast<Eigen::Index>(joints_.size()));
  for (size_t j = 0; j < joints_.size(); ++j) q(static_cast<Eigen::Index>(j)) = dJointGetHingeAngle(joints_[j]);
  return q;
}

Eigen::VectorXd OdeRobot::qd() const {
  Eigen::VectorXd qd(static_cast<Eigen::Index>(joints_.size()));
  for (size_t j = 0; j < joints_.size(); ++j) qd(static_cast<Eigen::Index>(j)) = dJointGetHingeAngleRate(joints_[j]);
  return qd;
}

Eigen::VectorXd OdeRobot::apply_torques(const Eigen::VectorXd& tau) {
  Eigen::VectorXd applied = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(joints_.size()));
  for (size_t j = 0; j < joints_.size() && static_cast<Eigen::Index>(j) < tau.size(); ++j) {
    const double limit = desc_.joints[j].effort;
    double t = tau(static_cast<Eigen::Index>(j));
    if (!std::isfinite(t)) t = 0;
    t = std::fmax(-limit, std::fmin(limit, t));
    // The URDF's passive viscous damping (<dynamics damping>, 0 in the shipped file).
    const double passive = -desc_.joints[j].damping * dJointGetHingeAngleRate(joints_[j]);
    dJointAddHingeTorque(joints_[j], t + passive);
    applied(static_cast<Eigen::Index>(j)) = t;
  }
  return applied;
}

void OdeRobot::set_brakes(bool on) {
  for (size_t j = 0; j < joints_.size(); ++j) {
    dJointSetHingeParam(joints_[j], dParamVel, 0.0);
    dJointSetHingeParam(joints_[j], dParamFMax, on ? desc_.joints[j].effort : 0.0);
  }
}

Eigen::Vector3d OdeRobot::hand_center(int hand) const {
  const dReal* p = dGeomGetPosition(hand_geom(hand));
  return Eigen::Vector3d(p[0], p[1], p[2]);
}

std::vector<Eigen::Isometry3d> OdeRobot::link_poses() const {
  std::vector<Eigen::Isometry3d> pose(bodies_.size(), Eigen::Isometry3d::Identity());
  for (size_t i = 1; i < bodies_.size(); ++i) pose[i] = body_pose(bodies_[i]) * desc_.links[i].inertial_origin.inverse();
  return pose;
}

}  // namespace exemplar::sim
