// exemplar-plan: the planner's command line. Subcommands:
//   regions  independent contact regions on the target (Eqs 1-12), optional plot
//   beta     beta of every hand contact at given target points
//   sweep    Fig 8 left / Fig 9 style parameter sweeps
//   plan     demonstration (or a strategy library) + target -> plan table (cmd_plan.cpp)
//   inspect  a plan table's header, checks and samples (cmd_plan.cpp)
//   coverage a strategy library's coverage map (cmd_coverage.cpp)
// Bad input: exit 2 and one line on stderr naming the field.
#include "cli_util.hpp"
#include "commands.hpp"
#include "exemplar/planner/plan_pipeline.hpp"
#include "exemplar/planner/problem_json.hpp"
#include "exemplar/planner/regions.hpp"
#include "exemplar/planner/sweep.hpp"

#include <CLI/CLI.hpp>

#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <iostream>
#include <map>

using namespace exemplar;

namespace {

constexpr int kExitBadInput = 2;

Problem load_problem(const std::string& path) {
  std::vector<std::string> warnings;
  Problem pb = parse_problem(read_json_file(path), &warnings);
  for (const std::string& w : warnings) std::cerr << "exemplar-plan: warning: " << w << "\n";
  return pb;
}

void summarize(const Problem& pb, const RegionResult& r) {
  std::fprintf(stderr, "feasible: %s", r.feasible ? "yes" : "no");
  for (const ExampleGrasp& g : r.grasps) std::fprintf(stderr, "  F_max(%s) = %.4f", g.name.c_str(), g.fmax);
  if (r.ground_beta) std::fprintf(stderr, "  ground beta = %.4f (need %.3g)", *r.ground_beta, pb.beta);
  std::fprintf(stderr, "\n");
  for (const ContactRegion& c : r.contacts) {
    std::fprintf(stderr, "  %-10s", c.name.c_str());
    if (c.intervals.empty()) std::fprintf(stderr, " region empty");
    for (const Interval& iv : c.intervals) std::fprintf(stderr, " edge %d [%.4f, %.4f]", iv.edge, iv.u0, iv.u1);
    if (c.chosen)
      std::fprintf(stderr, "  -> edge %d u=%.4f (%.4f, %.4f)", c.chosen->edge, c.chosen->u, c.chosen->point.x(),
                   c.chosen->point.y());
    std::fprintf(stderr, "\n");
  }
}

void plot(const char* module, const Json& doc, const std::string& json_path, const std::string& png) {
  std::string path = json_path;
  const bool temp = path.empty() || path == "-";
  if (temp) {
    path = cli::temp_path(".json");
    cli::write_json(doc, path);
  }
  try {
    cli::run_python_module(module, {path, png});
  } catch (...) {
    if (temp) std::remove(path.c_str());
    throw;
  }
  if (temp) std::remove(path.c_str());
  std::fprintf(stderr, "plot: %s\n", png.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"exemplar-plan: adapt one demonstrated tumbling task to a new object (Pollard & Hodgins)."};
  app.require_subcommand(1);

  std::string problem_path, points_path, out_path, plot_path;
  std::string select_name = "nearest";
  const std::map<std::string, Select> selects{{"nearest", Select::Nearest}, {"center", Select::Center}};

  CLI::App* regions = app.add_subcommand("regions", "Independent contact regions on the target (Eqs 1-12)");
  regions->add_option("PROBLEM", problem_path, "Problem JSON (planner/README.md)")->required();
  regions->add_option("-o,--output", out_path, "Write the regions JSON here (default: stdout)");
  regions->add_option("--plot", plot_path, "Draw example, wrench space (Fig 7 middle) and regions into this PNG");
  regions->add_option("--select", select_name, "Contact choice: nearest (to the scaled example) or center")
      ->check(CLI::IsMember({"nearest", "center"}));

  CLI::App* beta = app.add_subcommand("beta", "beta of every hand contact at points on the target");
  beta->add_option("PROBLEM", problem_path, "Problem JSON")->required();
  beta->add_option("POINTS", points_path, "JSON list of {\"edge\": i, \"u\": u}")->required();
  beta->add_option("-o,--output", out_path, "Write the beta JSON here (default: stdout)");

  std::string vary = "aspect";
  double from = NAN, to = NAN;
  int steps = 0;
  CLI::App* sweep = app.add_subcommand("sweep", "Region length and feasibility over one parameter (Figs 8, 9)");
  sweep->add_option("PROBLEM", problem_path, "Problem JSON")->required();
  sweep->add_option("--vary", vary, "aspect: pivot-to-COM angle of a box (deg); mu: mu_hand; beta: 1/beta")
      ->check(CLI::IsMember({"aspect", "mu", "beta"}));
  sweep->add_option("--from", from, "First value, in the unit of the --vary parameter: deg, or dimensionless for mu and beta (default per --vary)");
  sweep->add_option("--to", to, "Last value, in the unit of --from");
  sweep->add_option("--steps", steps, "Number of values (a count)")->check(CLI::Range(1, 100000));
  sweep->add_option("-o,--output", out_path, "Write the sweep JSON here (default: stdout)");
  sweep->add_option("--plot", plot_path, "Draw the sweep into this PNG");
  sweep->add_option("--select", select_name, "Contact choice: nearest or center")
      ->check(CLI::IsMember({"nearest", "center"}));

  const cli::Runner plan_cmd = cli::add_plan_command(app);
  const cli::Runner inspect_cmd = cli::add_inspect_command(app);
  const cli::Runner coverage_cmd = cli::add_coverage_command(app);

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "exemplar-plan: error: " << e.what() << " (see --help)\n";
    return kExitBadInput;
  }
  const Select select = selects.at(select_name);

