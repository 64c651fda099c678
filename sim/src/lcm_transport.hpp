// The simulator's LCM face (channels and messages of lcmtypes/README.md):
// joint_state_t, box_state_t, sim_truth_t and sim_status_t out, joint_command_t
// in. Incoming commands are decoded here (an undecodable one is counted, not
// fatal) and queued until the loop takes them; waiting is poll() on LCM's
// file descriptor with a microsecond timeout.
#pragma once

#include "exemplar/box_state_t.hpp"
#include "exemplar/joint_command_t.hpp"
#include "exemplar/joint_state_t.hpp"
#include "exemplar/sim_status_t.hpp"
#include "exemplar/sim_truth_t.hpp"

#include <lcm/lcm-cpp.hpp>

#include <cstdint>
#include <string>
#include <vector>

namespace exemplar::sim {

namespace channel {
inline constexpr const char* kJointState = "EXEMPLAR_JOINT_STATE";
inline constexpr const char* kJointCommand = "EXEMPLAR_JOINT_COMMAND";
inline constexpr const char* kBoxState = "EXEMPLAR_BOX_STATE";
inline constexpr const char* kSimTruth = "EXEMPLAR_SIM_TRUTH";
inline constexpr const char* kSimStatus = "EXEMPLAR_SIM_STATUS";
}  // namespace channel

class LcmTransport {
 public:
  // url "" is LCM's default (LCM_DEFAULT_URL or udpm://239.255.76.67:7667?ttl=0).
  // Throws std::runtime_error if LCM cannot be opened on it.
  explicit LcmTransport(const std::string& url);

  void publish(const exemplar::joint_state_t& m) { lcm_.publish(channel::kJointState, &m); }
  void publish(const exemplar::box_state_t& m) { lcm_.publish(channel::kBoxState, &m); }
  void publish(const exemplar::sim_truth_t& m) { lcm_.publish(channel::kSimTruth, &m); }
  void publish(const exemplar::sim_status_t& m) { lcm_.publish(channel::kSimStatus, &m); }

  // Waits up to timeout_us (0: just looks) for traffic and handles all of it.
  // Returns true if a joint command arrived.
  bool poll(int64_t timeout_us);
  // The commands received since the last call, oldest first.
  std::vector<exemplar::joint_command_t> take_commands();
  int64_t rx_errors() const { return rx_errors_; }
  lcm::LCM& lcm() { return lcm_; }

 private:
  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM lcm_;
  std::vector<exemplar::joint_command_t> inbox_;
  int64_t rx_errors_ = 0;
};

}  // namespace exemplar::sim
