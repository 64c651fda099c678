// The simulator's CAN frames, packed and unpacked with the code generated from
// can/exemplar.dbc (no sockets here): what the drives and the vision node send
// (FEEDBACK, HEARTBEAT, BOX_STATE, VISION_HEARTBEAT) and what they receive
// (SERVO_<BUS>, REQUEST, FW_HEARTBEAT), with every incoming frame classified:
// taken, or counted as a bad length, an unknown id, a frame on the wrong bus
// or a bad value. Values are clamped to their signals' ranges before encoding.
#pragma once

#include "can_drives.hpp"

#include "exemplar/box_state_t.hpp"

#include <cstdint>

namespace exemplar::sim {

struct TxFrame {
  uint32_t id = 0;
  uint8_t len = 0;
  uint8_t data[64] = {};
};

// <JOINT>_FEEDBACK of joint j: seq, limp, error, position, velocity, torque.
TxFrame feedback_frame(int joint, uint8_t seq, bool limp, bool error, double position, double velocity, double torque);
// <JOINT>_HEARTBEAT of joint j.
TxFrame heartbeat_frame(int joint, const DriveStatus& s, uint8_t counter);
// BOX_STATE from a box_state_t; capture_age = utime - capture_utime.
TxFrame box_state_frame(const exemplar::box_state_t& b, uint8_t seq);
TxFrame vision_heartbeat_frame(uint8_t counter);

struct RxFrame {
  enum class Kind { Servo, ClearErrors, RequestNone, FwHeartbeat, BadLength, UnknownId, WrongBus, BadValue };
  Kind kind = Kind::UnknownId;
  int bus = -1;    // Servo: its bus
  int joint = -1;  // requests: the drive's joint
  ServoCommand servo;
  uint8_t fw_state = 0;
};

// Classifies a frame received on bus `bus` (interface index).
RxFrame classify(uint32_t can_id, const uint8_t* data, uint8_t len, int bus);

}  // namespace exemplar::sim
