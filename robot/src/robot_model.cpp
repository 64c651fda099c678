// RobotModel: common's read of the humanoid URDF (RobotDescription, urdfdom)
// turned into a KDL tree with kdl_parser; cached KDL chain solvers (pelvis ->
// hand-sphere centre) for forward kinematics and Jacobians, and a tree RNE
// solver for inverse dynamics.
#include "exemplar/robot/robot_model.hpp"

#include "exemplar/common/input_error.hpp"

#include <kdl/chain.hpp>
#include <kdl/chainfksolverpos_recursive.hpp>
#include <kdl/chainjnttojacsolver.hpp>
#include <kdl/jacobian.hpp>
#include <kdl/jntarray.hpp>
#include <kdl/tree.hpp>
#include <kdl/treefksolverpos_recursive.hpp>
#include <kdl/treeidsolver_recursive_newton_euler.hpp>
#include <kdl_parser/kdl_parser.hpp>
#include <urdf_parser/urdf_parser.h>

#include <algorithm>
#include <array>
#include <map>
#include <stdexcept>

namespace exemplar {
namespace {

const char* const kRoot = "pelvis";
const std::array<const char*, 2> kHandLink = {"r_hand", "l_hand"};

[[noreturn]] void bad(const std::string& what) { throw InputError("robot", what); }

std::vector<std::string> chain_joint_names(const KDL::Chain& chain) {
  std::vector<std::string> names;
  for (const auto& seg : chain.segments)
    if (seg.getJoint().getType() != KDL::Joint::None) names.push_back(seg.getJoint().getName());
  return names;
}

}  // namespace

struct RobotModel::Impl {
  RobotDescription description;  // name, identity, hand radius, joints: as read
  std::vector<JointInfo> joints;
  KDL::Tree tree;
  std::array<KDL::Chain, 2> chain;                 // pelvis -> hand sphere centre
  std::array<std::vector<int>, 2> chain_index;     // chain joint -> model index
  std::vector<int> tree_index;                     // model index -> tree q_nr
  double mass = 0;
  std::vector<LinkCapsule> capsules;
  std::map<std::string, std::pair<int, int>> segment_of;  // link -> (hand chain, segment count to its tip)

  // Solvers and scratch (they refer to the members above, so Impl never moves).
  std::array<std::unique_ptr<KDL::ChainFkSolverPos_recursive>, 2> fk;
  std::array<std::unique_ptr<KDL::ChainJntToJacSolver>, 2> jac;
  std::unique_ptr<KDL::TreeIdSolver_RNE> rne;
  std::unique_ptr<KDL::TreeFkSolverPos_recursive> tree_fk;
  std::array<KDL::JntArray, 2> q_chain;
  std::array<KDL::Jacobian, 2> j_chain;
  KDL::JntArray q_tree, qd_tree, qdd_tree, tau_tree;

  Impl() = default;
  Impl(const Impl& o)
      : description(o.description), joints(o.joints),
        tree(o.tree), chain(o.chain), chain_index(o.chain_index), tree_index(o.tree_index),
        mass(o.mass), capsules(o.capsules), segment_of(o.segment_of) {
    build_solvers();
  }
  Impl& operator=(const Impl&) = delete;

  void build_solvers() {
    for (size_t h = 0; h < 2; ++h) {
      fk[h] = std::make_unique<KDL::ChainFkSolverPos_recursive>(chain[h]);
      jac[h] = std::make_unique<KDL::ChainJntToJacSolver>(chain[h]);
      q_chain[h].resize(chain[h].getNrOfJoints());
      j_chain[h].resize(chain[h].getNrOfJoints());
    }
    rne = std::make_unique<KDL::TreeIdSolver_RNE>(tree, KDL::Vector(0, 0, -9.81));
    tree_fk = std::make_unique<KDL::TreeFkSolverPos_recursive>(tree);
    const unsigned n = tree.getNrOfJoints();
    q_tree.resize(n);
    qd_tree.resize(n);
    qdd_tree.resize(n);
    tau_tree.resize(n);
  }

