// Coverage maps of a strategy library (docs/strategy-library.md): on a grid of
// pivot-to-COM angle x mu_hand, a box of the library's reference half-diagonal
// at each cell, and for every strategy the verdict of `plan`'s region stage
// (plan_stage::regions itself) and its region margin; for the library, the
// winner (ranked as strategy_choice.hpp ranks) and its lead over the runner-up.
#pragma once

#include "exemplar/planner/library.hpp"
#include "exemplar/planner/plan_pipeline.hpp"

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace exemplar {

struct CoverageGrid {
  double angle_from_deg = 20, angle_to_deg = 80;
  int angles = 40;
  double mu_from = 0.2, mu_to = 1.0;
  int mus = 20;
  double half_diagonal_m = 0.27;
  double beta = 0.5;
  Select select = Select::Nearest;
  double mass_kg = 5.0, depth_m = 0.30;  // of the cell's box (the region stage does not use them)
};

double grid_value(double from, double to, int n, int k);

// One strategy at one cell.
struct CoverageCell {
  bool feasible = false;
  std::optional<double> margin_m, ground_beta;
  std::string check;  // refused: "ground role", "empty region" or "input"
};

struct CoverageMap {
  CoverageGrid grid;
  std::vector<double> angles_deg, mu_hand;
  std::vector<std::string> names, demonstrations;
  std::vector<std::vector<std::vector<CoverageCell>>> cells;  // [strategy][mu][angle]
  std::vector<std::vector<int>> winner;                       // [mu][angle], -1: no strategy
  std::vector<std::vector<std::optional<double>>> lead_m;     // winner's margin minus the runner-up's (or 0)
};

// The target of one cell: a box whose pivot-to-COM angle is `angle_deg`, of
// the grid's half-diagonal, hand friction `mu_hand`.
Target coverage_target(const CoverageGrid& grid, double angle_deg, double mu_hand);

// The region stage of `demo` on `target`, as `plan` runs it.
CoverageCell coverage_cell(const Demonstration& demo, const Target& target, const RobotModel& robot,
                           const Scene& scene, const PlanOptions& options);

// `progress(done, total)` after each row of mu_hand.
CoverageMap coverage_map(const Library& library, const CoverageGrid& grid, const RobotModel& robot,
                         const Scene& scene, const std::function<void(int, int)>& progress = {});

// The map as JSON (shape in docs/strategy-library.md).
Json coverage_json(const CoverageMap& map, const std::string& library_source);

}  // namespace exemplar
