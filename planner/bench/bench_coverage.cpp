// make bench: the coverage map of the whole strategy library (40 angles x 20
// mu_hand, every strategy; one thread, so one core), against one region-stage
// computation timed in the same run. Goal: the map in under 2 s.
//   exemplar-bench-coverage [LIBRARY]   (default data/strategies/, or, while
//   that folder is absent, the shipped demonstration under 4 names)
#include "exemplar/planner/coverage.hpp"

#include <time.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <vector>

using namespace exemplar;
using Clock = std::chrono::steady_clock;

// CPU time of this thread (s): what one core spends, whatever else shares the machine.
double thread_cpu_s() {
  timespec ts{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int main(int argc, char** argv) {
  Library lib;
  std::string what;
  if (argc > 1) {
    lib = read_library({argv[1]});
    what = argv[1];
  } else if (std::filesystem::exists(EXEMPLAR_DATA "/strategies")) {
    lib = read_library({EXEMPLAR_DATA "/strategies"});
    what = "data/strategies";
  } else {
    const Library one = read_library({EXEMPLAR_DATA "/demonstration.json"});
    for (int k = 0; k < 4; ++k) {
      Strategy s = one.strategies[0];
      s.name += "-" + std::to_string(k);
      lib.strategies.push_back(s);
    }
    what = "data/demonstration.json x 4 (data/strategies/ is absent)";
  }
  const RobotModel robot = RobotModel::load(EXEMPLAR_DATA "/robot/humanoid.urdf");
  const Scene scene = Scene::load(EXEMPLAR_DATA "/scene.json");
  CoverageGrid grid;  // 40 x 20, as `exemplar-plan coverage` by default
  grid.half_diagonal_m = lib.reference_half_diagonal_m;

  // One region-stage computation: every strategy at a mid cell, many times.
  PlanOptions options;
  options.beta = grid.beta;
  const Target mid = coverage_target(grid, 50.0, 0.6);
  std::vector<double> single;
  for (int k = 0; k < 300; ++k)
    for (const Strategy& s : lib.strategies) {
      const double a = thread_cpu_s();
      volatile bool f = coverage_cell(s.demo, mid, robot, scene, options).feasible;
      (void)f;
      single.push_back((thread_cpu_s() - a) * 1e6);
    }
  std::sort(single.begin(), single.end());
  const double single_us = single[single.size() / 2];

  std::vector<double> maps, walls;
  size_t covered = 0;
  for (int rep = 0; rep < 3; ++rep) {
    const auto a = Clock::now();
    const double c = thread_cpu_s();
    const CoverageMap map = coverage_map(lib, grid, robot, scene);
    maps.push_back(thread_cpu_s() - c);
    walls.push_back(std::chrono::duration<double>(Clock::now() - a).count());
    covered = 0;
    for (const auto& row : map.winner)
      for (int w : row) covered += w >= 0;
  }
  std::sort(maps.begin(), maps.end());
  std::sort(walls.begin(), walls.end());
  const double map_s = maps[1];
  const size_t cells = static_cast<size_t>(grid.angles * grid.mus);
  const size_t computations = cells * lib.strategies.size();
  std::printf("coverage map of %s: %zu strategies x %d x %d cells (%zu region computations), one thread\n",
              what.c_str(), lib.strategies.size(), grid.angles, grid.mus, computations);
  std::printf("  map: median of 3 %.3f s CPU time of the thread (%.3f s wall; %zu of %zu cells covered); "
              "one region computation: median %.1f us CPU\n", map_s, walls[1], covered, cells, single_us);
  std::printf("  ratio map / (%zu x one region computation): %.2f\n", computations, map_s * 1e6 / (single_us * computations));
  std::printf("goal: map < 2 s (CPU time of one core): %s\n", map_s < 2.0 ? "met" : "NOT met");
  return 0;
}
