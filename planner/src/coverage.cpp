// Coverage maps (coverage.hpp): plan_stage::regions over a grid of boxes, per
// strategy, and the library's winner per cell by the strategy choice's ranking.
#include "exemplar/planner/coverage.hpp"

#include "exemplar/planner/problem_json.hpp"
#include "exemplar/planner/strategy_choice.hpp"
#include "exemplar/planner/sweep.hpp"

#include <cmath>

namespace exemplar {

double grid_value(double from, double to, int n, int k) { return n <= 1 ? from : from + (to - from) * k / (n - 1); }

Target coverage_target(const CoverageGrid& grid, double angle_deg, double mu_hand) {
  Target t;
  t.object.shape = box_with_angle(grid.half_diagonal_m, angle_deg * M_PI / 180.0);
  t.object.mass = grid.mass_kg;
  t.object.depth = grid.depth_m;
  t.mu_hand = mu_hand;
  return t;
}

CoverageCell coverage_cell(const Demonstration& demo, const Target& target, const RobotModel& robot,
                           const Scene& scene, const PlanOptions& options) {
  CoverageCell cell;
  const PlanInputs in{demo, target, robot, scene};
  Plan plan;
  try {
    plan_stage::regions(in, options, plan);
    cell.feasible = true;
    cell.margin_m = region_margin(plan.problem.target, plan.regions);
  } catch (const PlanError& e) {
    cell.check = e.check();
  } catch (const InputError&) {
    cell.check = "input";  // e.g. an example grasp that cannot resist the task at this mu_hand
  }
  cell.ground_beta = plan.regions.ground_beta;
  return cell;
}

CoverageMap coverage_map(const Library& library, const CoverageGrid& grid, const RobotModel& robot,
                         const Scene& scene, const std::function<void(int, int)>& progress) {
  CoverageMap map;
  map.grid = grid;
  for (int k = 0; k < grid.angles; ++k) map.angles_deg.push_back(grid_value(grid.angle_from_deg, grid.angle_to_deg, grid.angles, k));
  for (int k = 0; k < grid.mus; ++k) map.mu_hand.push_back(grid_value(grid.mu_from, grid.mu_to, grid.mus, k));
  PlanOptions options;
  options.beta = grid.beta;
  options.select = grid.select;
  const size_t ns = library.strategies.size();
  map.cells.assign(ns, std::vector<std::vector<CoverageCell>>(map.mu_hand.size(), std::vector<CoverageCell>(map.angles_deg.size())));
  map.winner.assign(map.mu_hand.size(), std::vector<int>(map.angles_deg.size(), -1));
  map.lead_m.assign(map.mu_hand.size(), std::vector<std::optional<double>>(map.angles_deg.size()));
  for (const Strategy& s : library.strategies) {
    map.names.push_back(s.name);
    map.demonstrations.push_back(s.demonstration);
  }
  for (size_t m = 0; m < map.mu_hand.size(); ++m) {
    for (size_t a = 0; a < map.angles_deg.size(); ++a) {
      const Target target = coverage_target(grid, map.angles_deg[a], map.mu_hand[m]);
      std::vector<StrategyOutcome> ranked(ns);
      int best = -1, next = -1;
      for (size_t s = 0; s < ns; ++s) {
        const CoverageCell c = coverage_cell(library.strategies[s].demo, target, robot, scene, options);
        map.cells[s][m][a] = c;
        StrategyOutcome& o = ranked[s];
        o.feasible = c.feasible;
        o.margin_m = c.margin_m;
        o.ground_beta = c.ground_beta;
        if (!c.feasible) continue;
        const int k = static_cast<int>(s);
        if (best < 0 || ranks_before(o, ranked[static_cast<size_t>(best)])) {
          next = best;
          best = k;
        } else if (next < 0 || ranks_before(o, ranked[static_cast<size_t>(next)])) {
          next = k;
        }
      }
      map.winner[m][a] = best;
      if (best >= 0)
        map.lead_m[m][a] = *ranked[static_cast<size_t>(best)].margin_m -
                           (next >= 0 ? *ranked[static_cast<size_t>(next)].margin_m : 0.0);
    }
    if (progress) progress(static_cast<int>(m) + 1, static_cast<int>(map.mu_hand.size()));
  }
  return map;
}

namespace {

Json opt_number(const std::optional<double>& v) { return v ? Json(*v) : Json(nullptr); }

}  // namespace

Json coverage_json(const CoverageMap& map, const std::string& library_source) {
  const CoverageGrid& g = map.grid;
  Json strategies = Json::array();
  for (size_t s = 0; s < map.names.size(); ++s) {
    Json feasible = Json::array(), margin = Json::array(), ground = Json::array(), check = Json::array();
    size_t count = 0;
    for (const std::vector<CoverageCell>& row : map.cells[s]) {
      Json f = Json::array(), mg = Json::array(), gb = Json::array(), ck = Json::array();
      for (const CoverageCell& c : row) {
        f.push_back(c.feasible);
        mg.push_back(opt_number(c.margin_m));
        gb.push_back(beta_json(c.ground_beta));
        ck.push_back(c.feasible ? Json(nullptr) : Json(c.check));
        count += c.feasible;
      }
      feasible.push_back(f);
      margin.push_back(mg);
      ground.push_back(gb);
      check.push_back(ck);
    }
    strategies.push_back({{"name", map.names[s]}, {"demonstration", map.demonstrations[s]},
                          {"feasible_cells", count}, {"feasible", feasible}, {"margin_m", margin},
                          {"ground_beta", ground}, {"check", check}});
  }
  Json winner = Json::array(), lead = Json::array();
  size_t covered = 0;
  for (size_t m = 0; m < map.winner.size(); ++m) {
    Json w = Json::array(), l = Json::array();
    for (size_t a = 0; a < map.winner[m].size(); ++a) {
      const int k = map.winner[m][a];
      w.push_back(k >= 0 ? Json(map.names[static_cast<size_t>(k)]) : Json(nullptr));
      l.push_back(opt_number(map.lead_m[m][a]));
      covered += k >= 0;
    }
    winner.push_back(w);
    lead.push_back(l);
  }
  return {{"format", "exemplar-coverage"},
          {"version", 1},
          {"library", library_source},
          {"beta", g.beta},
          {"half_diagonal_m", g.half_diagonal_m},
          {"select", g.select == Select::Center ? "center" : "nearest"},
          {"angles_deg", map.angles_deg},
          {"mu_hand", map.mu_hand},
          {"strategies", strategies},
          {"library_map", {{"covered_cells", covered},
                           {"cells", map.angles_deg.size() * map.mu_hand.size()},
                           {"winner", winner},
                           {"lead_m", lead}}}};
}

}  // namespace exemplar
