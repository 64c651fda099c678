// CanDrives: watchdogs, errors and torques of the simulated joint drives.
#include "can_drives.hpp"

namespace exemplar::sim {
namespace {
int bus_of(int j) { return exemplar_can_joints[j].bus; }
int slot_of(int j) { return exemplar_can_joints[j].slot; }
}  // namespace

CanDrives::CanDrives(int watchdog_steps) : watchdog_steps_(watchdog_steps) { refresh(); }

void CanDrives::servo(int bus, const ServoCommand& c) {
  Bus& b = buses_[static_cast<size_t>(bus)];
  b.latest = c;
  b.heard = b.fresh = true;
}

exemplar::joint_command_t CanDrives::command(int64_t step) const {
  exemplar::joint_command_t c{};
  c.step = step;
  c.num_joints = static_cast<int8_t>(kCanJoints);
  c.mode = c.MODE_LIMP;
  for (const Bus& b : buses_)
    if (b.heard && b.latest.mode == EXEMPLAR_CAN_SERVO_TORSO_MODE_TORQUE_CHOICE) c.mode = c.MODE_TORQUE;
  for (int j = 0; j < kCanJoints; ++j) {
    const Bus& b = buses_[static_cast<size_t>(bus_of(j))];
    c.torque[j] = b.heard ? static_cast<float>(b.latest.torque[static_cast<size_t>(slot_of(j))]) : 0.0f;
  }
  return c;
}

int32_t CanDrives::step(Eigen::VectorXd& tau, bool loop_limp) {
  for (int i = 0; i < kCanBuses; ++i) {
    Bus& b = buses_[static_cast<size_t>(i)];
    b.missed = b.fresh ? 0 : b.missed + 1;
    b.fresh = false;
    const bool tripped = b.heard && b.missed >= watchdog_steps_;
    if (tripped != b.watchdog) events_.emplace_back(i, tripped);
    b.watchdog = tripped;
  }
  loop_limp_ = loop_limp;
  refresh();
  int32_t mask = 0;
  for (int j = 0; j < kCanJoints; ++j) {
    if (!drives_[static_cast<size_t>(j)].limp) continue;
    mask |= int32_t{1} << j;
    if (j < tau.size()) tau(j) = 0;
  }
  return mask;
}

void CanDrives::refresh() {
  const bool loop_limp = loop_limp_;
  for (int j = 0; j < kCanJoints; ++j) {
    const Bus& b = buses_[static_cast<size_t>(bus_of(j))];
    DriveStatus& d = drives_[static_cast<size_t>(j)];
    const bool torque_mode = b.heard && b.latest.mode == EXEMPLAR_CAN_SERVO_TORSO_MODE_TORQUE_CHOICE;
    d.watchdog = b.watchdog;
    d.last_seq = b.latest.seq;
    d.limp = !torque_mode || b.watchdog || d.error_bits != 0 || d.silent || loop_limp;
    d.state = d.error_bits != 0                            ? DriveState::Error
              : b.watchdog || (torque_mode && loop_limp) ? DriveState::Limp
              : !d.limp                                    ? DriveState::Active
                                                           : DriveState::Idle;
  }
}

void CanDrives::latch_error(int joint, int bit) {
  drives_[static_cast<size_t>(joint)].error_bits |= uint32_t{1} << bit;
  refresh();
}

void CanDrives::clear_errors(int joint) {
  drives_[static_cast<size_t>(joint)].error_bits = 0;
  refresh();
}

void CanDrives::set_silent(int joint, bool silent) {
  drives_[static_cast<size_t>(joint)].silent = silent;
  refresh();
}

std::vector<std::pair<int, bool>> CanDrives::take_watchdog_events() {
  std::vector<std::pair<int, bool>> out;
  out.swap(events_);
  return out;
}

}  // namespace exemplar::sim
