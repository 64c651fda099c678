// Strategy libraries: reading (errors name the file, then the field), the
// region margin, the ranking, and the coverage map against plan_stage::regions.
#include "exemplar/planner/coverage.hpp"
#include "exemplar/planner/library.hpp"
#include "exemplar/planner/strategy_choice.hpp"
#include "exemplar/planner/sweep.hpp"
#include "shipped_fixture.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>

namespace exemplar {
namespace {

namespace fs = std::filesystem;

// A folder of this test's own (ctest runs tests in parallel processes).
fs::path test_dir() {
  const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
  const fs::path d = fs::temp_directory_path() / (std::string("exemplar-library-") + info->name() + "-" +
                                                  std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const Json& doc) { std::ofstream(p) << doc.dump(1); }

Json shipped_doc() { return read_json_file(EXEMPLAR_DATA "/demonstration.json"); }

std::string error_of(const std::vector<std::string>& paths) {
  try {
    read_library(paths);
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Library, ReadsLibraryJsonWithPathsRelativeToIt) {
  const fs::path d = test_dir();
  fs::create_directories(d / "demos");
  write(d / "demos" / "a.json", shipped_doc());
  write(d / "library.json", {{"format", "exemplar-library"}, {"version", 1}, {"description", "x"},
                             {"reference_half_diagonal_m", 0.3},
                             {"strategies", {{{"name", "first"}, {"demonstration", "demos/a.json"}},
                                             {{"name", "second"}, {"demonstration", "./demos/../demos/a.json"}}}}});
  for (const std::string& p : {(d / "library.json").string(), d.string()}) {
    const Library lib = read_library({p});
    ASSERT_EQ(lib.strategies.size(), 2u);
    EXPECT_EQ(lib.strategies[0].name, "first");
    EXPECT_EQ(lib.strategies[1].demonstration, (d / "demos" / "a.json").string());
    EXPECT_DOUBLE_EQ(lib.reference_half_diagonal_m, 0.3);
    EXPECT_FALSE(lib.single_demonstration);
  }
  const Library one = read_library({EXEMPLAR_DATA "/demonstration.json"});
  EXPECT_TRUE(one.single_demonstration);
  EXPECT_EQ(one.strategies[0].name, "demonstration");
  EXPECT_DOUBLE_EQ(one.reference_half_diagonal_m, 0.27);
}

TEST(Library, TargetFrictionIsTheLibrarysOrElseTheFirstDemonstrations) {
  const fs::path d = test_dir();
  Json grippy = shipped_doc();
  grippy["mu_hand"] = 0.9;
  write(d / "grippy.json", grippy);
  write(d / "shipped.json", shipped_doc());
  // A folder: its demonstrations sorted by name, the first (grippy, 0.9) gives it.
  EXPECT_DOUBLE_EQ(read_library({d.string()}).target_mu_hand, 0.9);
  EXPECT_DOUBLE_EQ(read_library({(d / "shipped.json").string(), (d / "grippy.json").string()}).target_mu_hand, 0.5);
  EXPECT_DOUBLE_EQ(read_library({(d / "grippy.json").string()}).target_mu_hand, 0.9);
  Json doc = {{"format", "exemplar-library"}, {"version", 1}, {"target_mu_hand", 0.35},
              {"strategies", {{{"name", "g"}, {"demonstration", "grippy.json"}}}}};
  write(d / "library.json", doc);
  EXPECT_DOUBLE_EQ(read_library({d.string()}).target_mu_hand, 0.35);
  doc["target_mu_hand"] = -0.1;
  write(d / "library.json", doc);
  EXPECT_NE(error_of({d.string()}).find("library.json: target_mu_hand"), std::string::npos) << error_of({d.string()});
}

TEST(Library, FolderWithoutLibraryJsonTakesItsDemonstrationsSorted) {
  const fs::path d = test_dir();
  write(d / "zeta.json", shipped_doc());
  write(d / "alpha.json", shipped_doc());
  write(d / "target.json", read_json_file(EXEMPLAR_DATA "/targets/box-30x52.json"));
  const Library lib = read_library({d.string()});
  ASSERT_EQ(lib.strategies.size(), 2u);
  EXPECT_EQ(lib.strategies[0].name, "alpha");
  EXPECT_EQ(lib.strategies[1].name, "zeta");
  fs::remove(d / "zeta.json");
  fs::remove(d / "alpha.json");
  EXPECT_NE(error_of({d.string()}).find(d.string() + ": no library.json"), std::string::npos);
}

TEST(Library, ErrorsNameTheFileAndTheField) {
  const fs::path d = test_dir();
  write(d / "d.json", shipped_doc());
  const std::string lib = (d / "library.json").string();
  auto with = [&](const Json& strategies) {
    write(lib, {{"format", "exemplar-library"}, {"version", 1}, {"strategies", strategies}});
    return error_of({lib});
  };
  EXPECT_EQ(with({{{"name", "a"}}}), lib + ": strategies[0].demonstration: missing");
  EXPECT_EQ(with({{{"name", "a"}, {"demonstration", 3}}}), lib + ": strategies[0].demonstration: expected a string, got number");
  EXPECT_EQ(with({{{"name", "a"}, {"demonstration", "nope.json"}}}),
            lib + ": strategies[0].demonstration: nope.json: cannot open file");
  EXPECT_EQ(with({{{"name", "a"}, {"demonstration", "d.json"}}, {{"name", "a"}, {"demonstration", "d.json"}}}),
            lib + ": strategies[1].name: duplicate strategy name 'a'");
  EXPECT_EQ(with(Json::array()), lib + ": strategies: a library needs at least one strategy");
  Json bad = shipped_doc();
  bad["trajectory"]["theta"][3] = "x";
  write(d / "bad.json", bad);
  EXPECT_EQ(with({{{"name", "a"}, {"demonstration", "bad.json"}}}).rfind(lib + ": strategies[0].demonstration: bad.json: trajectory.theta[3]", 0), 0u);
  // several files: the bad one by name; a library among them is refused
  EXPECT_EQ(error_of({(d / "d.json").string(), (d / "bad.json").string()}).rfind((d / "bad.json").string() + ": trajectory.theta[3]", 0), 0u);
  write(lib, {{"format", "exemplar-library"}, {"version", 1}, {"strategies", {{{"name", "a"}, {"demonstration", "d.json"}}}}});
  EXPECT_NE(error_of({(d / "d.json").string(), lib}).find("a library among several files"), std::string::npos);
  EXPECT_NE(error_of({(d / "d.json").string(), (d / "d.json").string()}).find("duplicate strategy name 'd'"), std::string::npos);
  write(lib, {{"format", "exemplar-library"}, {"version", 2}, {"strategies", Json::array()}});
  EXPECT_EQ(error_of({lib}), lib + ": version: unsupported version (this planner reads version 1)");
}

TEST(StrategyChoice, RegionMarginIsTheNearestIntervalEndOverContacts) {
  const Object box = box_with_angle(0.27, 50 * M_PI / 180);  // edges: bottom, right, top, left
  RegionResult r;
  ContactRegion a, b;
  a.intervals = {{1, 0.2, 0.9}};
  a.chosen = Chosen{1, 0.8, box.point_on_edge(1, 0.8)};
  b.intervals = {{0, 0.1, 0.3}, {2, 0.0, 0.6}};
  b.chosen = Chosen{2, 0.25, box.point_on_edge(2, 0.25)};
  r.contacts = {a, b};
  const double right = box.edge_vector(1).norm(), top = box.edge_vector(2).norm();
  EXPECT_NEAR(region_margin(box, r), std::min(0.1 * right, 0.25 * top), 1e-12);
  r.contacts[1].chosen.reset();
  EXPECT_EQ(region_margin(box, r), 0.0);
}

TEST(StrategyChoice, RanksFeasibleThenMarginThenGroundBeta) {
  StrategyOutcome refused, small, big, big_beta;
  refused.margin_m = 1.0;
  small.feasible = big.feasible = big_beta.feasible = true;
  small.margin_m = 0.02;
  big.margin_m = big_beta.margin_m = 0.05;
  big.ground_beta = 0.7;
  big_beta.ground_beta = 0.9;
  EXPECT_TRUE(ranks_before(small, refused));
  EXPECT_TRUE(ranks_before(big, small));
  EXPECT_TRUE(ranks_before(big_beta, big));
  EXPECT_FALSE(ranks_before(big, big_beta));
}

TEST(StrategyChoice, NoFeasibleStrategyGivesEveryReason) {
  const auto& s = test::shipped();
  Library lib;
  for (const char* name : {"one", "two"}) lib.strategies.push_back({name, "x.json", "", s.demo});
  const StrategyChoice c =
      choose_strategy(lib, test::target_file("box-flat-infeasible.json"), s.robot, s.scene, PlanOptions{});
  EXPECT_EQ(c.best, -1);
  ASSERT_EQ(c.outcomes.size(), 2u);
  for (const StrategyOutcome& o : c.outcomes) {
    EXPECT_FALSE(o.feasible);
    EXPECT_EQ(o.check, "ground role");
    EXPECT_EQ(outcome_line(o).rfind("strategy " + o.name + ": refused: ground role: ", 0), 0u);
  }
}

TEST(Coverage, CellsAreThePlanRegionStage) {
  const auto& s = test::shipped();
  Library lib;
  lib.strategies.push_back({"shipped", "x.json", "", s.demo});
  CoverageGrid g;
  g.angles = 13;
  g.mus = 3;
  const CoverageMap map = coverage_map(lib, g, s.robot, s.scene);
  ASSERT_EQ(map.angles_deg.size(), 13u);
  EXPECT_DOUBLE_EQ(map.angles_deg.back(), 80.0);
  int feasible = 0;
  for (size_t m = 0; m < map.mu_hand.size(); ++m)
    for (size_t a = 0; a < map.angles_deg.size(); ++a) {
      const Target t = coverage_target(g, map.angles_deg[a], map.mu_hand[m]);
      EXPECT_NEAR(std::atan2(t.object.shape.com.y(), t.object.shape.com.x()) * 180 / M_PI, map.angles_deg[a], 1e-9);
      Plan plan;
      bool ok = true;
      try {
        plan_stage::regions({s.demo, t, s.robot, s.scene}, PlanOptions{}, plan);
      } catch (const PlanError&) {
        ok = false;
      }
      const CoverageCell& c = map.cells[0][m][a];
      EXPECT_EQ(c.feasible, ok) << map.angles_deg[a] << " deg, mu " << map.mu_hand[m];
      EXPECT_EQ(map.winner[m][a], ok ? 0 : -1);
      if (ok) {
        EXPECT_DOUBLE_EQ(*c.margin_m, region_margin(plan.problem.target, plan.regions));
        EXPECT_DOUBLE_EQ(*map.lead_m[m][a], *c.margin_m);  // no runner-up
      }
      feasible += ok;
    }
  EXPECT_GT(feasible, 0);  // the band of about 43-60 deg
}

// The shipped library (data/strategies/library.json), whatever it holds: each strategy's own
// object passes its region stage with ground beta 1 (the spec's check: an example contact on the
// example object itself has beta >= 1), and its trajectory ends when the landing face lands.
// A strategy performed on a leaning object (tumble angle not 90 deg) wins its own object against
// every box strategy: each of those refuses it by the ground role or passes with a smaller region
// margin (the ranking) and a smaller ground beta. (Leaning in 9 deg, all four refuse it.)
TEST(ShippedLibrary, EachStrategyServesItsOwnObjectAndLeaningOnesWinTheirs) {
  const auto& s = test::shipped();
  const Library lib = read_library({EXEMPLAR_DATA "/strategies/library.json"});
  ASSERT_GE(lib.strategies.size(), 4u);
  int leaning = 0;
  for (const Strategy& st : lib.strategies) {
    SCOPED_TRACE(st.name);
    const Object& own = st.demo.object.shape;
    EXPECT_NEAR(st.demo.theta.back(), own.tumble_angle, 1e-9);
    Target t;
    t.object = st.demo.object;
    t.mu_hand = st.demo.mu_hand;
    Plan plan;
    ASSERT_NO_THROW(plan_stage::regions({st.demo, t, s.robot, s.scene}, PlanOptions{}, plan));
    ASSERT_TRUE(plan.regions.ground_beta.has_value());
    EXPECT_GE(*plan.regions.ground_beta, 1 - 1e-9);
    if (std::abs(own.tumble_angle - M_PI / 2) < 1e-9) continue;
    ++leaning;
    const double margin = region_margin(plan.problem.target, plan.regions);
    for (const Strategy& box : lib.strategies) {
      if (std::abs(box.demo.object.shape.tumble_angle - M_PI / 2) > 1e-9) continue;
      Plan other;
      try {
        plan_stage::regions({box.demo, t, s.robot, s.scene}, PlanOptions{}, other);
        EXPECT_LT(region_margin(other.problem.target, other.regions), margin) << box.name;
        EXPECT_LT(*other.regions.ground_beta, *plan.regions.ground_beta) << box.name;
      } catch (const PlanError& e) {
        EXPECT_TRUE(e.check() == "ground role" || e.check() == "empty region") << box.name << ": " << e.what();
      }
    }
  }
  EXPECT_GE(leaning, 2);  // one leaning in, one out
}

}  // namespace
}  // namespace exemplar
