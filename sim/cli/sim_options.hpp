// exemplar-sim's command line (CLI11): what to load, how to run, where to talk.
#pragma once

#include "can_transport.hpp"
#include "sim_inputs.hpp"
#include "sim_loop.hpp"
#include "sim_world.hpp"

#include <string>

namespace exemplar::sim {

struct SimOptions {
  InputPaths paths;
  LoopOptions loop;
  WorldOptions world;
  std::string transport = "lcm";  // lcm | can
  CanOptions can;                 // --transport can
  std::string lcm_url;
  std::string log_truth;
  int truth_every = 1;
  double stop_joint_state_at = -1;  // s simulated, < 0: never (fault injection)
  double stop_vision_at = -1;       // s simulated, < 0: never
  bool fifo = false;                // real time: SCHED_FIFO 70 (and mlockall)
  int cpu = -1;                     // >= 0: every thread on this CPU (--cpu)
};

// Parses argv; on --help or a usage error prints and exits (0 / 2).
SimOptions parse_sim_options(int argc, char** argv);

}  // namespace exemplar::sim
