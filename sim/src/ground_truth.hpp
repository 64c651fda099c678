// Ground truth for tests and plots (never for the firmware): the box's exact
// pose and velocity, the hands' contact forces and points on the box (from
// the contact joints' dJointFeedback), exact joint angles, rates and applied
// torques, and the box outline so that a log can be drawn on its own.
#pragma once

#include "sim_world.hpp"

#include "exemplar/sim_truth_t.hpp"

namespace exemplar::sim {

exemplar::sim_truth_t ground_truth(const SimWorld& world, int64_t utime);

}  // namespace exemplar::sim
