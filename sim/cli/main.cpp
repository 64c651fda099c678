// exemplar-sim: load the inputs, build the world, open the transport (LCM, or
// SocketCAN with truth and status on LCM) and run the loop until the duration
// or a signal; a summary line on stderr and a sim_timing_t at the end.
#include "sim_options.hpp"

#include "can_transport.hpp"
#include "lcm_transport.hpp"
#include "contacts.hpp"
#include "prism_colliders.hpp"
#include "sim_loop.hpp"
#include "state_publisher.hpp"
#include "truth_log.hpp"

#include <atomic>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <stdexcept>
#include <string>
#include <iostream>
#include <memory>

#include <sched.h>
#include <sys/mman.h>

namespace {

std::atomic<bool> g_stop{false};
void on_signal(int) { g_stop.store(true); }

}  // namespace

int main(int argc, char** argv) {
  using namespace exemplar::sim;
  const SimOptions opt = parse_sim_options(argc, argv);
  try {
    const SimInputs in = load_inputs(opt.paths);
    SimWorld world(in.robot, in.q0, in.scene, in.target, in.scenario, opt.world);
    if (!opt.loop.lockstep && opt.fifo) {
      // Real time with --fifo: the drives' side must not miss a millisecond
      // either (the firmware faults after 3 cycles without a joint state).
      // Set before the transport opens, so that LCM's receive thread inherits it.
      // SCHED_FIFO at 70, below the firmware's 80, when allowed; measured on
      // this shared 2-vCPU machine: without it a real-time run faulted
      // joint_stale in ARMED. Opt-in: where the simulator cannot keep 1 kHz
      // (under QEMU/TCG) a FIFO thread that never sleeps starves the rest.
      sched_param p{};
      p.sched_priority = 70;
      if (sched_setscheduler(0, SCHED_FIFO, &p) == 0) {
        (void)mlockall(MCL_CURRENT | MCL_FUTURE);
        std::fprintf(stderr, "exemplar-sim: real time with SCHED_FIFO 70\n");
      } else {
        std::fprintf(stderr, "exemplar-sim: real time without SCHED_FIFO (not permitted): deadlines may slip under load\n");
      }
    }
    if (opt.cpu >= 0) {
      // Before any thread starts (LCM's, the truth log's), so that all of them stay there:
      // in real time, on the firmware's CPU (docs/realtime.md).
      cpu_set_t set;
      CPU_ZERO(&set);
      CPU_SET(opt.cpu, &set);
      if (sched_setaffinity(0, sizeof set, &set) != 0)
        throw std::runtime_error("--cpu " + std::to_string(opt.cpu) + ": cannot run there (" + std::strerror(errno) + ")");
    }
    std::unique_ptr<Transport> transport_owner;
    if (opt.transport == "can") {
      CanOptions can = opt.can;
      can.step_s = opt.world.step;
      transport_owner = std::make_unique<CanTransport>(can, opt.lcm_url, std::cerr);
    } else {
      transport_owner = std::make_unique<LcmTransport>(opt.lcm_url);
    }
    Transport& transport = *transport_owner;
    std::unique_ptr<TruthLog> log;
    if (!opt.log_truth.empty()) log = std::make_unique<TruthLog>(opt.log_truth);
    StatePublisher publisher(world, transport, opt.truth_every, std::move(log));
    auto us = [](double s) { return s < 0 ? int64_t{-1} : static_cast<int64_t>(std::llround(s * 1e6)); };
    publisher.set_outages(us(opt.stop_joint_state_at), us(opt.stop_vision_at));
    if (opt.stop_joint_state_at >= 0) std::fprintf(stderr, "exemplar-sim: joint_state_t stops at %.3f s (fault injection)\n", opt.stop_joint_state_at);
    if (opt.stop_vision_at >= 0) std::fprintf(stderr, "exemplar-sim: box_state_t stops at %.3f s (fault injection)\n", opt.stop_vision_at);

    const Eigen::Vector3d pivot = world.box().pivot_world();
    std::fprintf(stderr, "exemplar-sim: robot %s (%zu joints) at %s; box %s %.2f kg, pivot at (%.3f, %.3f, %.3f) m, theta %.3f rad\n",
                 in.robot.name.c_str(), in.robot.dof(), in.q0_source.c_str(), opt.paths.target.c_str(),
                 world.box().prism().mass, pivot.x(), pivot.y(), pivot.z(), world.box().theta());
    for (int h = 0; h < 2; ++h)
      std::fprintf(stderr, "exemplar-sim: %s hand %.1f mm from the box\n", h == 0 ? "right" : "left",
                   1e3 * (prism_signed_distance(world.robot().hand_center(h), world.box().prism(), world.box().pose()) -
                          world.robot().hand_radius(h)));

    for (const Penetration& p : arm_box_penetrations(world.robot(), world.box()))
      std::fprintf(stderr, "exemplar-sim: warning: at the initial posture %s is %.1f mm inside the box (%s)\n",
                   p.link.c_str(), 1e3 * p.depth,
                   world.options().contact.arms_with_box ? "it will push the box away; scenario contacts.arms_with_box false lets arms pass through"
                                                         : "arms pass through the box: contacts.arms_with_box is false");

    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    SimLoop loop(world, publisher, transport, opt.loop, std::cerr);
    const LoopStats s = loop.run(g_stop);
    std::fprintf(stderr,
                 "exemplar-sim: done: %lld steps (%.3f s simulated, %lld under command) in %.3f s wall (%.0f steps/s); "
                 "%lld limp episodes, %lld stale and %lld bad commands, %lld undecodable\n",
                 static_cast<long long>(s.steps), world.time(), static_cast<long long>(s.commanded_steps), s.wall_seconds,
                 s.wall_seconds > 0 ? static_cast<double>(s.steps) / s.wall_seconds : 0.0,
                 static_cast<long long>(s.limp_episodes), static_cast<long long>(s.stale_commands),
                 static_cast<long long>(s.bad_commands), static_cast<long long>(transport.rx_errors()));
    if (!opt.loop.lockstep)
      std::fprintf(stderr, "exemplar-sim: real time: %lld steps more than 1 ms late, the latest %.3f ms; %.3f ms of wall time slipped; "
                 "the longest step took %.3f ms\n",
                   static_cast<long long>(s.late_steps), static_cast<double>(s.max_lateness_us) * 1e-3,
                   static_cast<double>(s.slipped_us) * 1e-3, static_cast<double>(s.max_step_us) * 1e-3);
    if (!transport.counters().empty()) std::fprintf(stderr, "exemplar-sim: %s\n", transport.counters().c_str());
    exemplar::sim_timing_t timing{};  // the same numbers as a message (EXEMPLAR_SIM_TIMING) for the host
    timing.utime = std::chrono::duration_cast<std::chrono::microseconds>(
                       std::chrono::system_clock::now().time_since_epoch()).count();
    timing.sim_utime = std::llround(world.time() * 1e6);
    timing.lockstep = opt.loop.lockstep;
    timing.steps = s.steps;
    timing.commanded_steps = s.commanded_steps;
    timing.wall_seconds = s.wall_seconds;
    timing.limp_episodes = s.limp_episodes;
    timing.stale_commands = s.stale_commands;
    timing.bad_commands = s.bad_commands;
    timing.rx_errors = transport.rx_errors();
    timing.late_steps = s.late_steps;
    timing.max_lateness_us = s.max_lateness_us;
    transport.publish(timing);
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "exemplar-sim: error: %s\n", e.what());
    return 2;
  }
}
