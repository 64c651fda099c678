// The region stage and the force stage agree (issue 12): over seeded random
// objects (random_targets.hpp), every object whose regions are feasible gets
// contact forces at every sample of its retimed motion, so a refusal always
// comes from the region stage with its reason.
#include "exemplar/planner/plan_pipeline.hpp"
#include "random_targets.hpp"
#include "shipped_fixture.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <iostream>

using namespace exemplar;

namespace {

struct Sweep {
  int objects = 0, region_refused = 0, untumblable = 0, region_feasible = 0, force_feasible = 0;
  std::vector<std::string> disagreements;  // region-feasible objects without forces
};

Sweep sweep(int n, uint64_t seed, const PlanOptions& opt) {
  const test::Shipped& f = test::shipped();
  test::RandomTargets draw(seed);
  Sweep out;
  for (int i = 0; i < n; ++i) {
    const Target t = draw.next();
    ++out.objects;
    const PlanInputs in{f.demo, t, f.robot, f.scene};
    Plan plan;
    try {
      plan_stage::regions(in, opt, plan);
    } catch (const PlanError&) {
      ++out.region_refused;
      continue;
    }
    try {
      plan_stage::retiming(in, opt, plan);
    } catch (const InputError&) {
      ++out.untumblable;  // COM left of the pivot, or never above it: not a plannable object
      continue;
    }
    ++out.region_feasible;
    try {
      plan_stage::forces(in, opt, plan);
      ++out.force_feasible;
    } catch (const PlanError& e) {
      out.disagreements.push_back("object " + std::to_string(i) + ": " + test::describe(t) + ": " + e.what());
    }
  }
  return out;
}

int env_int(const char* name, int fallback) {
  const char* v = std::getenv(name);
  return v ? std::atoi(v) : fallback;
}

}  // namespace

// 60 objects at the plan's defaults (seed 7: its object 45, 2.07 kg, had no forces before the preload scaling); EXEMPLAR_SWEEP_N / EXEMPLAR_SWEEP_SEED
// run a larger sweep by hand (the counts are printed).
TEST(StageAgreement, RegionFeasibleObjectsGetForces) {
  const int n = env_int("EXEMPLAR_SWEEP_N", 60);
  const uint64_t seed = static_cast<uint64_t>(env_int("EXEMPLAR_SWEEP_SEED", 7));
  PlanOptions opt;
  if (const char* p = std::getenv("EXEMPLAR_SWEEP_PRELOAD_N")) opt.preload_n = std::atof(p);
  if (const char* m = std::getenv("EXEMPLAR_SWEEP_MU_FACTOR")) opt.mu_factor = std::atof(m);
  if (std::getenv("EXEMPLAR_SWEEP_QUASISTATIC")) opt.box_dynamics = false;
  const Sweep s = sweep(n, seed, opt);
  std::cout << "sweep seed " << seed << ": " << s.objects << " objects, " << s.region_refused << " region-refused, "
            << s.untumblable << " untumblable, " << s.region_feasible << " region-feasible, " << s.force_feasible
            << " of them force-feasible\n";
  for (const std::string& d : s.disagreements) ADD_FAILURE() << d;
  EXPECT_GT(s.region_feasible, n / 3);  // the sweep exercises the force stage
}

// The issue's example: regions feasible, and before the preload scaling "no
// contact forces hold the object at rotation 0 deg" (it planned only with
// --preload-n 0). The push hand's normal force must lie in 6.0-8.6 N at t = 0.
TEST(StageAgreement, LightPentagonGetsForcesWithAScaledPreload) {
  const test::Shipped& f = test::shipped();
  Target t;
  t.object.shape = make_object({{0, 0}, {0.2643, 0}, {0.3159, 0.4582}, {0.0131, 0.4582}, {-0.0246, 0.4181}}, std::nullopt);
  t.object.mass = 2.08;
  t.object.depth = 0.3;
  t.mu_hand = 0.42;
  const PlanOptions opt;
  const PlanInputs in{f.demo, t, f.robot, f.scene};
  Plan plan;
  plan_stage::regions(in, opt, plan);
  plan_stage::retiming(in, opt, plan);
  plan_stage::forces(in, opt, plan);
  const ForceTrack& tg = plan.target;
  EXPECT_LT(tg.preload_scale.front(), 1.0);
  EXPECT_GT(tg.preload_scale.front(), 0.5);
  EXPECT_NEAR(tg.min_normal[0][0], 0.8 * 8.6056, 0.01);  // 0.8 of the most (scipy linprog: 8.6056 N)
  for (size_t k = 0; k < tg.t.size(); ++k) {
    EXPECT_LT(tg.forces[k].residual, 1e-6);
    for (size_t c = 0; c < tg.points.size(); ++c)
      if (tg.active[k][c]) EXPECT_GE(tg.forces[k].normal[c], tg.min_normal[k][c] - 1e-9) << "t " << tg.t[k];
  }
}
