// The task of tumbling (spec "The task"): unit forces [sin t, cos t, 0] through
// the centre of mass for t in an arc, and the facet fit of Eqs 3 and 4.
#pragma once

#include "exemplar/planner/regions.hpp"

#include <optional>
#include <vector>

namespace exemplar {

// max(0, max over t in [t0, t1] of nx sin t + ny cos t), exactly (t1 - t0 < 2 pi).
double task_support(double nx, double ny, double t0, double t1);

// Eq 4: max over facets with d > 1e-9 of d'/d; empty when a facet through the
// origin (d <= 1e-9) has d' > 1e-9, i.e. the grasp cannot resist the task.
std::optional<double> fmax_of(const std::vector<Facet>& facets);

}  // namespace exemplar
