// Contacts of one physics step: which pairs touch, with what surface (friction
// and spring-damper softness), and after the step what the hands did to the box.
//   hand sphere - box prism   exact point (prism_colliders), mu 0.5 by default
//   box prism   - table top   every corner below the top, mu 6 by default (foam)
//   other robot links - box, any robot link - table slab: ODE's colliders
// Friction is Coulomb (dContactApprox1: the limit is mu times the normal force)
// on a pyramid whose first direction lies in the tumble plane, so the planar
// model's mu holds exactly in the plane. Softness is given as a spring and a
// damper per pair and turned into ODE's ERP and CFM for the step size
// (ERP = h k / (h k + c), CFM = 1 / (h k + c)); sim/README.md says why.
#pragma once

#include "box_body.hpp"
#include "ode_robot.hpp"
#include "table.hpp"

#include <ode/ode.h>

#include <array>
#include <string>
#include <vector>

namespace exemplar::sim {

struct ContactSpring {
  double stiffness = 0;  // N/m
  double damping = 0;    // N s/m
};

struct ContactParams {
  double mu_hand_box = 0.5;
  double mu_box_table = 6.0;
  double mu_robot = 0.5;  // arms, torso against box or table
  ContactSpring hand_box{2e5, 800};
  ContactSpring box_table{1e6, 2000};
  ContactSpring robot{2e5, 800};
  bool arms_with_box = true;  // false: only the hand spheres touch the box
};

struct HandContact {
  bool active = false;                                    // touching the box this step
  Eigen::Vector3d force = Eigen::Vector3d::Zero();        // N, world, on the box
  Eigen::Vector3d point = Eigen::Vector3d::Zero();        // world, on the box surface
  double depth = 0;                                       // m
};

struct Penetration {
  std::string link;
  double depth = 0;  // m
};
// Robot links (other than the hand spheres) that overlap the box now, deepest
// first: a plan whose arm passes through the box shows up here at its start.
std::vector<Penetration> arm_box_penetrations(const OdeRobot& robot, const BoxBody& box);

class ContactModel {
 public:
  ContactModel(const ContactParams& params, double step, const Eigen::Vector3d& tumble_x,
               const Eigen::Vector3d& tumble_axis);

  // Creates this step's contact joints in `group` (emptied by the caller).
  void collide(dWorldID world, dJointGroupID group, const OdeRobot& robot, const BoxBody& box, const Table& table);
  // After the step: the hands' forces on the box from the joints' feedback.
  void read_feedback();

  const std::array<HandContact, 2>& hands() const { return hands_; }
  int table_contacts() const { return table_contacts_; }  // box corners on the table
  int robot_contacts() const { return robot_contacts_; }  // links other than the hand spheres, and hands on the table
  const ContactParams& params() const { return params_; }

 private:
  dSurfaceParameters surface(double mu, const ContactSpring& spring) const;
  void add(dWorldID world, dJointGroupID group, dBodyID b1, dBodyID b2, const dSurfaceParameters& s,
           const Eigen::Vector3d& position, const Eigen::Vector3d& normal, double depth, dJointFeedback* feedback);

  ContactParams params_;
  double step_;
  Eigen::Vector3d tumble_x_, tumble_axis_;
  std::array<HandContact, 2> hands_{};
  std::array<dJointFeedback, 2> hand_feedback_{};
  std::array<bool, 2> hand_joint_{{false, false}};
  int table_contacts_ = 0, robot_contacts_ = 0;
};

}  // namespace exemplar::sim
