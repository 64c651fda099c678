// The 17 simulated joint drives of the CAN bus, as state machines (no sockets):
// each bus's latest SERVO frame, each drive's watchdog, latched errors,
// injected silence, and which drives apply their torque in a step.
//
// A drive drives (applies its bus's latest torque) when its bus's last SERVO
// said TORQUE, its watchdog has not tripped, it has no latched error, it is
// not silenced and the loop does not have the whole robot limp; otherwise it
// applies zero torque and its FEEDBACK says limp. Watchdog: a bus that had no
// SERVO frame for kCanWatchdogSteps consecutive steps (5 ms at 1 kHz, in
// lockstep 5 steps) trips it for all its drives (heartbeat LIMP, watchdog 1)
// until the next frame. Heartbeat state: ERROR (latched error bits), else LIMP
// (watchdog, or commanded TORQUE while the loop has the robot limp), else
// ACTIVE (driving), else IDLE (no frame yet, or its bus says LIMP).
#pragma once

#include "can_layout.hpp"

#include "exemplar/joint_command_t.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <utility>
#include <vector>

namespace exemplar::sim {

struct ServoCommand {
  uint8_t seq = 0;
  uint8_t mode = 0;                       // 0 LIMP, 1 TORQUE
  std::array<double, 4> torque{};         // N m, in the bus's slot order
};

enum class DriveState : uint8_t { Idle = 0, Active = 1, Limp = 2, Error = 3 };  // HEARTBEAT.state

struct DriveStatus {
  DriveState state = DriveState::Idle;
  bool watchdog = false;
  bool limp = true;       // applies no torque (FEEDBACK.limp)
  bool silent = false;    // injected: sends nothing
  uint32_t error_bits = 0;
  uint8_t last_seq = 0;   // of the last SERVO frame its bus applied
};

class CanDrives {
 public:
  explicit CanDrives(int watchdog_steps = kCanWatchdogSteps);

  // A SERVO frame taken for the coming step (lockstep: the step's own; real
  // time: the latest received).
  void servo(int bus, const ServoCommand& c);
  // The buses' latest frames as one joint_command_t (never-heard buses: 0 N m;
  // MODE_TORQUE if any bus says TORQUE, else MODE_LIMP).
  exemplar::joint_command_t command(int64_t step) const;
  // One physics step: each bus's watchdog from whether a frame came since the
  // last step, then the torques of the drives that do not drive are zeroed.
  // Returns their bits (bit j: joint j limp or in error).
  int32_t step(Eigen::VectorXd& tau, bool loop_limp);

  void latch_error(int joint, int bit);
  void clear_errors(int joint);
  void set_silent(int joint, bool silent);

  const DriveStatus& status(int joint) const { return drives_[static_cast<size_t>(joint)]; }
  bool bus_watchdog(int bus) const { return buses_[static_cast<size_t>(bus)].watchdog; }
  bool bus_heard(int bus) const { return buses_[static_cast<size_t>(bus)].heard; }
  // Watchdog changes of the last step(): (bus, tripped) pairs, for messages.
  std::vector<std::pair<int, bool>> take_watchdog_events();

 private:
  struct Bus {
    ServoCommand latest;
    bool heard = false;   // a frame ever
    bool fresh = false;   // a frame since the last step
    int missed = 0;       // consecutive steps without one
    bool watchdog = false;
  };
  void refresh();  // every drive's status from its bus and its own faults

  int watchdog_steps_;
  bool loop_limp_ = false;  // as of the last step
  std::array<Bus, kCanBuses> buses_{};
  std::array<DriveStatus, kCanJoints> drives_{};
  std::vector<std::pair<int, bool>> events_;
};

}  // namespace exemplar::sim
