// Parameter sweeps behind the paper's Fig 8 left (which pivot-to-COM angles of a
// box admit a plan) and Fig 9 (region length against mu_hand and against 1/beta).
#pragma once

#include "exemplar/planner/problem_json.hpp"
#include "exemplar/planner/regions.hpp"

#include <functional>
#include <string>

namespace exemplar {

enum class SweepVar { Aspect, Mu, InvBeta };

struct SweepRange {
  double from, to;
  int steps;
};

SweepRange default_range(SweepVar var);

// A box with the target's pivot-to-COM distance and the given pivot-to-COM angle (rad).
Object box_with_angle(double ell, double angle);

// Runs the sweep; `progress(k, n)` is called after each point. The document has
// the shape of planner/README.md ("vary", "x_label", "contacts", "points", ...).
Json run_sweep(const Problem& base, SweepVar var, const SweepRange& range, Select select,
               const std::function<void(int, int)>& progress = {});

}  // namespace exemplar
