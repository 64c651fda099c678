// The simulated world of one run: the humanoid (from the URDF), the table and
// the box (from scene + target + scenario), their contacts and the optional
// push, advanced one fixed physics step at a time under given joint torques.
// Nothing here knows about time outside the simulation or about transports.
#pragma once

#include "box_body.hpp"
#include "contacts.hpp"
#include "ode_robot.hpp"
#include "scenario.hpp"
#include "table.hpp"

#include "exemplar/common/demonstration.hpp"
#include "exemplar/common/scene.hpp"

#include <ode/ode.h>

#include <memory>

namespace exemplar::sim {

enum class Stepper {
  Full,   // dWorldStep: the exact (Dantzig LCP) solver
  Quick,  // dWorldQuickStep: iterative (projected Gauss-Seidel)
};

struct WorldOptions {
  double step = 0.001;      // s (1 kHz, the servo rate)
  Stepper stepper = Stepper::Full;
  int quick_iterations = 50;
  double joint_erp = 0.2;   // world ERP and CFM: the hinges and their stops
  double joint_cfm = 1e-10;
  double max_correcting_velocity = 0.2;  // m/s, contacts' depenetration speed limit
  ContactParams contact;    // frictions are replaced by the scenario's / target's when given
};

class SimWorld {
 public:
  // Frictions: the scenario's, else the target's, else options.contact's
  // (0.5 hand-box, 6 box-table). The box mass: the scenario's, else the target's.
  SimWorld(const RobotDescription& robot, const Eigen::VectorXd& q0, const Scene& scene, const Target& target,
           const Scenario& scenario, const WorldOptions& options = {});
  ~SimWorld();
  SimWorld(const SimWorld&) = delete;
  SimWorld& operator=(const SimWorld&) = delete;

  // One physics step with these joint torques (clamped to the effort limits).
  void step(const Eigen::VectorXd& tau);

  int64_t steps() const { return steps_; }
  double time() const { return static_cast<double>(steps_) * options_.step; }
  double dt() const { return options_.step; }
  const WorldOptions& options() const { return options_; }
  const Scene& scene() const { return scene_; }
  const Scenario& scenario() const { return scenario_; }

  OdeRobot& robot() { return *robot_; }
  const OdeRobot& robot() const { return *robot_; }
  const BoxBody& box() const { return *box_; }
  BoxBody& box() { return *box_; }
  const Table& table() const { return *table_; }
  const ContactModel& contacts() const { return *contacts_; }
  const Eigen::VectorXd& applied_torque() const { return applied_; }  // during the last step
  bool push_active() const { return push_active_; }                   // during the last step

 private:
  WorldOptions options_;
  Scene scene_;
  Scenario scenario_;
  dWorldID world_ = nullptr;
  dJointGroupID contact_group_ = nullptr;
  std::unique_ptr<OdeRobot> robot_;
  std::unique_ptr<Table> table_;
  std::unique_ptr<BoxBody> box_;
  std::unique_ptr<ContactModel> contacts_;
  Eigen::VectorXd applied_;
  int64_t steps_ = 0;
  bool push_active_ = false;
};

}  // namespace exemplar::sim
