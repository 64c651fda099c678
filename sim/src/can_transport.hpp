// exemplar-sim --transport can: the simulator plays every joint drive node
// (node = joint index + 1, on its limb's bus) and the vision node (20, torso)
// on SocketCAN, one raw CAN FD socket per bus (can/README.md, "Layout" and
// "The 1 kHz cycle"); ground truth and sim_status_t stay on LCM.
//
// Out, per published state k: the vision's due BOX_STATEs (torso), every 10th
// step each drive's HEARTBEAT and the VISION_HEARTBEAT, then every drive's
// FEEDBACK with seq = k mod 256 (the encoder model's position, velocity,
// applied torque; limp/error from the drives). In: SERVO_<BUS> from node 0,
// REQUEST to the drives (CLEAR_ERRORS), FW_HEARTBEAT (counted), through the
// kernel's filters; anything else that passes them, a bad length, a frame on
// the wrong bus or a bad value is counted and ignored.
//
// Lockstep: the five SERVO frames whose seq is the published step's make its
// command; if some but not all came, the others are waited for `bus_grace_us`
// of wall clock and the step goes on without them (their drives hold the last
// torque, and after 5 such steps their watchdog trips). Real time: every
// received SERVO frame updates its bus's torques, applied at the next step.
#pragma once

#include "can_drives.hpp"
#include "can_faults.hpp"
#include "can_frames.hpp"
#include "can_socket.hpp"
#include "lcm_transport.hpp"
#include "transport.hpp"

#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <vector>

namespace exemplar::sim {

struct CanOptions {
  std::vector<std::string> interfaces;  // one per bus, in the DBC's bus order
  bool lockstep = false;
  int64_t bus_grace_us = 20000;         // lockstep: wait this long for the missing buses of a step
  double step_s = 0.001;                // simulated time per step (fault times, heartbeat cadence)
  std::vector<CanFault> faults;
};

class CanTransport : public Transport {
 public:
  // Throws std::runtime_error if a bus or LCM cannot be opened.
  CanTransport(const CanOptions& options, const std::string& lcm_url, std::ostream& log);

  void publish(const exemplar::joint_state_t& m) override;
  void publish(const exemplar::box_state_t& m) override;
  void publish(const exemplar::sim_truth_t& m) override { lcm_.publish(m); }
  void publish(const exemplar::sim_status_t& m) override { lcm_.publish(m); }
  void publish(const exemplar::sim_timing_t& m) override { lcm_.publish(m); }

  bool poll(int64_t timeout_us) override;
  std::vector<exemplar::joint_command_t> take_commands() override;
  int64_t rx_errors() const override { return bad_length_ + unknown_id_ + wrong_bus_ + bad_value_; }
  int32_t drive_step(Eigen::VectorXd& tau, bool loop_limp) override;
  std::string command_noun() const override { return "SERVO frames"; }
  std::string command_source() const override;
  std::string counters() const override;
  int64_t clock_grant_us() const override { return lcm_.clock_grant_us(); }

  const CanDrives& drives() const { return drives_; }

 private:
  void drain(int bus);
  void handle(int bus, const canfd_frame& f);
  void take_servo(int bus, const ServoCommand& c);
  void compose_if_ready(int64_t now_us);
  void apply_faults(int64_t step);
  void send(int bus, const TxFrame& f, int64_t deadline_us);
  void queue(int bus, const TxFrame& f);  // sent by the flush at the end of publish(joint_state_t)

  CanOptions options_;
  LcmTransport lcm_;
  std::ostream& log_;
  std::vector<std::unique_ptr<CanSocket>> buses_;
  CanDrives drives_;
  std::vector<exemplar::joint_command_t> inbox_;

  int64_t published_step_ = -1;
  bool composed_ = false;                           // lockstep: this step's command is made
  std::optional<ServoCommand> pending_[kCanBuses];  // lockstep: this step's frames so far
  int pending_count_ = 0;
  int64_t first_pending_us_ = 0;
  bool fresh_ = false;                              // real time: a frame since the last poll

  std::vector<bool> fault_started_, fault_ended_;
  int bad_frame_steps_left_ = 0;
  uint8_t heartbeat_counter_ = 0, vision_counter_ = 0, box_seq_ = 0;

  int64_t servo_frames_ = 0, stale_ = 0, late_bus_steps_ = 0, bad_length_ = 0, unknown_id_ = 0, wrong_bus_ = 0,
          bad_value_ = 0, fw_heartbeats_ = 0, requests_ = 0;
  bool reported_bad_ = false;
};

}  // namespace exemplar::sim
