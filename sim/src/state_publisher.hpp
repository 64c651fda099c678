// What the simulator sends for one physics state: the vision captures that
// have become due (box_state_t), ground truth (sim_truth_t, every Nth state,
// also into the --log-truth file), and last the encoders (joint_state_t), the
// message the firmware answers. Times are simulated time plus a base (0 in
// lockstep, the wall clock at the first step in real time).
#pragma once

#include "encoders.hpp"
#include "transport.hpp"
#include "sim_world.hpp"
#include "truth_log.hpp"
#include "vision.hpp"

#include <memory>

namespace exemplar::sim {

class StatePublisher {
 public:
  StatePublisher(const SimWorld& world, Transport& transport, int truth_every, std::unique_ptr<TruthLog> log);

  // Publishes the world's current state (step world.steps()).
  void publish(int64_t utime_base, int32_t drive_flags);
  // The last state's sim_truth_t and joint_state_t again (not into the log),
  // for the wait for the first command; utime_override >= 0 restamps the joint state.
  void republish(int64_t utime_override = -1);
  const exemplar::joint_state_t& last_joint_state() const { return last_joint_state_; }
  // Fault injection (simulated us, < 0: never): from these times on, no
  // joint_state_t (the encoders' link is cut) or no box_state_t (vision lost).
  void set_outages(int64_t joint_state_stop_us, int64_t vision_stop_us) {
    joint_state_stop_us_ = joint_state_stop_us;
    vision_stop_us_ = vision_stop_us;
  }

 private:
  const SimWorld& world_;
  Transport& transport_;
  int truth_every_;
  std::unique_ptr<TruthLog> log_;
  Encoders encoders_;
  Vision vision_;
  exemplar::joint_state_t last_joint_state_{};
  exemplar::sim_truth_t last_truth_{};
  bool have_truth_ = false;
  int64_t joint_state_stop_us_ = -1, vision_stop_us_ = -1;
  bool joint_state_stopped_ = false;
};

}  // namespace exemplar::sim
