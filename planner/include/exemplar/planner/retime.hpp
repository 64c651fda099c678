// Retiming of the object motion (Eq 13): the target's rotation over time, keeping
// the demonstration's timing so that the critical point (centre of mass right
// above the pivot) happens at the same instant in both motions.
#pragma once

#include "exemplar/planner/regions.hpp"

#include <vector>

namespace exemplar {

// Angle from horizontal of the pivot-to-COM vector at rest (rad).
double com_angle(const Object& obj);

struct Retiming {
  double alpha_example = 0, alpha_target = 0;  // com_angle of each object at rest
  double psi = 1, phi = 1;                     // Eq 13 scale factors at start and end
  double t0 = 0, duration = 0;                 // the motion spans [t0, t0 + duration]
};

// Throws InputError("target.object" / "object") when an object cannot be tumbled
// through its critical point (COM left of the pivot at rest, or never above it).
Retiming make_retiming(const Object& example, const Object& target, double t0, double duration);

// Eq 13: the target's rotation about its pivot at time t, given the example's
// rotation theta_ex (and its rate) at that time.
struct RetimedSample {
  double theta, theta_dot;
};
RetimedSample retime(const Retiming& r, double t, double theta_ex, double theta_ex_dot);

// A demonstrated trajectory sampled at arbitrary times: C1 cubic Hermite with
// Catmull-Rom slopes (a few lines, exact on the samples; a library spline would
// factor a dense n x n system for the same result here).
struct Trajectory {
  std::vector<double> t, theta;
  double at(double time) const;
  double rate(double time) const;
};

}  // namespace exemplar
