// The simulator's LCM face (channels and messages of lcmtypes/README.md):
// joint_state_t, box_state_t, sim_truth_t, sim_status_t and sim_timing_t out, joint_command_t
// and sim_clock_t (the host's clock grants) in (the default transport; also the truth and status side of CanTransport). Incoming commands are decoded here (an undecodable one is counted, not
// fatal) and queued until the loop takes them; waiting is poll() on LCM's
// file descriptor with a microsecond timeout.
#pragma once

#include "transport.hpp"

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
inline constexpr const char* kSimTiming = "EXEMPLAR_SIM_TIMING";
inline constexpr const char* kSimClock = "EXEMPLAR_SIM_CLOCK";
}  // namespace channel

class LcmTransport : public Transport {
 public:
  // url "" is LCM's default (LCM_DEFAULT_URL or udpm://239.255.76.67:7667?ttl=0).
  // Throws std::runtime_error if LCM cannot be opened on it.
  explicit LcmTransport(const std::string& url);

  void publish(const exemplar::joint_state_t& m) override { lcm_.publish(channel::kJointState, &m); }
  void publish(const exemplar::box_state_t& m) override { lcm_.publish(channel::kBoxState, &m); }
  void publish(const exemplar::sim_truth_t& m) override { lcm_.publish(channel::kSimTruth, &m); }
  void publish(const exemplar::sim_status_t& m) override { lcm_.publish(channel::kSimStatus, &m); }
  void publish(const exemplar::sim_timing_t& m) override { lcm_.publish(channel::kSimTiming, &m); }

  bool poll(int64_t timeout_us) override;
  std::vector<exemplar::joint_command_t> take_commands() override;
  int64_t rx_errors() const override { return rx_errors_; }
  std::string command_noun() const override { return "joint_command_t"; }
  std::string command_source() const override { return std::string("on ") + channel::kJointCommand; }
  int64_t clock_grant_us() const override { return clock_grant_us_; }
  lcm::LCM& lcm() { return lcm_; }

 private:
  void on_command(const lcm::ReceiveBuffer* rbuf, const std::string& channel);
  void on_clock(const lcm::ReceiveBuffer* rbuf, const std::string& channel);

  lcm::LCM lcm_;
  std::vector<exemplar::joint_command_t> inbox_;
  int64_t rx_errors_ = 0;
  int64_t clock_grant_us_ = -1;
};

}  // namespace exemplar::sim
