// parse_sim_options: the flags of exemplar-sim and their defaults.
#include "sim_options.hpp"

#include <CLI/CLI.hpp>
#include <cmath>

#include <cstdlib>
#include <stdexcept>
#include <iostream>

namespace exemplar::sim {

SimOptions parse_sim_options(int argc, char** argv) {
  SimOptions o;
  o.paths.robot = EXEMPLAR_DATA "/robot/humanoid.urdf";
  o.paths.scene = EXEMPLAR_DATA "/scene.json";
  o.paths.target = EXEMPLAR_DATA "/targets/box-30x52.json";
  std::string stepper = "full";
  CLI::App app{
      "exemplar-sim: the ODE humanoid that stands in for the robot. Publishes joint_state_t, box_state_t\n"
      "(vision), sim_truth_t and sim_status_t, takes joint_command_t torques (channels: lcmtypes/README.md).\n"
      "It holds at step 0 until the first command (joint state 0 again every 50 ms), goes limp with a\n"
      "message if commands stop for 100 ms, and resumes when they return. With --transport can it plays\n"
      "the 17 joint drives and the vision node on SocketCAN instead (can/README.md; truth and status stay\n"
      "on LCM). See sim/README.md.",
      "exemplar-sim"};
  app.add_flag("--lockstep", o.loop.lockstep,
               "one physics step per joint_command_t answering the step just published (deterministic, as fast as "
               "the firmware answers); default: real time, 1 kHz wall clock, latest command");
  app.add_flag("--clock-grants", o.loop.clock_grants,
               "lockstep: step only up to the simulated time the host grants on EXEMPLAR_SIM_CLOCK (sim_clock_t), "
               "holding there (sim_status_t STATE_HELD) until the next grant; starts held at step 0");
  app.add_option("--scenario", o.paths.scenario, "scenario JSON (box offset/yaw/tilt, frictions, mass, vision, encoders, push, seed)")
      ->check(CLI::ExistingFile);
  app.add_option("--target", o.paths.target, "target object file (data/targets/*.json): the box")->capture_default_str();
  app.add_option("--scene", o.paths.scene, "scene file: table height, pivot, tumble plane")->capture_default_str();
  app.add_option("--robot", o.paths.robot, "robot URDF (the planner's)")->capture_default_str();
  app.add_option("--plan", o.paths.plan, "plan table: start the robot at its q row 0 (default: the scene's home pose)")
      ->check(CLI::ExistingFile);
  app.add_option("--lcm-url", o.lcm_url, "LCM URL (default: LCM_DEFAULT_URL or udpm://239.255.76.67:7667?ttl=0)");
  app.add_option("--duration-s", o.loop.duration, "stop after this much simulated time, s (0: run until SIGINT/SIGTERM)")
      ->check(CLI::NonNegativeNumber)->capture_default_str();
  app.add_option("--log-truth", o.log_truth, "also write sim_truth_t to this LCM log file (python: lcm.EventLog)");
  app.add_option("--truth-every", o.truth_every, "publish (and log) sim_truth_t every N steps")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--stepper", stepper, "ODE stepper: full (dWorldStep) or quick (dWorldQuickStep)")
      ->check(CLI::IsMember({"full", "quick"}))->capture_default_str();
  app.add_option("--stop-joint-state-at-s", o.stop_joint_state_at,
                 "fault injection: from this simulated time (s) on, publish no joint_state_t (the encoder link is cut); "
                 "truth goes on")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--stop-vision-at-s", o.stop_vision_at,
                 "fault injection: from this simulated time (s) on, publish no box_state_t (the tracker is lost)")
      ->check(CLI::NonNegativeNumber);
  app.add_flag("--fifo", o.fifo,
               "real time: run at SCHED_FIFO priority 70 (below the firmware's 80) with mlockall, if permitted");
  app.add_option("--cpu", o.cpu,
                 "run every thread on this CPU (sched_setaffinity), e.g. the firmware's CPU in real time "
                 "(docs/realtime.md)")
      ->check(CLI::Range(0, 4095));
  app.add_flag("--brakes", o.loop.brakes,
               "start with every joint's holding brake on (the drives are off); the first TORQUE or SAFE command "
               "releases them, so a robot that waits in LIMP before it is armed does not sag");
  app.add_option("--transport", o.transport,
                 "lcm: joint_state_t/box_state_t out, joint_command_t in, over LCM; can: the joint drives (FEEDBACK, "
                 "HEARTBEAT, SERVO_<BUS> in) and the vision node (BOX_STATE) on SocketCAN, truth and status on LCM")
      ->check(CLI::IsMember({"lcm", "can"}))->capture_default_str();
  std::string can_if = "vcan0,vcan1,vcan2,vcan3,vcan4";
  app.add_option("--can-if", can_if, "--transport can: the five interfaces, in bus order (torso, r_shoulder, r_forearm, "
                                     "l_shoulder, l_forearm), comma-separated")->capture_default_str();
  std::vector<std::string> faults;
  app.add_option("--can-fault", faults,
                 "--transport can, repeatable; times in simulated s: drive_silent:NODE@T[+D] (drive NODE sends nothing "
                 "and drives nothing from T, for D s or for good), drive_error:NODE:BIT@T (latches error bit BIT: "
                 "heartbeat ERROR, FEEDBACK error, no torque until REQUEST CLEAR_ERRORS), bad_frames[:N]@T (on every "
                 "bus, for N steps from T: a FEEDBACK of 5 bytes and an unknown id node<<5|0x1F)");
  double grace_s = static_cast<double>(o.can.bus_grace_us) * 1e-6;
  app.add_option("--can-bus-grace-s", grace_s,
                 "--transport can --lockstep: when some but not all five SERVO frames of a step came, wait this long, s, "
                 "for the rest, then step without them (their drives hold their torque; 5 such steps trip their watchdog)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  double timeout_s = static_cast<double>(o.loop.command_timeout_us) * 1e-6;
  app.add_option("--command-timeout-s", timeout_s, "no joint command for this long, s: limp, with a message")
      ->check(CLI::PositiveNumber)->capture_default_str();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    std::exit(app.exit(e) == 0 ? 0 : 2);
  }
  o.loop.command_timeout_us = std::llround(timeout_s * 1e6);
  if (o.loop.clock_grants && !o.loop.lockstep) {
    std::cerr << "exemplar-sim: --clock-grants needs --lockstep (a real-time loop follows the wall clock)" << std::endl;
    std::exit(2);
  }
  o.can.lockstep = o.loop.lockstep;
  o.can.bus_grace_us = std::llround(grace_s * 1e6);
  o.can.interfaces.clear();
  std::string cur;
  for (char c : can_if + ",") {
    if (c != ',') { cur += c; continue; }
    if (!cur.empty()) o.can.interfaces.push_back(cur);
    cur.clear();
  }
  if (o.transport != "can" && (!faults.empty() || app.count("--can-if"))) {
    std::cerr << "exemplar-sim: --can-if and --can-fault need --transport can" << std::endl;
    std::exit(2);
  }
  try {
    for (const std::string& f : faults) o.can.faults.push_back(parse_can_fault(f));
  } catch (const std::invalid_argument& e) {
    std::cerr << "exemplar-sim: " << e.what() << std::endl;
    std::exit(2);
  }
  o.world.stepper = stepper == "quick" ? Stepper::Quick : Stepper::Full;
  return o;
}

}  // namespace exemplar::sim
