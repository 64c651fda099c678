// can_frames: pack the drives' and vision's frames, classify what arrives.
#include "can_frames.hpp"

#include <linux/can.h>

#include <algorithm>
#include <cmath>

namespace exemplar::sim {
namespace {

// The DBC's signal ranges (can/exemplar.dbc): encode does not saturate.
double clamp(double v, double lo, double hi) { return std::isfinite(v) ? std::min(hi, std::max(lo, v)) : 0.0; }
constexpr double kPosMax = EXEMPLAR_CAN_FEEDBACK_POSITION_MAX, kVelMax = EXEMPLAR_CAN_FEEDBACK_VELOCITY_MAX,
                 kTorqueMax = EXEMPLAR_CAN_FEEDBACK_TORQUE_MAX, kThetaMax = EXEMPLAR_CAN_BOX_STATE_THETA_MAX,
                 kPosMMax = EXEMPLAR_CAN_BOX_STATE_POSITION_X_MAX;
constexpr double kAgeMax = EXEMPLAR_CAN_BOX_STATE_CAPTURE_AGE_MAX, kQuatMax = EXEMPLAR_CAN_BOX_STATE_QUAT_W_MAX;

uint32_t cmd_id(int node, uint32_t cmd) { return EXEMPLAR_CAN_ID(static_cast<uint32_t>(node), cmd); }

}  // namespace

TxFrame feedback_frame(int joint, uint8_t seq, bool limp, bool error, double position, double velocity, double torque) {
  exemplar_can_feedback_t m{};
  m.seq = seq;
  m.limp = limp ? 1 : 0;
  m.error = error ? 1 : 0;
  m.position = exemplar_can_feedback_position_encode(clamp(position, -kPosMax, kPosMax));
  m.velocity = exemplar_can_feedback_velocity_encode(clamp(velocity, -kVelMax, kVelMax));
  m.torque = exemplar_can_feedback_torque_encode(clamp(torque, -kTorqueMax, kTorqueMax));
  TxFrame f;
  f.id = cmd_id(exemplar_can_joints[joint].node_id, EXEMPLAR_CAN_CMD_FEEDBACK);
  f.len = static_cast<uint8_t>(exemplar_can_feedback_pack(f.data, &m, sizeof f.data));
  return f;
}

TxFrame heartbeat_frame(int joint, const DriveStatus& s, uint8_t counter) {
  exemplar_can_heartbeat_t m{};
  m.state = static_cast<uint8_t>(s.state);
  m.watchdog = s.watchdog ? 1 : 0;
  m.error_bits = s.error_bits;
  m.counter = counter;
  m.last_seq = s.last_seq;
  TxFrame f;
  f.id = cmd_id(exemplar_can_joints[joint].node_id, EXEMPLAR_CAN_CMD_HEARTBEAT);
  f.len = static_cast<uint8_t>(exemplar_can_heartbeat_pack(f.data, &m, sizeof f.data));
  return f;
}

TxFrame box_state_frame(const exemplar::box_state_t& b, uint8_t seq) {
  exemplar_can_box_state_t m{};
  m.seq = seq;
  m.valid = b.valid ? 1 : 0;
  m.capture_age = exemplar_can_box_state_capture_age_encode(clamp(1e-6 * static_cast<double>(b.utime - b.capture_utime), 0, kAgeMax));
  m.theta = exemplar_can_box_state_theta_encode(clamp(b.theta, -kThetaMax, kThetaMax));
  m.position_x = exemplar_can_box_state_position_x_encode(clamp(b.position[0], -kPosMMax, kPosMMax));
  m.position_y = exemplar_can_box_state_position_y_encode(clamp(b.position[1], -kPosMMax, kPosMMax));
  m.position_z = exemplar_can_box_state_position_z_encode(clamp(b.position[2], -kPosMMax, kPosMMax));
  m.quat_w = exemplar_can_box_state_quat_w_encode(clamp(b.quaternion[0], -kQuatMax, kQuatMax));
  m.quat_x = exemplar_can_box_state_quat_x_encode(clamp(b.quaternion[1], -kQuatMax, kQuatMax));
  m.quat_y = exemplar_can_box_state_quat_y_encode(clamp(b.quaternion[2], -kQuatMax, kQuatMax));
  m.quat_z = exemplar_can_box_state_quat_z_encode(clamp(b.quaternion[3], -kQuatMax, kQuatMax));
  TxFrame f;
  f.id = EXEMPLAR_CAN_BOX_STATE_FRAME_ID;
  f.len = static_cast<uint8_t>(exemplar_can_box_state_pack(f.data, &m, sizeof f.data));
  return f;
}

TxFrame vision_heartbeat_frame(uint8_t counter) {
  exemplar_can_vision_heartbeat_t m{};
  m.state = EXEMPLAR_CAN_VISION_HEARTBEAT_STATE_TRACKING_CHOICE;
  m.error_bits = 0;
  m.counter = counter;
  TxFrame f;
  f.id = EXEMPLAR_CAN_VISION_HEARTBEAT_FRAME_ID;
  f.len = static_cast<uint8_t>(exemplar_can_vision_heartbeat_pack(f.data, &m, sizeof f.data));
  return f;
}

RxFrame classify(uint32_t can_id, const uint8_t* data, uint8_t len, int bus) {
  RxFrame r;
  const uint32_t node = EXEMPLAR_CAN_NODE_OF(can_id), cmd = EXEMPLAR_CAN_CMD_OF(can_id);
  if (can_id & (CAN_EFF_FLAG | CAN_RTR_FLAG)) return r;  // not ours: unknown
  if (node == EXEMPLAR_CAN_NODE_FW_SERVO) {
    if (cmd < 1 || cmd > EXEMPLAR_CAN_BUS_COUNT) return r;
    r.bus = static_cast<int>(cmd) - 1;
    const exemplar_can_bus& b = exemplar_can_buses[r.bus];
    if (r.bus != bus) {
      r.kind = RxFrame::Kind::WrongBus;
      return r;
    }
    if (len != b.servo_length) {
      r.kind = RxFrame::Kind::BadLength;
      return r;
    }
    int16_t raw[EXEMPLAR_CAN_SERVO_MAX_JOINTS] = {};
    if (exemplar_can_servo_unpack(static_cast<unsigned>(bus), data, len, &r.servo.seq, &r.servo.mode, raw) != 0 ||
        r.servo.mode > EXEMPLAR_CAN_SERVO_TORSO_MODE_TORQUE_CHOICE) {
      r.kind = RxFrame::Kind::BadValue;
      return r;
    }
    for (unsigned s = 0; s < b.joint_count; ++s) r.servo.torque[s] = exemplar_can_feedback_torque_decode(raw[s]);
    r.kind = RxFrame::Kind::Servo;
    return r;
  }
  if (can_id == EXEMPLAR_CAN_FW_HEARTBEAT_FRAME_ID) {
    if (len != EXEMPLAR_CAN_FW_HEARTBEAT_LENGTH) {
      r.kind = RxFrame::Kind::BadLength;
      return r;
    }
    exemplar_can_fw_heartbeat_t m{};
    exemplar_can_fw_heartbeat_unpack(&m, data, len);
    r.fw_state = m.state;
    r.kind = RxFrame::Kind::FwHeartbeat;
    return r;
  }
  const int joint = can_joint_of_node(static_cast<int>(node));
  if (joint >= 0 && cmd == EXEMPLAR_CAN_CMD_REQUEST) {
    r.joint = joint;
    if (exemplar_can_joints[joint].bus != bus) {
      r.kind = RxFrame::Kind::WrongBus;
      return r;
    }
    if (len != EXEMPLAR_CAN_REQUEST_LENGTH) {
      r.kind = RxFrame::Kind::BadLength;
      return r;
    }
    exemplar_can_request_t m{};
    exemplar_can_request_unpack(&m, data, len);
    r.kind = m.request == EXEMPLAR_CAN_WAIST_YAW_REQUEST_REQUEST_CLEAR_ERRORS_CHOICE ? RxFrame::Kind::ClearErrors
             : m.request == EXEMPLAR_CAN_WAIST_YAW_REQUEST_REQUEST_NONE_CHOICE       ? RxFrame::Kind::RequestNone
                                                                                     : RxFrame::Kind::BadValue;
    return r;
  }
  return r;  // an id the drives do not take
}

}  // namespace exemplar::sim
