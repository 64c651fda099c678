// SimWorld: ODE world set-up and the fixed step (torques, push, contacts, step,
// contact feedback).
#include "sim_world.hpp"

#include <mutex>

namespace exemplar::sim {
namespace {

void init_ode_once() {
  static std::once_flag once;
  std::call_once(once, [] {
    dInitODE2(0);
    dAllocateODEDataForThread(dAllocateMaskAll);
  });
}

}  // namespace

SimWorld::SimWorld(const RobotDescription& robot, const Eigen::VectorXd& q0, const Scene& scene, const Target& target,
                   const Scenario& scenario, const WorldOptions& options)
    : options_(options), scene_(scene), scenario_(scenario) {
  init_ode_once();
  dRandSetSeed(0);  // dWorldQuickStep reorders constraints with ODE's global generator
  world_ = dWorldCreate();
  const Eigen::Vector3d g = -scene_.gravity * scene_.up;
  dWorldSetGravity(world_, g.x(), g.y(), g.z());
  dWorldSetERP(world_, options_.joint_erp);
  dWorldSetCFM(world_, options_.joint_cfm);
  dWorldSetContactSurfaceLayer(world_, 0);
  // Deep penetrations (a plan whose arm starts inside the box) are resolved at
  // most this fast instead of launching the box; resting and pushing contacts
  // (depths of 0.01-0.3 mm) stay far below it.
  dWorldSetContactMaxCorrectingVel(world_, options_.max_correcting_velocity);
  dWorldSetQuickStepNumIterations(world_, options_.quick_iterations);
  contact_group_ = dJointGroupCreate(0);

  ContactParams cp = options_.contact;
  cp.mu_hand_box = scenario_.mu_hand_box.value_or(target.mu_hand.value_or(cp.mu_hand_box));
  cp.mu_box_table = scenario_.mu_box_table.value_or(target.mu_ground.value_or(cp.mu_box_table));
  cp.arms_with_box = cp.arms_with_box && scenario_.arms_with_box;
  options_.contact = cp;

  robot_ = std::make_unique<OdeRobot>(world_, robot, q0);
  table_ = std::make_unique<Table>(scene_);
  const BoxPrism prism = make_box_prism(target.object, scenario_.box_mass.value_or(0));
  box_ = std::make_unique<BoxBody>(world_, prism, scene_, box_rest_pose(scene_, prism, scenario_.box));
  contacts_ = std::make_unique<ContactModel>(cp, options_.step, scene_.plane_x, scene_.axis);
  applied_ = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(robot_->dof()));
}

SimWorld::~SimWorld() {
  contacts_.reset();
  box_.reset();
  table_.reset();
  robot_.reset();
  dJointGroupDestroy(contact_group_);
  dWorldDestroy(world_);
}

void SimWorld::step(const Eigen::VectorXd& tau) {
  applied_ = robot_->apply_torques(tau);

  const PushDisturbance& push = scenario_.push;
  const double t = time();
  push_active_ = push.enabled && t >= push.time - 1e-9 && t < push.time + push.duration - 1e-9;
  if (push_active_) {
    const BoxPrism& p = box_->prism();
    const Eigen::Vector3d local(push.point.x() - p.com.x(), push.point.y() - p.com.y(), push.lateral);
    const Eigen::Vector3d at = box_->pose() * local;
    dBodyAddForceAtPos(box_->body(), push.force.x(), push.force.y(), push.force.z(), at.x(), at.y(), at.z());
  }

  contacts_->collide(world_, contact_group_, *robot_, *box_, *table_);
  if (options_.stepper == Stepper::Full)
    dWorldStep(world_, options_.step);
  else
    dWorldQuickStep(world_, options_.step);
  contacts_->read_feedback();
  dJointGroupEmpty(contact_group_);
  ++steps_;
}

}  // namespace exemplar::sim
