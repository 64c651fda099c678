// make bench: the full `plan` of the shipped demonstration onto a new box, inside
// the process; median time of each stage over repetitions (goal: under 100 ms in all).
#include "exemplar/planner/plan_pipeline.hpp"

#include <algorithm>
#include <cstdio>
#include <map>
#include <vector>

using namespace exemplar;

int main() {
  const Demonstration demo = parse_demonstration(read_json_file(EXEMPLAR_DATA "/demonstration.json"));
  const Target target = parse_target(read_json_file(EXEMPLAR_DATA "/targets/box-30x52.json"));
  const RobotModel robot = RobotModel::load(EXEMPLAR_DATA "/robot/humanoid.urdf");
  const Scene scene = Scene::load(EXEMPLAR_DATA "/scene.json");

  const int reps = 15;
  std::map<std::string, std::vector<double>> stages;
  std::vector<std::string> order;
  std::vector<double> totals;
  size_t bytes = 0;
  for (int k = 0; k < reps; ++k) {
    const Plan plan = make_plan(demo, target, robot, scene);
    double total = 0;
    for (const auto& [name, ms] : plan.stage_ms) {
      if (k == 0) order.push_back(name);
      stages[name].push_back(ms);
      total += ms;
    }
    totals.push_back(total);
    bytes = plan.bytes.size();
  }
  auto median = [](std::vector<double> v) {
    std::sort(v.begin(), v.end());
    return v[v.size() / 2];
  };
  std::printf("plan: demonstration (0.32 x 0.44 m) -> box 0.30 x 0.52 m, %d reps, table %zu bytes\n", reps, bytes);
  for (const std::string& name : order) std::printf("  %-10s median %7.2f ms\n", name.c_str(), median(stages[name]));
  const double total = median(totals);
  std::printf("  %-10s median %7.2f ms (goal < 100 ms: %s)\n", "total", total, total < 100 ? "met" : "NOT met");
  return 0;
}
