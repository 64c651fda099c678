// The simulator's face to the firmware, whatever carries it: what the loop
// and the state publisher need from a transport. LcmTransport (lcm_transport.*)
// carries everything over LCM; CanTransport (can_transport.*) plays the joint
// drives and the vision node on SocketCAN and keeps truth and status on LCM.
#pragma once

#include "exemplar/box_state_t.hpp"
#include "exemplar/joint_command_t.hpp"
#include "exemplar/joint_state_t.hpp"
#include "exemplar/sim_clock_t.hpp"
#include "exemplar/sim_status_t.hpp"
#include "exemplar/sim_timing_t.hpp"
#include "exemplar/sim_truth_t.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <string>
#include <vector>

namespace exemplar::sim {

class Transport {
 public:
  virtual ~Transport() = default;

  virtual void publish(const exemplar::joint_state_t& m) = 0;
  virtual void publish(const exemplar::box_state_t& m) = 0;
  virtual void publish(const exemplar::sim_truth_t& m) = 0;
  virtual void publish(const exemplar::sim_status_t& m) = 0;
  virtual void publish(const exemplar::sim_timing_t& m) = 0;  // once, at the end of the run

  // Waits up to timeout_us (0: just looks) for traffic and handles all of it.
  // Returns true if a joint command arrived.
  virtual bool poll(int64_t timeout_us) = 0;
  // The commands received since the last call, oldest first (joint_command_t:
  // LCM's own message, or what a CAN transport assembled from its frames).
  virtual std::vector<exemplar::joint_command_t> take_commands() = 0;
  // Incoming messages that could not be decoded (counted, ignored).
  virtual int64_t rx_errors() const = 0;

  // Called just before each physics step with the torques the loop chose and
  // whether the loop has the whole robot limp: a transport that models the
  // drives themselves (watchdogs, faults) zeroes the torques of the drives
  // that do not drive and returns their bits (bit j: drive j limp or in
  // error), which go into that step's drive_flags. Default: nothing to add.
  virtual int32_t drive_step(Eigen::VectorXd& /*tau*/, bool /*loop_limp*/) { return 0; }
  // What the commands are and where they come from, for the loop's messages
  // ("joint_command_t", "on EXEMPLAR_JOINT_COMMAND").
  virtual std::string command_noun() const = 0;
  virtual std::string command_source() const = 0;
  // Lockstep with clock grants (exemplar-sim --clock-grants): the simulated time in us
  // up to which the host lets the loop step (sim_clock_t), or -1 before any grant.
  virtual int64_t clock_grant_us() const { return -1; }
  // A short note of the transport's counters for sim_status_t and the end
  // summary ("" if it has none beyond rx_errors).
  virtual std::string counters() const { return ""; }
};

}  // namespace exemplar::sim
