// Strategy choice over a library (strategy_choice.hpp): every strategy planned
// through all stages, the feasible ones ranked by region margin.
#include "exemplar/planner/strategy_choice.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>

namespace exemplar {

double region_margin(const Object& target, const RegionResult& regions) {
  double margin = std::numeric_limits<double>::infinity();
  for (const ContactRegion& r : regions.contacts) {
    if (!r.chosen) return 0.0;
    double best = 0.0;  // the chosen point's own interval (the one holding it)
    for (const Interval& iv : r.intervals)
      if (iv.edge == r.chosen->edge && r.chosen->u >= iv.u0 - 1e-12 && r.chosen->u <= iv.u1 + 1e-12)
        best = std::max(best, std::min(r.chosen->u - iv.u0, iv.u1 - r.chosen->u) * target.edge_vector(iv.edge).norm());
    margin = std::min(margin, std::max(best, 0.0));
  }
  return std::isfinite(margin) ? margin : 0.0;
}

bool ranks_before(const StrategyOutcome& a, const StrategyOutcome& b) {
  if (a.feasible != b.feasible) return a.feasible;
  const double ma = a.margin_m.value_or(-1.0), mb = b.margin_m.value_or(-1.0);
  if (ma != mb) return ma > mb;
  const double ga = a.ground_beta.value_or(-std::numeric_limits<double>::infinity());
  const double gb = b.ground_beta.value_or(-std::numeric_limits<double>::infinity());
  return ga > gb;
}

namespace {

using Clock = std::chrono::steady_clock;

// make_plan returns its Plan by value; its force tracks point at the plan's own
// region problem, so a plan moved to the heap points them at its new home.
std::shared_ptr<const Plan> on_heap(Plan&& plan) {
  auto p = std::make_shared<Plan>(std::move(plan));
  p->example.object = &p->problem.example;
  p->target.object = &p->problem.target;
  return p;
}

}  // namespace

StrategyChoice choose_strategy(const Library& library, const Target& given, const RobotModel& robot,
                               const Scene& scene, const PlanOptions& options) {
  StrategyChoice choice;
  Target target = given;
  if (!target.mu_hand) target.mu_hand = library.target_mu_hand;
  for (const Strategy& s : library.strategies) {
    StrategyOutcome o;
    o.name = s.name;
    o.demonstration = s.demonstration;
    const auto t0 = Clock::now();
    try {
      // The region stage alone first (about 0.1 ms): the margin and ground beta
      // are reported even when a later stage refuses.
      {
        const PlanInputs in{s.demo, target, robot, scene};
        Plan regions_only;
        try {
          plan_stage::regions(in, options, regions_only);
          o.margin_m = region_margin(regions_only.problem.target, regions_only.regions);
        } catch (const PlanError&) {
        }
        o.ground_beta = regions_only.regions.ground_beta;
      }
      o.plan = on_heap(make_plan(s.demo, target, robot, scene, options));
      o.feasible = true;
    } catch (const PlanError& e) {
      o.check = e.check();
      o.reason = e.what();
    } catch (const InputError& e) {
      o.check = "input";
      o.reason = std::string("input: ") + e.what();
    }
    o.ms = std::chrono::duration<double, std::milli>(Clock::now() - t0).count();
    choice.outcomes.push_back(std::move(o));
  }
  for (size_t i = 0; i < choice.outcomes.size(); ++i) {
    if (!choice.outcomes[i].feasible) continue;
    const int k = static_cast<int>(i);
    if (choice.best < 0 || ranks_before(choice.outcomes[i], choice.outcomes[static_cast<size_t>(choice.best)])) {
      choice.runner_up = choice.best;
      choice.best = k;
    } else if (choice.runner_up < 0 ||
               ranks_before(choice.outcomes[i], choice.outcomes[static_cast<size_t>(choice.runner_up)])) {
      choice.runner_up = k;
    }
  }
  return choice;
}

std::string outcome_line(const StrategyOutcome& o) {
  char buf[160];
  std::string line = "strategy " + o.name + ": ";
  if (o.feasible) {
    std::snprintf(buf, sizeof buf, "feasible, margin %.4f m", o.margin_m.value_or(0.0));
    line += buf;
    if (o.ground_beta) {
      std::snprintf(buf, sizeof buf, ", ground beta %.3f", *o.ground_beta);
      line += buf;
    }
  } else {
    line += "refused: " + o.reason;
  }
  std::snprintf(buf, sizeof buf, " (%.1f ms)", o.ms);
  return line + buf;
}

}  // namespace exemplar
