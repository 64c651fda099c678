// exemplar-plan coverage: the coverage map of a strategy library (angle x
// mu_hand grid; per strategy the region stage's verdict and margin, for the
// library the winner and its lead), optionally plotted by exemplar.plots.coverage.
#include "cli_util.hpp"
#include "commands.hpp"
#include "exemplar/planner/coverage.hpp"

#include <unistd.h>

#include <chrono>
#include <ctime>
#include <cstdio>
#include <memory>

namespace exemplar::cli {

namespace {

struct CoverageArgs {
  std::vector<std::string> library;
  std::vector<double> angles{20.0, 80.0, 40.0}, mus{0.2, 1.0, 20.0};
  double half_diagonal_m = 0;  // 0: the library's reference size
  double beta = 0.5;
  std::string select = "nearest";
  std::string out, plot;
  std::string robot = EXEMPLAR_DATA "/robot/humanoid.urdf";
  std::string scene = EXEMPLAR_DATA "/scene.json";
};

int count_of(double v, const char* flag) {
  if (!(v >= 1 && v <= 10000 && v == static_cast<int>(v)))
    throw InputError(flag, "N (the third value) must be a whole number of cells, 1..10000");
  return static_cast<int>(v);
}

int run_coverage(const CoverageArgs& a) {
  const Library library = read_library(a.library);
  const RobotModel robot = RobotModel::load(a.robot);
  const Scene scene = Scene::load(a.scene);
  CoverageGrid g;
  g.angle_from_deg = a.angles[0];
  g.angle_to_deg = a.angles[1];
  g.angles = count_of(a.angles[2], "--angles-deg");
  if (!(g.angle_from_deg > 0 && g.angle_to_deg < 90 && g.angle_from_deg <= g.angle_to_deg))
    throw InputError("--angles-deg", "need 0 < FROM <= TO < 90 (pivot-to-COM angles of a box, deg)");
  g.mu_from = a.mus[0];
  g.mu_to = a.mus[1];
  g.mus = count_of(a.mus[2], "--mu");
  if (!(g.mu_from >= 0 && g.mu_from <= g.mu_to)) throw InputError("--mu", "need 0 <= FROM <= TO");
  g.half_diagonal_m = a.half_diagonal_m > 0 ? a.half_diagonal_m : library.reference_half_diagonal_m;
  g.beta = a.beta;
  g.select = a.select == "center" ? Select::Center : Select::Nearest;

  const size_t cells = static_cast<size_t>(g.angles) * static_cast<size_t>(g.mus);
  std::fprintf(stderr, "coverage of %s: %zu strategies, %d angles (%g..%g deg) x %d mu_hand (%g..%g), box half-diagonal %.3f m, beta %g\n",
               library.source.c_str(), library.strategies.size(), g.angles, g.angle_from_deg, g.angle_to_deg, g.mus,
               g.mu_from, g.mu_to, g.half_diagonal_m, g.beta);
  const bool tty = isatty(STDERR_FILENO);
  const auto t0 = std::chrono::steady_clock::now();
  const std::clock_t c0 = std::clock();
  const CoverageMap map = coverage_map(library, g, robot, scene, [tty](int k, int n) {
    if (tty) std::fprintf(stderr, "\rcoverage: mu_hand row %d/%d%s", k, n, k == n ? "\n" : "");
    else if (k == n || k % std::max(1, n / 4) == 0) std::fprintf(stderr, "coverage: mu_hand row %d/%d\n", k, n);
  });
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  const double cpu = static_cast<double>(std::clock() - c0) / CLOCKS_PER_SEC;
  const Json doc = coverage_json(map, library.source);
  write_json(doc, a.out);
  for (const Json& st : doc["strategies"])
    std::fprintf(stderr, "  strategy %s: feasible in %zu of %zu cells\n", st["name"].get<std::string>().c_str(),
                 st["feasible_cells"].get<size_t>(), cells);
  std::fprintf(stderr, "  library: %zu of %zu cells covered; %zu region computations in %.3f s (%.3f s CPU)\n",
               doc["library_map"]["covered_cells"].get<size_t>(), cells, cells * library.strategies.size(), s, cpu);
  if (!a.plot.empty()) {
    std::string path = a.out;
    const bool temp = path.empty() || path == "-";
    if (temp) {
      path = temp_path(".json");
      write_json(doc, path);
    }
    try {
      run_python_module("exemplar.plots.coverage", {path, a.plot});
    } catch (...) {
      if (temp) std::remove(path.c_str());
      throw;
    }
    if (temp) std::remove(path.c_str());
    std::fprintf(stderr, "plot: %s\n", a.plot.c_str());
  }
  return 0;
}

}  // namespace

Runner add_coverage_command(CLI::App& app) {
  auto a = std::make_shared<CoverageArgs>();
  CLI::App* cmd = app.add_subcommand("coverage", "Coverage map of a strategy library: which boxes (pivot-to-COM angle x mu_hand) each strategy serves, and which wins");
  cmd->add_option("LIBRARY", a->library,
                  "A strategy library (library.json or its folder, docs/strategy-library.md), a demonstration, or several demonstration files")
      ->required()->type_name("PATH");
  cmd->add_option("-o,--output", a->out, "Write the coverage JSON here (default: stdout)");
  cmd->add_option("--plot", a->plot, "Draw the map into this PNG (one panel per strategy and the library's)");
  cmd->add_option("--angles-deg", a->angles, "FROM TO N: N pivot-to-COM angles from FROM to TO deg")
      ->expected(3)->capture_default_str();
  cmd->add_option("--mu", a->mus, "FROM TO N: N hand friction coefficients (dimensionless) from FROM to TO")
      ->expected(3)->capture_default_str();
  cmd->add_option("--half-diagonal-m", a->half_diagonal_m,
                  "Half-diagonal of each cell's box, m (default: the library's reference_half_diagonal_m, 0.27)")
      ->check(CLI::Range(1e-3, 10.0));
  cmd->add_option("--beta", a->beta, "Region quality parameter in (0, 1]")->check(CLI::Range(1e-6, 1.0))->capture_default_str();
  cmd->add_option("--select", a->select, "Contact choice: nearest or center")->check(CLI::IsMember({"nearest", "center"}));
  cmd->add_option("--robot", a->robot, "Robot URDF")->capture_default_str();
  cmd->add_option("--scene", a->scene, "Scene JSON")->capture_default_str();
  return [cmd, a]() { return *cmd ? run_coverage(*a) : -1; };
}

}  // namespace exemplar::cli
