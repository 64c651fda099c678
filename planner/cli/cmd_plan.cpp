// exemplar-plan plan: demonstration (or a strategy library) + target -> plan
// table (+ report), and exemplar-plan inspect: a plan table's header, checks
// and samples. With a library every strategy is planned, one line each, and
// the best by region margin is written (docs/strategy-library.md).
#include "cli_util.hpp"
#include "commands.hpp"
#include "exemplar/planner/library.hpp"
#include "exemplar/planner/plan_pipeline.hpp"
#include "exemplar/planner/plan_report.hpp"
#include "exemplar/planner/problem_json.hpp"
#include "exemplar/planner/strategy_choice.hpp"

#include <sys/stat.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>

namespace exemplar::cli {

namespace {

struct PlanArgs {
  std::vector<std::string> inputs;  // DEMO... TARGET
  std::string out, report;
  std::string robot = EXEMPLAR_DATA "/robot/humanoid.urdf";
  std::string scene = EXEMPLAR_DATA "/scene.json";
  std::string select = "nearest";
  std::string start_posture;  // a plan table: its first row's joint angles
  bool plots = true;
  PlanOptions options;
};

void write_report(const std::string& dir, const Plan& plan, const Demonstration& demo, const Target& target,
                  const RobotModel& robot, const Scene& scene, Select select, bool plots, const Json& strategy) {
  mkdir(dir.c_str(), 0777);
  Json summary = plan_summary_json(plan, robot);
  summary.update(strategy);  // "strategy" and "strategies" (docs/strategy-library.md)
  write_json(summary, dir + "/summary.json");
  write_json(regions_json(plan.problem, plan.regions, select),
             dir + "/regions.json");
  write_json(plan_forces_json(plan, demo, target, scene.gravity), dir + "/forces.json");
  write_json(plan_joints_json(plan, robot), dir + "/joints.json");
  if (!plots) {
    std::fprintf(stderr, "report: %s/{summary,regions,forces,joints}.json (no plots)\n", dir.c_str());
    return;
  }
  run_python_module("exemplar.plots.regions", {dir + "/regions.json", dir + "/regions.png"});
  run_python_module("exemplar.plots.forces", {dir + "/forces.json", dir + "/fig3-forces.png"});
  run_python_module("exemplar.plots.joints", {dir + "/joints.json", dir + "/joints.png"});
  std::fprintf(stderr, "report: %s/{summary.json, regions.png, fig3-forces.png, joints.png}\n", dir.c_str());
}

// Parses a file; errors inside it name the file before the field.
template <class Parse>
auto parse_file(const std::string& path, Parse parse) {
  try {
    return parse(read_json_file(path));
  } catch (const InputError& e) {
    if (e.field() == path) throw;
    throw InputError(path + ": " + e.field(), e.message());
  }
}

Json outcome_json(const StrategyOutcome& o) {
  Json j = {{"name", o.name}, {"demonstration", o.demonstration}, {"feasible", o.feasible},
            {"margin_m", o.margin_m ? Json(*o.margin_m) : Json(nullptr)}, {"ground_beta", beta_json(o.ground_beta)},
            {"check", o.feasible ? Json(nullptr) : Json(o.check)}, {"reason", o.feasible ? Json(nullptr) : Json(o.reason)},
            {"ms", o.ms}};
  return j;
}

// The summary's "strategy" (the one planned) and "strategies" (every one tried).
Json strategy_json(const std::vector<StrategyOutcome>& outcomes, size_t best) {
  Json all = Json::array();
  for (const StrategyOutcome& o : outcomes) all.push_back(outcome_json(o));
  const StrategyOutcome& b = outcomes[best];
  return {{"strategy", {{"name", b.name}, {"demonstration", b.demonstration}, {"margin_m", b.margin_m.value_or(0.0)}}},
          {"strategies", all}};
}

// What `plan` prints and writes once a plan exists (the same for one demonstration and a library).
void finish_plan(const PlanArgs& a, const Plan& plan, const Demonstration& demo, const Target& target,
                 const RobotModel& robot, const Scene& scene, const PlanOptions& opt, const Json& strategy) {
  write_plan_file(a.out, plan.bytes);
  for (size_t c = 0; c < plan.regions.contacts.size(); ++c) {
    const ContactRegion& r = plan.regions.contacts[c];
    std::fprintf(stderr, "  contact %-8s %s hand, edge %d u=%.3f (%.3f, %.3f) m\n", r.name.c_str(),
                 plan.hand_of[c] == 0 ? "right" : "left", r.chosen->edge, r.chosen->u, r.chosen->point.x(),
                 r.chosen->point.y());
  }
  std::fprintf(stderr, "  Eq 13: psi %.4f phi %.4f; critical point at %.3f s (demo %.3f s)\n", plan.retiming.psi,
               plan.retiming.phi, plan.target.t_critical, plan.example.t_critical);
  if (plan.contact_shift_m != 0.0)
    std::fprintf(stderr, "  contacts shifted %.1f cm along the pivot axis because %s\n", plan.contact_shift_m * 100,
                 plan.contact_shift_reason.c_str());
  if (plan.time_scale != 1.0)
    std::fprintf(stderr, "  time scale %.3f: slowed to %.2f s because %s\n", plan.time_scale,
                 plan.retiming.duration * plan.time_scale, plan.time_scale_reason.c_str());
  size_t scaled = 0;
  for (double f : plan.target.preload_scale) scaled += f < 1.0;
  if (scaled) std::fprintf(stderr, "  preload scaled down at %zu samples: the object cannot take all of it\n", scaled);
  double total = 0;
  std::fprintf(stderr, "  stages:");
  for (const auto& [name, ms] : plan.stage_ms) {
    std::fprintf(stderr, " %s %.1f ms,", name.c_str(), ms);
    total += ms;
  }
  std::fprintf(stderr, " total %.1f ms\n", total);
  std::fprintf(stderr, "wrote %s: %zu samples at %.0f Hz, %zu channels, %zu bytes\n", a.out.c_str(),
               static_cast<size_t>(plan.table.samples.rows()), 1e6 / plan.table.period_us,
               plan.table.channels.size(), plan.bytes.size());
  if (!a.report.empty()) write_report(a.report, plan, demo, target, robot, scene, opt.select, a.plots, strategy);
}

// --start-posture: the joint angles of a plan table's first row, for this robot (identity and joint count).
Eigen::VectorXd start_posture(const std::string& path, const RobotModel& robot) {
  PlanTable t;
  try {
    t = decode_plan(read_plan_file(path), robot.identity(), robot.dof());
  } catch (const std::exception& e) {
    throw InputError("--start-posture " + path, e.what());
  }
  Eigen::VectorXd q = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(robot.dof()), std::nan(""));
  for (size_t c = 0; c < t.channels.size(); ++c)
    if (t.channels[c].kind == static_cast<uint16_t>(ChannelKind::Q) && t.channels[c].index < robot.dof())
      q[t.channels[c].index] = t.samples(0, static_cast<Eigen::Index>(c));
  if (!q.allFinite()) throw InputError("--start-posture " + path, "the table has no q channel for every joint");
  return q;
}

int run_plan(const PlanArgs& a) {
  const std::vector<std::string> demo_paths(a.inputs.begin(), a.inputs.end() - 1);
  const std::string& target_path = a.inputs.back();
  const Library library = read_library(demo_paths);
  const Target given_target = parse_file(target_path, parse_target);
  const RobotModel robot = RobotModel::load(a.robot);
  const Scene scene = Scene::load(a.scene);
  PlanOptions opt = a.options;
  opt.select = a.select == "center" ? Select::Center : Select::Nearest;
  if (!a.start_posture.empty()) opt.start_q = start_posture(a.start_posture, robot);

  if (library.single_demonstration) {
    // One demonstration: the output of the planner before libraries existed.
    const Strategy& s = library.strategies[0];
    const Target& target = given_target;
    std::fprintf(stderr, "planning %s -> %s on %s (%zu joints)\n", demo_paths[0].c_str(), target_path.c_str(),
                 robot.name().c_str(), robot.dof());
    const auto t0 = std::chrono::steady_clock::now();
    const Plan plan = make_plan(s.demo, target, robot, scene, opt);
    StrategyOutcome o;
    o.name = s.name;
    o.demonstration = s.demonstration;
    o.feasible = true;
    o.margin_m = region_margin(plan.problem.target, plan.regions);
    o.ground_beta = plan.regions.ground_beta;
    o.ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    finish_plan(a, plan, s.demo, target, robot, scene, opt, strategy_json({o}, 0));
    return 0;
  }

  std::fprintf(stderr, "planning %s (%zu strategies) -> %s on %s (%zu joints)\n", library.source.c_str(),
               library.strategies.size(), target_path.c_str(), robot.name().c_str(), robot.dof());
  Target target = given_target;
  if (!target.mu_hand) {
    target.mu_hand = library.target_mu_hand;
    std::fprintf(stderr, "  the target gives no mu_hand: every strategy plans with the library's %g\n", *target.mu_hand);
  }
  const StrategyChoice choice = choose_strategy(library, target, robot, scene, opt);
  for (const StrategyOutcome& o : choice.outcomes) std::fprintf(stderr, "  %s\n", outcome_line(o).c_str());
  if (choice.best < 0) {
    std::string why;
    for (const StrategyOutcome& o : choice.outcomes) why += (why.empty() ? "" : "; ") + o.name + ": " + o.check;
    throw PlanError("strategy", "none of the " + std::to_string(choice.outcomes.size()) +
                                    " strategies is feasible (" + why + ")");
  }
  const StrategyOutcome& best = choice.outcomes[static_cast<size_t>(choice.best)];
  if (choice.runner_up >= 0) {
    const StrategyOutcome& next = choice.outcomes[static_cast<size_t>(choice.runner_up)];
    const bool tie = best.margin_m.value_or(0.0) == next.margin_m.value_or(0.0);
    std::fprintf(stderr, "chose %s: region margin %.4f m (runner-up %s, %.4f m%s)\n", best.name.c_str(),
                 best.margin_m.value_or(0.0), next.name.c_str(), next.margin_m.value_or(0.0),
                 tie ? "; a tie, to the larger ground beta" : "");
  } else {
    std::fprintf(stderr, "chose %s: region margin %.4f m (the only feasible strategy)\n", best.name.c_str(),
                 best.margin_m.value_or(0.0));
  }
  const Strategy* s = nullptr;
  for (const Strategy& k : library.strategies)
    if (k.name == best.name) s = &k;
  finish_plan(a, *best.plan, s->demo, target, robot, scene, opt,
              strategy_json(choice.outcomes, static_cast<size_t>(choice.best)));
  return 0;
}

}  // namespace