  try {
    for (const cli::Runner& run : {plan_cmd, inspect_cmd, coverage_cmd})
      if (const int rc = run(); rc >= 0) return rc;
    const Problem pb = load_problem(problem_path);
    if (*regions) {
      const RegionPlanner planner(pb);
      const RegionResult r = planner.regions(select);
      const Json doc = regions_json(pb, r, select);
      cli::write_json(doc, out_path);
      summarize(pb, r);
      if (!plot_path.empty()) plot("exemplar.plots.regions", doc, out_path, plot_path);
    } else if (*beta) {
      const std::vector<EdgePoint> pts = parse_points(read_json_file(points_path), pb.target);
      const RegionPlanner planner(pb);
      Json list = Json::array();
      for (const EdgePoint& p : pts) {
        Json b = Json::array();
        for (size_t i = 0; i < pb.contacts.size(); ++i) b.push_back(beta_json(planner.hand_beta(i, p.edge, p.u)));
        list.push_back({{"edge", p.edge}, {"u", p.u}, {"beta", b}});
      }
      Json names = Json::array();
      for (const ContactSpec& c : pb.contacts) names.push_back(c.name);
      cli::write_json({{"points", list}, {"contacts", names}, {"ground_beta", beta_json(planner.ground_beta())}},
                      out_path);
    } else if (*sweep) {
      const SweepVar var = vary == "aspect" ? SweepVar::Aspect : vary == "mu" ? SweepVar::Mu : SweepVar::InvBeta;
      SweepRange range = default_range(var);
      if (!std::isnan(from)) range.from = from;
      if (!std::isnan(to)) range.to = to;
      if (steps > 0) range.steps = steps;
      const bool tty = isatty(STDERR_FILENO);
      const Json doc = run_sweep(pb, var, range, select, [tty](int k, int n) {
        if (tty) std::fprintf(stderr, "\rsweep: %d/%d%s", k, n, k == n ? "\n" : "");
        else if (k == n || k % std::max(1, n / 4) == 0) std::fprintf(stderr, "sweep: %d/%d\n", k, n);
      });
      cli::write_json(doc, out_path);
      if (!plot_path.empty()) plot("exemplar.plots.sweep", doc, out_path, plot_path);
    }
  } catch (const InputError& e) {
    std::cerr << "exemplar-plan: error: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const PlanError& e) {
    std::cerr << "exemplar-plan: no plan: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const PlanFormatError& e) {
    std::cerr << "exemplar-plan: error: plan table: " << plan_reason_name(e.reason()) << ": " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "exemplar-plan: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
