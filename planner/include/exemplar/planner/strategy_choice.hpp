// Choosing a strategy of a library for a target (docs/strategy-library.md):
// plan with every strategy (all stages; a refusal from any stage is that
// strategy's reason) and rank the feasible ones by their REGION MARGIN, the
// smallest over the plan's contacts of the chosen point's distance (m, along
// its edge) to the nearer end of its region interval at beta; ties go to the
// larger ground beta. The coverage map (coverage.hpp) ranks by the same score.
#pragma once

#include "exemplar/planner/library.hpp"
#include "exemplar/planner/plan_pipeline.hpp"

#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace exemplar {

// The region margin (m) of a region result whose contacts all have a chosen
// point: min over contacts of min(u - u0, u1 - u) * |edge| on the chosen
// point's interval. A region interval ends at its edge's vertices at the
// latest (a corner is no place to press), so the distance does not continue
// round a corner into the next edge's interval.
double region_margin(const Object& target, const RegionResult& regions);

// One strategy's outcome on the target.
struct StrategyOutcome {
  std::string name, demonstration;
  bool feasible = false;
  std::string check, reason;           // refused: PlanError's check and what() (or "input" for bad input)
  std::optional<double> margin_m;      // whenever the region stage passed
  std::optional<double> ground_beta;   // whenever the region stage ran
  double ms = 0;                       // wall time of this strategy's planning
  std::shared_ptr<const Plan> plan;    // feasible only
};

// True when a ranks before b: feasible first, then the larger margin, then the larger ground beta.
bool ranks_before(const StrategyOutcome& a, const StrategyOutcome& b);

struct StrategyChoice {
  std::vector<StrategyOutcome> outcomes;  // in the library's order
  int best = -1;                          // index into outcomes; -1 when none is feasible
  int runner_up = -1;                     // the next feasible one, or -1
};

// Plans the target with every strategy. An InputError raised while planning
// with one strategy (its example grasp cannot resist the task at the target's
// mu_hand, its joints are not the robot's, ...) refuses that strategy (check
// "input"); the target itself was read before.
StrategyChoice choose_strategy(const Library& library, const Target& target, const RobotModel& robot,
                               const Scene& scene, const PlanOptions& options);

// One line per strategy: "strategy NAME: feasible, margin 0.0412 m, ground beta 0.83 (612 ms)"
// or "strategy NAME: refused: <check>: <reason> (3 ms)".
std::string outcome_line(const StrategyOutcome& o);

}  // namespace exemplar
