// SimLoop: lockstep and real-time stepping, the first-command wait, the
// missing-command watchdog and the status messages (see sim_loop.hpp).
#include "sim_loop.hpp"

#include <chrono>
#include <cmath>
#include <sstream>

namespace exemplar::sim {
namespace {

int64_t now_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

int64_t wall_us() {
  return std::chrono::duration_cast<std::chrono::microseconds>(std::chrono::system_clock::now().time_since_epoch())
      .count();
}

constexpr int64_t kTickUs = 1000;         // real time and limp stepping: 1 kHz
constexpr int64_t kMaxCatchUpTicks = 5;   // real time: further behind than this, resync
constexpr int64_t kReminderUs = 5000000;  // "still waiting" on stderr this often

}  // namespace

SimLoop::SimLoop(SimWorld& world, StatePublisher& publisher, Transport& transport, const LoopOptions& options,
                 std::ostream& log)
    : world_(world), publisher_(publisher), transport_(transport), options_(options), log_(log) {
  all_limp_ = static_cast<int32_t>((1u << world_.robot().dof()) - 1u);
}

void SimLoop::remind_if_waiting() {
  if (state_ != State::Waiting) return;
  const int64_t now = now_us();
  if (now - last_reminder_us_ < kReminderUs) return;
  last_reminder_us_ = now;
  log_ << "exemplar-sim: still waiting for the first " << transport_.command_noun() << " " << transport_.command_source() << " ("
       << (now - waiting_since_us_) / 1000000 << " s)" << std::endl;
}

void SimLoop::publish_status() {
  exemplar::sim_status_t s;
  s.utime = wall_us();
  s.sim_utime = std::llround(world_.time() * 1e6);
  s.state = state_ == State::Waiting ? exemplar::sim_status_t::STATE_WAITING
            : state_ == State::Limp  ? exemplar::sim_status_t::STATE_LIMP
            : state_ == State::Held  ? exemplar::sim_status_t::STATE_HELD
                                     : exemplar::sim_status_t::STATE_RUNNING;
  s.message = message_;
  const std::string counters = transport_.counters();
  if (!counters.empty()) s.message += "; " + counters;
  transport_.publish(s);
  last_status_us_ = now_us();
}

void SimLoop::set_state(State s, const std::string& message) {
  state_ = s;
  message_ = message;
  log_ << "exemplar-sim: " << message << std::endl;
  publish_status();
}

Eigen::VectorXd SimLoop::torques(const exemplar::joint_command_t& c, bool* limp) {
  const Eigen::Index n = static_cast<Eigen::Index>(world_.robot().dof());
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
  *limp = true;
  if (c.num_joints != n || (c.mode != c.MODE_LIMP && c.mode != c.MODE_TORQUE && c.mode != c.MODE_SAFE)) {
    if (stats_.bad_commands++ == 0)
      log_ << "exemplar-sim: ignoring a joint_command_t with num_joints " << int(c.num_joints) << " (want " << n
           << ") or mode " << int(c.mode) << ": limp for that step (reported once)" << std::endl;
    return tau;
  }
  if (c.mode == c.MODE_LIMP) return tau;
  for (Eigen::Index j = 0; j < n; ++j) {
    if (!std::isfinite(c.torque[j])) {
      if (stats_.bad_commands++ == 0) log_ << "exemplar-sim: non-finite torque in a joint_command_t: limp for that step (reported once)" << std::endl;
      return Eigen::VectorXd::Zero(n);
    }
    tau(j) = c.torque[j];
  }
  *limp = false;
  return tau;
}

void SimLoop::step(const Eigen::VectorXd& tau, bool limp) {
  if (brakes_on_ && !limp) {  // the drives are enabled: the brakes let go, once
    world_.robot().set_brakes(false);
    brakes_on_ = false;
    log_ << "exemplar-sim: first torque command at step " << stats_.steps << ": brakes released" << std::endl;
  }
  Eigen::VectorXd applied = tau;
  const int32_t drives_limp = transport_.drive_step(applied, limp);  // the drives' own say (CAN: watchdogs, faults)
  world_.step(applied);
  ++stats_.steps;
  if (!limp) ++stats_.commanded_steps;
  publisher_.publish(utime_base_, (limp ? all_limp_ : 0) | drives_limp);
}

bool SimLoop::finished() const { return options_.duration > 0 && world_.time() >= options_.duration - 1e-9; }

LoopStats SimLoop::run(const std::atomic<bool>& stop) {
  const int64_t start = now_us();
  brakes_on_ = options_.brakes;
  world_.robot().set_brakes(brakes_on_);
  utime_base_ = options_.lockstep ? 0 : wall_us();
  publisher_.publish(utime_base_, all_limp_);
  std::ostringstream m;
  m << "waiting for the first " << transport_.command_noun() << " (step 0) " << transport_.command_source() << "; state 0 again every "
    << options_.republish_us / 1000 << " ms (" << (options_.lockstep ? "lockstep" : "real time") << ")";
  set_state(State::Waiting, m.str());
  waiting_since_us_ = last_reminder_us_ = now_us();
  if (options_.lockstep)
    run_lockstep(stop);
  else
    run_real_time(stop);
  stats_.wall_seconds = static_cast<double>(now_us() - start) * 1e-6;
  return stats_;
}

bool SimLoop::granted(int64_t steps) const {
  if (!options_.clock_grants) return true;
  const int64_t grant = transport_.clock_grant_us();
  return grant >= 0 && std::llround(static_cast<double>(steps) * world_.options().step * 1e6) <= grant;
}

void SimLoop::run_lockstep(const std::atomic<bool>& stop) {
  int64_t published_at = now_us(), next_tick = 0;
  // The answer to the step just published, kept while a clock grant holds the loop.
  exemplar::joint_command_t answer{};
  bool answered = false;
  while (!stop.load() && !finished()) {
    const int64_t t = now_us();
    int64_t wake = state_ == State::Waiting ? published_at + options_.republish_us
                   : state_ == State::Running ? published_at + options_.command_timeout_us
                   : state_ == State::Held    ? t + options_.status_period_us
                                              : next_tick;
    wake = std::min(wake, last_status_us_ + options_.status_period_us);
    transport_.poll(std::max<int64_t>(0, wake - t));

    const int64_t k = world_.steps();
    for (const exemplar::joint_command_t& c : transport_.take_commands()) {
      if (c.step == k) {
        answer = c;
        answered = true;
      } else if (c.step < k) {
        ++stats_.stale_commands;
      } else {
        ++stats_.bad_commands;
      }
    }
    const int64_t now = now_us();
    if (answered && !granted(k + 1)) {
      // The host's grant ends here: hold (no limp watchdog, no republishing) until the next.
      if (state_ != State::Held) {
        std::ostringstream m;
        m << "held at " << std::llround(world_.time() * 1e6) << " us simulated (step " << k
          << "): waiting for a clock grant (sim_clock_t on EXEMPLAR_SIM_CLOCK)";
        set_state(State::Held, m.str());
      }
    } else if (answered) {
      if (state_ == State::Waiting) set_state(State::Running, "first " + transport_.command_noun() + " received: running (lockstep)");
      else if (state_ == State::Limp) set_state(State::Running, "joint commands resumed at step " + std::to_string(k) + ": running (lockstep)");
      else if (state_ == State::Held) set_state(State::Running, "clock granted to " + std::to_string(transport_.clock_grant_us()) + " us: running (lockstep)");
      bool limp = false;
      const Eigen::VectorXd tau = torques(answer, &limp);
      answered = false;
      held_limp_ = false;
      step(tau, limp);
      published_at = now_us();
    } else if (state_ == State::Waiting) {
      if (now >= published_at + options_.republish_us) {
        publisher_.republish();
        published_at = now;
      }
    } else if (state_ == State::Running) {
      if (now >= published_at + options_.command_timeout_us) {
        ++stats_.limp_episodes;
        set_state(State::Limp, "no " + transport_.command_noun() + " for step " + std::to_string(k) + " within " +
                                   std::to_string(options_.command_timeout_us / 1000) +
                                   " ms: robot limp (zero torque), simulating in real time until commands resume");
        next_tick = now;
      }
    }
    // Limp steps stop at the host's grant too (held, still limp), and go on at the next one;
    // without this a limp simulator ran past the plan's end while the host waited for it to hold.
    if (state_ == State::Limp && !granted(world_.steps() + 1)) {
      held_limp_ = true;
      set_state(State::Held, "held at " + std::to_string(std::llround(world_.time() * 1e6)) +
                                 " us simulated while limp: waiting for a clock grant (sim_clock_t on EXEMPLAR_SIM_CLOCK)");
    } else if (state_ == State::Held && held_limp_ && granted(world_.steps() + 1)) {
      held_limp_ = false;
      set_state(State::Limp, "clock granted to " + std::to_string(transport_.clock_grant_us()) +
                                 " us: limp (zero torque), simulating in real time until commands resume");
      next_tick = now_us();
    }
    if (state_ == State::Limp && now_us() >= next_tick) {
      step(Eigen::VectorXd::Zero(static_cast<Eigen::Index>(world_.robot().dof())), true);
      next_tick += kTickUs;
      if (now_us() - next_tick > 50 * kTickUs) next_tick = now_us();  // fell far behind: do not race to catch up
    }
    if (now_us() >= last_status_us_ + options_.status_period_us) publish_status();
    remind_if_waiting();
  }
}

void SimLoop::run_real_time(const std::atomic<bool>& stop) {
  exemplar::joint_command_t latest{};
  bool have_command = false;
  // A command's age is counted in the simulator's ticks, not in wall time: after a pause of
  // the whole machine (a vCPU the hypervisor stopped for 100 ms, docs/realtime.md) the loop
  // resyncs and simulated time has not moved, so the firmware, paused with it, is not late;
  // timed on the wall clock the robot went limp for 84 ms and a hand left the box.
  int64_t latest_step = 0, next_tick = 0, waiting_published_at = now_us();
  while (!stop.load() && !finished()) {
    const int64_t t = now_us();
    int64_t wake = state_ == State::Waiting ? waiting_published_at + options_.republish_us : next_tick;
    wake = std::min(wake, last_status_us_ + options_.status_period_us);
    transport_.poll(std::max<int64_t>(0, wake - t));
    const std::vector<exemplar::joint_command_t> commands = transport_.take_commands();
    if (!commands.empty()) {
      latest = commands.back();
      latest_step = world_.steps();
      have_command = true;
    }
    const int64_t now = now_us();
    if (state_ == State::Waiting) {
      if (have_command) {
        utime_base_ = wall_us() - std::llround(world_.time() * 1e6);
        next_tick = now;
        set_state(State::Running, "first " + transport_.command_noun() + " received: running (real time, 1 kHz)");
      } else if (now >= waiting_published_at + options_.republish_us) {
        publisher_.republish(wall_us());
        waiting_published_at = now;
      }
    }
    if (state_ != State::Waiting && now >= next_tick) {
      const bool fresh = (world_.steps() - latest_step) * kTickUs < options_.command_timeout_us;
      if (!fresh && state_ == State::Running) {
        ++stats_.limp_episodes;
        set_state(State::Limp, "no " + transport_.command_noun() + " within " + std::to_string(options_.command_timeout_us / 1000) +
                                   " ms: robot limp (zero torque), simulating in real time until commands resume");
      } else if (fresh && state_ == State::Limp) {
        set_state(State::Running, "joint commands resumed at step " + std::to_string(world_.steps()) + ": running (real time)");
      }
      bool limp = true;
      const Eigen::VectorXd tau = fresh ? torques(latest, &limp) : Eigen::VectorXd::Zero(static_cast<Eigen::Index>(world_.robot().dof()));
      const int64_t lateness = now - next_tick;
      if (lateness > kTickUs) ++stats_.late_steps;
      stats_.max_lateness_us = std::max(stats_.max_lateness_us, lateness);
      const int64_t step_start = now_us();
      step(tau, limp || !fresh);
      stats_.max_step_us = std::max(stats_.max_step_us, now_us() - step_start);
      next_tick += kTickUs;
      // Far behind (the process was not scheduled): resync instead of stepping the missed
      // ticks back to back. A burst applies one command, unanswered, for every missed
      // millisecond (a 34 ms stall made 34 open-loop steps and a joint velocity fault in
      // the ARM approach); slipping only delays simulated time. A few ticks are caught up:
      // without SCHED_FIFO a wake-up here is often 1-4 ms late (the 4 ms kernel tick), and
      // resyncing each of those ran the simulator at 720 steps/s on a loaded machine.
      const int64_t behind = now_us() - next_tick;
      if (behind > kMaxCatchUpTicks * kTickUs) {
        stats_.slipped_us += behind;
        next_tick = now_us();
      }
    }
    if (now_us() >= last_status_us_ + options_.status_period_us) publish_status();
    remind_if_waiting();
  }
}

}  // namespace exemplar::sim