Runner add_plan_command(CLI::App& app) {
  auto a = std::make_shared<PlanArgs>();
  CLI::App* cmd = app.add_subcommand("plan", "Adapt a demonstration (or the best strategy of a library) to a target: regions, Eq 13, forces, IK, plan table");
  cmd->add_option("DEMO... TARGET", a->inputs,
                  "A demonstration JSON (docs/demonstration-format.md), a strategy library (its library.json or "
                  "its folder, docs/strategy-library.md) or several demonstration files; then the target object JSON")
      ->required()->expected(2, -1)->type_name("PATH");
  cmd->add_option("-o,--output", a->out, "Plan table to write (docs/plan-format.md)")->required();
  cmd->add_option("--report", a->report, "Folder for summary.json and the plots (Fig 3, joints, regions)");
  cmd->add_flag("--no-plots{false}", a->plots, "With --report: the JSON documents only (the plots take ~3 s)");
  cmd->add_option("--robot", a->robot, "Robot URDF")->capture_default_str();
  cmd->add_option("--scene", a->scene, "Scene JSON")->capture_default_str();
  cmd->add_option("--rate-hz", a->options.rate_hz, "Table sample rate (Hz)")->check(CLI::Range(50.0, 1000.0))->capture_default_str();
  cmd->add_option("--mu-factor", a->options.mu_factor, "Conservative hand friction factor (dimensionless)")
      ->check(CLI::Range(0.0, 1.0))->capture_default_str();
  cmd->add_option("--beta", a->options.beta, "Region quality parameter in (0, 1]")->check(CLI::Range(1e-6, 1.0))->capture_default_str();
  cmd->add_option("--select", a->select, "Contact choice: nearest or center")->check(CLI::IsMember({"nearest", "center"}));
  cmd->add_option("--preload-n", a->options.preload_n, "Least normal force of every active hand, N")
      ->check(CLI::Range(0.0, 100.0))->capture_default_str();
  cmd->add_option("--preroll-s", a->options.preroll_s,
                  "s of the box at rest before the demonstrated motion, in which every hand lands on it from its "
                  "stand-off (python -m exemplar.run asks for 0.8)")
      ->check(CLI::Range(0.0, 5.0))->capture_default_str();
  cmd->add_option("--postroll-s", a->options.postroll_s,
                  "s of the box at rest where it landed after the demonstrated motion, in which the hands still on it "
                  "let go of holding it up")
      ->check(CLI::Range(0.0, 5.0))->capture_default_str();
  cmd->add_option("--start-posture", a->start_posture,
                  "A plan table whose first row is where the robot stands: the plan then starts there, its "
                  "pre-roll --start-blend-s longer, the joints brought from it to the plan's own first posture clear of the box "
                  "(python -m exemplar.run passes the simulator's first posture)")
      ->check(CLI::ExistingFile)->type_name("PLAN");
  cmd->add_option("--start-blend-s", a->options.start_blend_s, "With --start-posture: s the joints take to come from it to the plan's own first posture")
      ->check(CLI::Range(0.2, 5.0))->capture_default_str();
  cmd->add_option("--max-time-scale", a->options.max_time_scale,
                  "Largest uniform slow-down of a plan whose joints would exceed their velocity limits (dimensionless, >= 1)")
      ->check(CLI::Range(1.0, 10.0))->capture_default_str();
  cmd->add_option("--max-contact-shift-m", a->options.max_contact_shift_m,
                  "Where IK or a joint torque refuses, m the hands may move together along the pivot axis, across "
                  "the face, from where the demonstration put them (0: never)")
      ->check(CLI::Range(0.0, 0.5))->capture_default_str();
  cmd->add_option("--contact-shift-step-m", a->options.contact_shift_step_m,
                  "m between the shifts tried, nearest first, towards the robot first")
      ->check(CLI::Range(0.001, 0.5))->capture_default_str();
  cmd->add_flag("--arm-clearance,!--no-arm-clearance", a->options.arm_clearance,
                "IK keeps the arms 1 cm out of the box (default on)");
  cmd->add_flag("--quasistatic{false}", a->options.box_dynamics,
                "Forces only hold the box (Sec 3.4), without its inertia along the retimed motion");
  cmd->add_flag("--rolling-hands{false}", a->options.carry_hands,
                "IK leaves the active hands' orientation free (their spheres roll on the box)");
  cmd->add_option("--carry-weight", a->options.carry_weight,
                  "IK weight on an active hand turning with the box (rad^-2)")->check(CLI::Range(0.0, 1e4))->capture_default_str();
  return [cmd, a]() { return *cmd ? run_plan(*a) : -1; };
}

Runner add_inspect_command(CLI::App& app) {
  auto path = std::make_shared<std::string>();
  auto robot = std::make_shared<std::string>();
  auto csv = std::make_shared<bool>(false);
  CLI::App* cmd = app.add_subcommand("inspect", "Header, checks and samples of a plan table");
  cmd->add_option("PLAN", *path, "Plan table")->required();
  cmd->add_flag("--csv", *csv, "Dump every channel as CSV instead");
  cmd->add_option("--robot", *robot, "Also check the plan was made for this URDF (identity and joint count)");
  return [cmd, path, robot, csv]() {
    if (!*cmd) return -1;
    const std::vector<uint8_t> bytes = read_plan_file(*path);
    // --robot: the plan must be for this URDF (identity) and its joint count, as the firmware checks.
    uint32_t identity = 0;
    size_t joints = 0;
    if (!robot->empty()) {
      const RobotModel model = RobotModel::load(*robot);
      identity = model.identity();
      joints = model.dof();
    }
    std::cout << inspect_plan(bytes, *csv, identity, joints);
    return check_plan(bytes, identity, joints).ok() ? 0 : 2;
  };
}

}  // namespace exemplar::cli