  void check(const Eigen::VectorXd& q, const char* what) const {
    if (static_cast<size_t>(q.size()) != joints.size())
      throw std::invalid_argument(std::string("RobotModel: ") + what + " has " +
                                  std::to_string(q.size()) + " entries, the robot has " +
                                  std::to_string(joints.size()) + " joints");
  }
  void load_chain(const Eigen::VectorXd& q, size_t h) {
    check(q, "q");
    for (size_t i = 0; i < chain_index[h].size(); ++i) q_chain[h](i) = q(chain_index[h][i]);
  }
  void to_tree(const Eigen::VectorXd& v, KDL::JntArray& out) const {
    for (size_t i = 0; i < tree_index.size(); ++i) out(tree_index[i]) = v(static_cast<Eigen::Index>(i));
  }
};

RobotModel::RobotModel(const RobotModel& o) : impl_(std::make_unique<Impl>(*o.impl_)) {}
RobotModel::RobotModel(RobotModel&&) noexcept = default;
RobotModel& RobotModel::operator=(const RobotModel& o) {
  if (this != &o) impl_ = std::make_unique<Impl>(*o.impl_);
  return *this;
}
RobotModel& RobotModel::operator=(RobotModel&&) noexcept = default;
RobotModel::~RobotModel() = default;

RobotModel RobotModel::load(const std::string& urdf_path) { return RobotModel(RobotDescription::load(urdf_path)); }

RobotModel::RobotModel(const RobotDescription& description) : impl_(std::make_unique<Impl>()) {
  Impl& m = *impl_;
  m.description = description;
  const urdf::ModelInterface& model = *description.urdf_model();
  if (!kdl_parser::treeFromUrdfModel(model, m.tree)) bad("kdl_parser could not build a tree");

  // Hand chains: pelvis -> hand, ending at the hand sphere's centre.
  std::array<std::vector<std::string>, 2> names;
  for (size_t h = 0; h < 2; ++h) {
    const std::string hand = kHandLink[h];
    urdf::LinkConstSharedPtr link = model.getLink(hand);
    const urdf::Collision* sphere = nullptr;
    for (const auto& c : link->collision_array)
      if (c && c->geometry && c->geometry->type == urdf::Geometry::SPHERE) sphere = c.get();
    KDL::Chain& chain = m.chain[h];
    if (!m.tree.getChain(kRoot, hand, chain)) bad("no chain from pelvis to '" + hand + "'");
    const auto& p = sphere->origin.position;
    chain.addSegment(KDL::Segment(hand + "_center", KDL::Joint(KDL::Joint::None),
                                  KDL::Frame(KDL::Vector(p.x, p.y, p.z))));
    names[h] = chain_joint_names(chain);
  }

  // Joint order: the description's (waist, right arm, left arm); KDL's chains agree.
  std::vector<std::string> order;
  for (const JointDescription& j : description.joints) order.push_back(j.name);
  for (size_t h = 0; h < 2; ++h)
    for (size_t i = 0; i < names[h].size(); ++i) {
      const auto at = std::find(order.begin(), order.end(), names[h][i]);
      if (at == order.end()) bad("KDL chain joint '" + names[h][i] + "' is not in the joint order");
      m.chain_index[h].push_back(static_cast<int>(at - order.begin()));
    }

  std::map<std::string, int> q_nr;
  for (const auto& [sname, element] : m.tree.getSegments()) {
    const KDL::Joint& j = GetTreeElementSegment(element).getJoint();
    if (j.getType() != KDL::Joint::None) q_nr[j.getName()] = static_cast<int>(GetTreeElementQNr(element));
  }
  m.joints = description.joint_infos();
  for (const std::string& jn : order) m.tree_index.push_back(q_nr.at(jn));

  for (const auto& [sname, element] : m.tree.getSegments())
    m.mass += GetTreeElementSegment(element).getInertia().getMass();

  // Arm links: every segment of a hand chain below the shared waist; their cylinder collisions.
  for (size_t h = 0; h < 2; ++h) {
    const KDL::Chain& chain = m.chain[h];
    for (unsigned s = 0; s < chain.getNrOfSegments(); ++s) {
      const std::string& seg = chain.getSegment(s).getName();
      if (!m.segment_of.count(seg)) m.segment_of[seg] = {static_cast<int>(h), static_cast<int>(s) + 1};
    }
  }
  for (const auto& [seg, where] : m.segment_of) {
    if (seg == kHandLink[0] || seg == kHandLink[1]) continue;
    urdf::LinkConstSharedPtr link = model.getLink(seg);
    if (!link) continue;  // the hand-centre tip segments
    for (const auto& c : link->collision_array) {
      if (!c || !c->geometry || c->geometry->type != urdf::Geometry::CYLINDER) continue;
      const auto& cyl = static_cast<const urdf::Cylinder&>(*c->geometry);
      const auto& o = c->origin;
      const urdf::Vector3 half = o.rotation * urdf::Vector3(0, 0, 0.5 * cyl.length);
      const Eigen::Vector3d p(o.position.x, o.position.y, o.position.z), e(half.x, half.y, half.z);
      m.capsules.push_back({seg, p - e, p + e, cyl.radius});
    }
  }

  m.build_solvers();
}

const RobotDescription& RobotModel::description() const { return impl_->description; }
size_t RobotModel::dof() const { return impl_->joints.size(); }
const std::vector<JointInfo>& RobotModel::joints() const { return impl_->joints; }
const std::string& RobotModel::name() const { return impl_->description.name; }
uint32_t RobotModel::identity() const { return impl_->description.identity; }
double RobotModel::hand_radius() const { return impl_->description.hand_radius; }
double RobotModel::mass() const { return impl_->mass; }

int RobotModel::joint_index(const std::string& name) const {
  for (size_t i = 0; i < impl_->joints.size(); ++i)
    if (impl_->joints[i].name == name) return static_cast<int>(i);
  return -1;
}

Eigen::Vector3d RobotModel::hand_center(const Eigen::VectorXd& q, Hand h) const {
  const size_t k = static_cast<size_t>(h);
  impl_->load_chain(q, k);
  KDL::Frame f;
  impl_->fk[k]->JntToCart(impl_->q_chain[k], f);
  return Eigen::Vector3d(f.p.x(), f.p.y(), f.p.z());
}

Eigen::Matrix3Xd RobotModel::hand_jacobian(const Eigen::VectorXd& q, Hand h) const {
  const size_t k = static_cast<size_t>(h);
  impl_->load_chain(q, k);
  impl_->jac[k]->JntToJac(impl_->q_chain[k], impl_->j_chain[k]);
  Eigen::Matrix3Xd J = Eigen::Matrix3Xd::Zero(3, static_cast<Eigen::Index>(dof()));
  const auto& idx = impl_->chain_index[k];
  for (size_t i = 0; i < idx.size(); ++i)
    J.col(idx[i]) = impl_->j_chain[k].data.block<3, 1>(0, static_cast<Eigen::Index>(i));
  return J;
}

Eigen::Matrix3Xd RobotModel::point_positions(const Eigen::VectorXd& q, const std::string& link,
                                             const Eigen::Matrix3Xd& offsets, Eigen::MatrixXd* jacobian) const {
  Impl& m = *impl_;
  const auto it = m.segment_of.find(link);
  if (it == m.segment_of.end()) throw std::invalid_argument("RobotModel: link '" + link + "' is on no hand chain");
  const size_t k = static_cast<size_t>(it->second.first);
  const int seg = it->second.second;
  m.load_chain(q, k);
  KDL::Frame f;
  if (m.fk[k]->JntToCart(m.q_chain[k], f, seg) < 0) throw std::runtime_error("RobotModel: KDL forward kinematics failed for " + link);
  const Eigen::Index n = offsets.cols();
  Eigen::Matrix3Xd out(3, n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const KDL::Vector p = f * KDL::Vector(offsets(0, i), offsets(1, i), offsets(2, i));
    out.col(i) = Eigen::Vector3d(p.x(), p.y(), p.z());
  }
  if (jacobian) {
    if (m.jac[k]->JntToJac(m.q_chain[k], m.j_chain[k], seg) < 0)
      throw std::runtime_error("RobotModel: KDL Jacobian failed for " + link);
    jacobian->setZero(3 * n, static_cast<Eigen::Index>(dof()));
    const auto& idx = m.chain_index[k];
    KDL::Jacobian J(m.j_chain[k].columns());
    for (Eigen::Index i = 0; i < n; ++i) {
      J.data = m.j_chain[k].data;
      const Eigen::Vector3d r = out.col(i) - Eigen::Vector3d(f.p.x(), f.p.y(), f.p.z());
      J.changeRefPoint(KDL::Vector(r.x(), r.y(), r.z()));
      for (size_t c = 0; c < idx.size(); ++c)
        jacobian->block<3, 1>(3 * i, idx[c]) = J.data.block<3, 1>(0, static_cast<Eigen::Index>(c));
    }
  }
  return out;
}

Eigen::Vector3d RobotModel::point_position(const Eigen::VectorXd& q, const std::string& link,
                                           const Eigen::Vector3d& offset) const {
  return point_positions(q, link, offset).col(0);
}

Eigen::Matrix3Xd RobotModel::point_jacobian(const Eigen::VectorXd& q, const std::string& link,
                                            const Eigen::Vector3d& offset) const {
  Eigen::MatrixXd J;
  point_positions(q, link, offset, &J);
  return J;
}

const std::vector<LinkCapsule>& RobotModel::arm_capsules() const { return impl_->capsules; }

Eigen::VectorXd RobotModel::inverse_dynamics(const Eigen::VectorXd& q, const Eigen::VectorXd& qd,
                                             const Eigen::VectorXd& qdd) const {
  Impl& m = *impl_;
  m.check(q, "q");
  m.check(qd, "qd");
  m.check(qdd, "qdd");
  m.to_tree(q, m.q_tree);
  m.to_tree(qd, m.qd_tree);
  m.to_tree(qdd, m.qdd_tree);
  if (m.rne->CartToJnt(m.q_tree, m.qd_tree, m.qdd_tree, KDL::WrenchMap(), m.tau_tree) < 0)
    throw std::runtime_error("RobotModel: KDL inverse dynamics failed");
  Eigen::VectorXd tau(static_cast<Eigen::Index>(dof()));
  for (size_t i = 0; i < m.tree_index.size(); ++i) tau(static_cast<Eigen::Index>(i)) = m.tau_tree(m.tree_index[i]);
  return tau;
}

Eigen::VectorXd RobotModel::contact_torques(const Eigen::VectorXd& q, const Eigen::Vector3d& f_right,
                                            const Eigen::Vector3d& f_left, const Eigen::Vector3d& arm_right,
                                            const Eigen::Vector3d& arm_left) const {
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(dof()));
  const Eigen::Vector3d f[2] = {f_right, f_left};
  const Eigen::Vector3d arm[2] = {arm_right, arm_left};
  for (size_t k = 0; k < 2; ++k) {
    impl_->load_chain(q, k);
    impl_->jac[k]->JntToJac(impl_->q_chain[k], impl_->j_chain[k]);
    const Eigen::Vector3d moment = arm[k].cross(f[k]);
    const auto& idx = impl_->chain_index[k];
    for (size_t i = 0; i < idx.size(); ++i) {
      const auto col = impl_->j_chain[k].data.col(static_cast<Eigen::Index>(i));
      tau(idx[i]) += col.head<3>().dot(f[k]) + col.tail<3>().dot(moment);
    }
  }
  return tau;
}

Eigen::Vector3d RobotModel::center_of_mass(const Eigen::VectorXd& q) const {
  Impl& m = *impl_;
  m.check(q, "q");
  m.to_tree(q, m.q_tree);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& [sname, element] : m.tree.getSegments()) {
    const KDL::RigidBodyInertia& I = GetTreeElementSegment(element).getInertia();
    if (I.getMass() <= 0) continue;
    KDL::Frame f;
    if (m.tree_fk->JntToCart(m.q_tree, f, sname) < 0)
      throw std::runtime_error("RobotModel: KDL forward kinematics failed for " + sname);
    const KDL::Vector c = f * I.getCOG();
    sum += I.getMass() * Eigen::Vector3d(c.x(), c.y(), c.z());
  }
  return sum / m.mass;
}

Eigen::VectorXd RobotModel::home() const { return impl_->description.home(); }

}  // namespace exemplar
