// make bench: `regions` on the shipped example, timed inside the process, against
// a dense-sampling baseline (beta at 1000 points per edge, the paper's painting).
#include "exemplar/planner/problem_json.hpp"
#include "exemplar/planner/regions.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <vector>

using namespace exemplar;
using Clock = std::chrono::steady_clock;

template <class F>
std::vector<double> time_us(int reps, F&& f) {
  std::vector<double> t;
  t.reserve(static_cast<size_t>(reps));
  for (int k = 0; k < reps; ++k) {
    const auto a = Clock::now();
    f();
    t.push_back(std::chrono::duration<double, std::micro>(Clock::now() - a).count());
  }
  std::sort(t.begin(), t.end());
  return t;
}

double pct(const std::vector<double>& t, double p) { return t[static_cast<size_t>(p * static_cast<double>(t.size() - 1))]; }

int main() {
  const Problem pb = parse_problem(read_json_file(EXEMPLAR_DATA "/example_problem.json"));
  volatile size_t sink = 0;

  // Exact: hulls, rho, d', F_max and every interval from scratch each repetition.
  const auto exact = time_us(2000, [&] {
    const RegionPlanner planner(pb);
    sink = sink + planner.regions().contacts.size();
  });

  // Baseline: same hulls, then beta of every contact at 1000 points per edge.
  const auto dense = time_us(50, [&] {
    const RegionPlanner planner(pb);
    size_t inside = 0;
    for (size_t i = 0; i < pb.contacts.size(); ++i)
      for (int e = 0; e < static_cast<int>(pb.target.edge_count()); ++e)
        for (int k = 0; k < 1000; ++k)
          inside += planner.hand_beta(i, e, (k + 0.5) / 1000.0) >= pb.beta;
    sink = sink + inside;
  });

  std::printf("regions (exact intervals), shipped example, %zu reps: median %.1f us, p90 %.1f us, max %.1f us\n",
              exact.size(), pct(exact, 0.5), pct(exact, 0.9), exact.back());
  std::printf("dense sampling baseline (1000 points/edge), %zu reps: median %.1f us\n", dense.size(), pct(dense, 0.5));
  std::printf("ratio baseline/exact (medians): %.1fx\n", pct(dense, 0.5) / pct(exact, 0.5));
  std::printf("goal: exact median <= 250 us: %s\n", pct(exact, 0.5) <= 250 ? "met" : "NOT met");
  return 0;
}
