// --log-truth: sim_truth_t written to an LCM log file (lcm.EventLog in
// Python), channel EXEMPLAR_SIM_TRUTH, each event stamped with the message's
// own utime so that a lockstep run's log is identical byte for byte.
#pragma once

#include "exemplar/sim_truth_t.hpp"

#include <lcm/lcm-cpp.hpp>

#include <memory>
#include <string>
#include <vector>

namespace exemplar::sim {

class TruthLog {
 public:
  explicit TruthLog(const std::string& path);  // throws std::runtime_error if it cannot be created
  void write(const exemplar::sim_truth_t& m);

 private:
  std::unique_ptr<lcm::LogFile> file_;
  std::vector<uint8_t> buffer_;
};

}  // namespace exemplar::sim
