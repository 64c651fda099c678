// Contact forces for one instant of a quasistatic tumble (Sec 3.4): minimise the
// sum of hand normal forces subject to static equilibrium of the object (weight
// through its centre of mass), hand forces in their friction cones, and the
// ground force in its cone at the pivot. Solved with NLopt (SLSQP), then the
// optimum is snapped onto its active constraints so equilibrium holds to rounding.
#pragma once

#include "exemplar/common/geometry.hpp"
#include "exemplar/planner/regions.hpp"

#include <stdexcept>
#include <vector>

namespace exemplar {

struct HandContact {
  Vec2 point;   // object frame
  Vec2 normal;  // inward unit normal, object frame
  bool active = true;
  double min_normal = -1;  // N: this hand's least normal force (< 0: the problem's)
};

struct ForceProblem {
  const Object* object = nullptr;
  double mass = 0;          // kg
  double gravity = 9.81;    // m/s^2
  double rotation = 0;      // rad about the pivot, CCW
  std::vector<HandContact> hands;
  double mu_hand = 0.4;     // the conservative coefficient the plan uses
  double mu_ground = 6.0;
  double min_normal = 0.0;  // N: every active hand presses at least this much (keeps it in touch)
  // Box dynamics (all zero: quasistatic, the paper's Sec 3.4). With them the
  // forces also supply the rotation's inertial wrench about the fixed pivot:
  // m a_com (a_com = alpha x r_c - omega^2 r_c) and I_pivot alpha.
  double omega = 0.0;       // rad/s, rotation rate
  double alpha = 0.0;       // rad/s^2, rotation acceleration
  double inertia = 0.0;     // kg m^2 about the COM, tumble axis
};

// Uniform-density planar moment of inertia about the COM (kg m^2 about the
// tumble axis) of a prism of `mass` with cross-section `object`.
double planar_inertia(const Object& object, double mass);

// All vectors in the world planar frame (origin at the pivot, x right, y up).
struct ForceSolution {
  std::vector<Vec2> hand_force;          // N, zero for inactive hands
  std::vector<double> normal, tangential;  // N, per hand, along its normal / tangent (n rotated +90 deg)
  Vec2 ground_force = Vec2::Zero();      // N
  double hand_torque = 0;                // N m about the pivot, CCW positive
  double objective = 0;                  // N, sum of hand normal forces
  double residual = 0;                   // N (and N m), max equilibrium error
};

class ForceError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Throws ForceError when no forces satisfy the constraints.
ForceSolution solve_contact_forces(const ForceProblem& problem);

// The largest f such that the problem with every active hand's least normal
// force scaled by f has a solution (exact: the LP's vertices are enumerated);
// < 0 when it has none even at f = 0. Unbounded problems (hands squeezing
// against each other) return their largest vertex, so call it where f = 1
// is infeasible.
double max_preload_scale(const ForceProblem& problem);

}  // namespace exemplar
