// The plan table: the one binary file the offline planner hands to the firmware
// (layout, reason codes and quantisation rule in docs/plan-format.md, the single
// reference). Writer, validating reader, channel layouts and `inspect` text.
#pragma once

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

namespace exemplar {

// ---- format constants (docs/plan-format.md, "Constants") ----
constexpr uint32_t kPlanMagic = 0x4C505845u;  // bytes "EXPL"
constexpr uint16_t kPlanVersion = 1;
constexpr size_t kPlanFixedHeaderBytes = 96;
constexpr size_t kPlanJointRecordBytes = 24;    // lower, upper, velocity, effort, kp, kd
constexpr size_t kPlanChannelRecordBytes = 16;  // kind, index, unit, reserved, scale, offset
constexpr size_t kPlanRobotNameBytes = 32;
constexpr size_t kPlanMaxJoints = 64;
constexpr size_t kPlanMaxChannels = 512;
constexpr int16_t kPlanRawMax = 32767;  // raw samples lie in [-32767, 32767]; -32768 is refused

// Validation failures; the numbers are part of the format (firmware logs the same codes).
enum class PlanReason : uint8_t {
  Ok = 0,
  BadMagic = 1,
  UnsupportedVersion = 2,
  SizeMismatch = 3,  // truncated, padded, or sizes/offsets inconsistent
  CrcMismatch = 4,
  RobotMismatch = 5,
  BadJointCount = 6,
  BadChannelLayout = 7,
  NonFinite = 8,  // NaN or inf in a header float (when writing: also in a sample)
  ValueOutsideLimits = 9,
  BadField = 10,  // a reserved field or padding not zero, bad name, zero period, bad limits/gains
};
const char* plan_reason_name(PlanReason r);  // "crc_mismatch", ...

class PlanFormatError : public std::runtime_error {
 public:
  PlanFormatError(PlanReason reason, const std::string& what);
  PlanReason reason() const { return reason_; }

 private:
  PlanReason reason_;
};

// Channel kinds (ids in docs/plan-format.md). Each kind has one unit.
enum class ChannelKind : uint16_t {
  Q = 1,                 // q[j], rad
  Qd = 2,                // qd[j], rad/s
  TauId = 3,             // tau_id[j], N m (inverse dynamics)
  TauContact = 4,        // tau_contact[j], N m (J^T f of the contact forces)
  BoxTheta = 5,          // box_theta[0], rad (rotation about the pivot)
  BoxThetad = 6,         // box_thetad[0], rad/s
  HandForce = 7,         // hand_force[h*3+axis], N, world frame, h=0 right, 1 left
  BoxTorque = 8,         // box_torque[0], N m (hand forces about the pivot)
  ForceTorqueRatio = 9,  // force_torque_ratio[h], N per N m
  ContactActive = 10,    // contact_active[h], 0/1 (scale 1, offset 0)
};
enum class UnitCode : uint16_t { None = 0, Rad = 1, RadPerS = 2, NewtonMetre = 3, Newton = 4, NewtonPerNewtonMetre = 5 };

const char* channel_kind_name(uint16_t kind);  // "q", ...; nullptr for an unknown id
UnitCode channel_kind_unit(uint16_t kind);
const char* unit_name(UnitCode unit);  // "rad", "rad/s", "N m", "N", "N/(N m)", "1"

struct PlanChannel {
  uint16_t kind = 0;   // a ChannelKind
  uint16_t index = 0;  // index within the kind
  // Quantisation: value = offset + scale * raw. scale 0 on input to encode_plan means
  // "choose from the data"; decode_plan fills both.
  float scale = 0.0f;
  float offset = 0.0f;
};
std::string channel_name(const PlanChannel& c);  // "q[3]", "box_theta[0]"

// q, qd, tau_id, tau_contact (each joints wide), box_theta, box_thetad, hand_force[6],
// box_torque, force_torque_ratio[2], contact_active[2]: 4*joints + 13 channels.
std::vector<PlanChannel> standard_layout(size_t joints);
// Bytes of a table with this many joints, channels and samples.
size_t plan_size(size_t joints, size_t channels, size_t samples);

struct PlanTable {
  std::string robot_name;       // printable ASCII, 1..31 characters
  uint32_t robot_identity = 0;  // CRC-32 of the URDF file's bytes (plan_crc32)
  uint32_t period_us = 10000;   // sample k is at t = k * period_us
  // Per joint (all the same length, the joint count): limits and joint PD gains.
  std::vector<float> lower, upper, velocity, effort;  // rad, rad, rad/s, N m
  std::vector<float> kp, kd;                          // N m/rad, N m s/rad
  float box_kp = 0.0f, box_kd = 0.0f;                 // box servo (Fig 11)
  std::vector<PlanChannel> channels;
  Eigen::MatrixXd samples;  // rows = samples, cols = channels, SI units

  size_t joint_count() const { return lower.size(); }
};

// Serialises a table. Channels with scale 0 get scale/offset from their data's range
// so that [-32767, 32767] is used (docs: "Quantisation"); given ones are kept. Each
// channel's maximum |x - decoded(x)| goes to quant_error (<= scale/2). Throws
// PlanFormatError for anything decode_plan would refuse (NaN samples: NonFinite).
std::vector<uint8_t> encode_plan(const PlanTable& plan, std::vector<double>* quant_error = nullptr);

// Validates in the firmware's order and decodes; throws PlanFormatError.
// expected_identity / expected_joints 0: not checked.
PlanTable decode_plan(const std::vector<uint8_t>& bytes, uint32_t expected_identity = 0,
                      size_t expected_joints = 0);
PlanTable decode_plan(const uint8_t* data, size_t size, uint32_t expected_identity = 0,
                      size_t expected_joints = 0);

// Non-throwing validation: the reason (Ok if valid) and a message.
struct PlanCheck {
  PlanReason reason = PlanReason::Ok;
  std::string message;
  bool ok() const { return reason == PlanReason::Ok; }
};
PlanCheck check_plan(const std::vector<uint8_t>& bytes, uint32_t expected_identity = 0,
                     size_t expected_joints = 0);

// Text: header fields, the checks (failing one named), joint and channel tables with
// each channel's first/min/max/last value and quantisation error bound. Never throws;
// a broken file shows as much of the header as can be read.
// csv: one row per sample, "t_s" then every channel by name, values %.17g (exact
// doubles); throws PlanFormatError for an invalid table.
// expected_identity / expected_joints 0: not checked (as decode_plan); `inspect --robot`
// gives both, so that it refuses what the firmware for that robot refuses, for the same reason.
std::string inspect_plan(const std::vector<uint8_t>& bytes, bool csv, uint32_t expected_identity = 0,
                         size_t expected_joints = 0);

// CRC-32 (IEEE 802.3, zlib's crc32): the table's trailer and the robot identity.
uint32_t plan_crc32(const uint8_t* data, size_t size);
uint32_t file_crc32(const std::string& path);  // throws std::runtime_error if unreadable

std::vector<uint8_t> read_plan_file(const std::string& path);  // throws std::runtime_error
void write_plan_file(const std::string& path, const std::vector<uint8_t>& bytes);

}  // namespace exemplar
