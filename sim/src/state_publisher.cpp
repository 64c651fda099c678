// StatePublisher: box state when due, truth, then joint state.
#include "state_publisher.hpp"

#include "ground_truth.hpp"

#include <cmath>

namespace exemplar::sim {

StatePublisher::StatePublisher(const SimWorld& world, Transport& transport, int truth_every,
                               std::unique_ptr<TruthLog> log)
    : world_(world), transport_(transport), truth_every_(truth_every > 0 ? truth_every : 1), log_(std::move(log)),
      encoders_(world.scenario().encoders), vision_(world.scenario().vision, world.scene(), world.scenario().seed) {}

void StatePublisher::publish(int64_t utime_base, int32_t drive_flags) {
  const int64_t k = world_.steps();
  const int64_t sim_us = std::llround(static_cast<double>(k) * world_.dt() * 1e6);
  const bool vision_lost = vision_stop_us_ >= 0 && sim_us >= vision_stop_us_;
  for (const exemplar::box_state_t& b : vision_.update(sim_us, utime_base, world_.box()))
    if (!vision_lost) transport_.publish(b);
  if (k % truth_every_ == 0) {
    last_truth_ = ground_truth(world_, utime_base + sim_us);
    have_truth_ = true;
    transport_.publish(last_truth_);
    if (log_) log_->write(last_truth_);
  }
  if (joint_state_stop_us_ >= 0 && sim_us >= joint_state_stop_us_) {
    joint_state_stopped_ = true;
    return;
  }
  last_joint_state_ = encoders_.read(world_.robot(), world_.applied_torque(), k, utime_base + sim_us, drive_flags);
  transport_.publish(last_joint_state_);
}

void StatePublisher::republish(int64_t utime_override) {
  if (joint_state_stopped_) return;
  if (have_truth_ && last_truth_.step == last_joint_state_.step) transport_.publish(last_truth_);
  exemplar::joint_state_t again = last_joint_state_;
  if (utime_override >= 0) again.utime = utime_override;
  transport_.publish(again);
}

}  // namespace exemplar::sim
