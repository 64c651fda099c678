// The simulator's main loop, in one of two modes.
//
// Lockstep (--lockstep): the state of step k is published; the loop waits for
// the joint_command_t whose step is k, applies its torques for one physics
// step and publishes step k + 1. No wall clock enters the physics, so a run is
// repeatable bit for bit and as fast as the two processes allow.
// Real time: one physics step per millisecond of wall clock, with the latest
// command received (whatever step it answers).
//
// In both modes the simulation holds at step 0 until the first command comes,
// republishing the truth and joint state of step 0 every 50 ms, so the start
// order of simulator and firmware does not matter (state WAITING, said on
// stderr at once and every 5 s). After that, if no command (for the
// current step, in lockstep) has arrived for 100 ms, it says so on stderr and
// in sim_status_t (state LIMP), applies zero torque and steps in real time at
// 1 kHz until a command answers the step it has just published (lockstep) or
// any command arrives (real time); then RUNNING again. sim_status_t goes out
// at every change of state and once a second.
#pragma once

#include "sim_world.hpp"
#include "state_publisher.hpp"
#include "transport.hpp"

#include <atomic>
#include <cstdint>
#include <ostream>
#include <string>

namespace exemplar::sim {

struct LoopOptions {
  bool lockstep = false;
  double duration = 0;                  // s of simulated time; 0: until stopped
  int64_t republish_us = 50000;         // joint state 0 again while waiting for the first command
  int64_t command_timeout_us = 100000;  // no command this long: limp
  int64_t status_period_us = 1000000;
  bool brakes = false;                  // hold every joint until the first TORQUE/SAFE command, then release
  bool clock_grants = false;            // lockstep: step only up to the host's latest sim_clock_t grant
};

struct LoopStats {
  int64_t steps = 0;             // physics steps taken
  int64_t commanded_steps = 0;   // of which under a command
  int64_t limp_episodes = 0;
  int64_t stale_commands = 0;    // lockstep: answers to an earlier step, ignored
  int64_t bad_commands = 0;      // wrong joint count, non-finite torque, answers to a future step
  double wall_seconds = 0;
  // Real time: how late the physics steps started against their 1 kHz ticks.
  int64_t late_steps = 0;        // steps more than one tick late
  int64_t max_lateness_us = 0;
  int64_t slipped_us = 0;        // real time: wall time dropped by resyncing after a late step
  int64_t max_step_us = 0;       // real time: the longest a step took (physics and publishing), wall time
};

class SimLoop {
 public:
  SimLoop(SimWorld& world, StatePublisher& publisher, Transport& transport, const LoopOptions& options,
          std::ostream& log);
  // Runs until `stop` is set or the duration is reached.
  LoopStats run(const std::atomic<bool>& stop);

 private:
  enum class State { Waiting, Running, Limp, Held };
  bool held_limp_ = false;  // lockstep: Held at a grant while limp (limp again at the next grant)
  void set_state(State s, const std::string& message);
  void publish_status();
  // Whether the host's clock grant lets the loop reach `steps` steps (always without --clock-grants).
  bool granted(int64_t steps) const;
  void remind_if_waiting();  // stderr every 5 s while no command has come
  // Torques of a command (zeros for MODE_LIMP or a bad command); `limp` tells which.
  Eigen::VectorXd torques(const exemplar::joint_command_t& c, bool* limp);
  void step(const Eigen::VectorXd& tau, bool limp);
  bool finished() const;
  void run_lockstep(const std::atomic<bool>& stop);
  void run_real_time(const std::atomic<bool>& stop);

  SimWorld& world_;
  StatePublisher& publisher_;
  Transport& transport_;
  LoopOptions options_;
  std::ostream& log_;
  State state_ = State::Waiting;
  std::string message_;
  int64_t utime_base_ = 0;
  int64_t last_status_us_ = 0;
  int64_t waiting_since_us_ = 0, last_reminder_us_ = 0;
  int32_t all_limp_ = 0;
  bool brakes_on_ = false;
  LoopStats stats_;
};

}  // namespace exemplar::sim
