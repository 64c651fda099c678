// The simulated CAN drives without sockets: watchdog (5 steps), errors and
// CLEAR_ERRORS, silence, the command made of the buses' SERVO frames; the
// frames packed for the firmware decode back to what went in; incoming frames
// are classified (bad length, unknown id, wrong bus); --can-fault parses.
#include "can_drives.hpp"
#include "can_faults.hpp"
#include "can_frames.hpp"

#include <gtest/gtest.h>

#include <stdexcept>

using namespace exemplar::sim;

namespace {

ServoCommand torque_cmd(uint8_t seq, double tau) {
  ServoCommand c;
  c.seq = seq;
  c.mode = 1;
  c.torque.fill(tau);
  return c;
}

void all_buses(CanDrives& d, uint8_t seq, double tau, int except = -1) {
  for (int b = 0; b < kCanBuses; ++b)
    if (b != except) d.servo(b, torque_cmd(seq, tau));
}

}  // namespace

TEST(CanDrives, IdleUntilTheFirstTorqueFrameThenActive) {
  CanDrives d;
  Eigen::VectorXd tau = Eigen::VectorXd::Constant(kCanJoints, 1.0);
  EXPECT_EQ(d.step(tau, false), (1 << kCanJoints) - 1);  // nothing heard: every drive limp
  EXPECT_EQ(tau.norm(), 0.0);
  EXPECT_EQ(d.status(0).state, DriveState::Idle);
  all_buses(d, 1, 2.0);
  const exemplar::joint_command_t c = d.command(1);
  EXPECT_EQ(c.mode, int{c.MODE_TORQUE});
  EXPECT_EQ(c.num_joints, kCanJoints);
  tau = Eigen::VectorXd::Constant(kCanJoints, 2.0);
  EXPECT_EQ(d.step(tau, false), 0);
  EXPECT_EQ(tau(16), 2.0);
  EXPECT_EQ(d.status(16).state, DriveState::Active);
  EXPECT_EQ(d.status(16).last_seq, 1);
}

TEST(CanDrives, WatchdogTripsAfterFiveStepsWithoutFramesOnlyOnThatBus) {
  CanDrives d;
  Eigen::VectorXd tau(kCanJoints);
  all_buses(d, 0, 1.0);
  tau.setOnes();
  d.step(tau, false);
  const int bus = EXEMPLAR_CAN_BUS_R_FOREARM;  // joints 6..9
  for (int k = 1; k <= 4; ++k) {
    all_buses(d, static_cast<uint8_t>(k), 1.0, bus);
    tau.setOnes();
    EXPECT_EQ(d.step(tau, false), 0) << "step " << k << ": the drives hold their last torque";
    EXPECT_EQ(tau(6), 1.0);
  }
  all_buses(d, 5, 1.0, bus);
  tau.setOnes();
  EXPECT_EQ(d.step(tau, false), 0b1111 << 6) << "the 5th step without a frame trips the watchdog";
  EXPECT_EQ(tau(6), 0.0);
  EXPECT_EQ(tau(5), 1.0);
  EXPECT_TRUE(d.status(7).watchdog);
  EXPECT_EQ(d.status(7).state, DriveState::Limp);
  EXPECT_FALSE(d.status(5).watchdog);
  auto ev = d.take_watchdog_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0], std::make_pair(bus, true));
  all_buses(d, 6, 1.0);
  tau.setOnes();
  EXPECT_EQ(d.step(tau, false), 0) << "one frame clears it";
  EXPECT_EQ(d.status(7).state, DriveState::Active);
  EXPECT_FALSE(d.status(7).watchdog);
  ev = d.take_watchdog_events();
  ASSERT_EQ(ev.size(), 1u);
  EXPECT_EQ(ev[0], std::make_pair(bus, false));
}

TEST(CanDrives, LatchedErrorDisablesTheDriveUntilClearErrors) {
  CanDrives d;
  Eigen::VectorXd tau(kCanJoints);
  all_buses(d, 0, 1.0);
  d.latch_error(7, 2);
  tau.setOnes();
  EXPECT_EQ(d.step(tau, false), 1 << 7);
  EXPECT_EQ(d.status(7).state, DriveState::Error);
  EXPECT_EQ(d.status(7).error_bits, 4u);
  EXPECT_TRUE(d.status(7).limp);
  d.clear_errors(7);
  all_buses(d, 1, 1.0);
  tau.setOnes();
  EXPECT_EQ(d.step(tau, false), 0);
  EXPECT_EQ(d.status(7).state, DriveState::Active);
}

TEST(CanDrives, SilentDriveAndLimpModeApplyNoTorque) {
  CanDrives d;
  Eigen::VectorXd tau(kCanJoints);
  all_buses(d, 0, 1.0);
  ServoCommand limp;
  limp.mode = 0;
  d.servo(EXEMPLAR_CAN_BUS_TORSO, limp);
  d.set_silent(16, true);
  tau.setOnes();
  EXPECT_EQ(d.step(tau, false), 0b111 | (1 << 16));
  EXPECT_EQ(d.status(0).state, DriveState::Idle);
  EXPECT_EQ(d.command(0).torque[0], 0.0f);
  tau.setOnes();
  EXPECT_EQ(d.step(tau, true), (1 << kCanJoints) - 1) << "the loop's limp wins";
}

TEST(CanFrames, FeedbackHeartbeatAndBoxStateDecodeToWhatWentIn) {
  const TxFrame f = feedback_frame(7, 200, true, false, 1.2345678, -3.21, 7.5);
  EXPECT_EQ(f.id, EXEMPLAR_CAN_ID(8u, EXEMPLAR_CAN_CMD_FEEDBACK));  // joint 7's drive is node 8
  // the id rule itself, against the value the DBC documents: BO_ 265 R_WRIST_YAW_FEEDBACK
  EXPECT_EQ(EXEMPLAR_CAN_ID(8u, EXEMPLAR_CAN_CMD_FEEDBACK), 0x109u);
  EXPECT_EQ(f.id, static_cast<uint32_t>(EXEMPLAR_CAN_R_WRIST_YAW_FEEDBACK_FRAME_ID));
  ASSERT_EQ(f.len, EXEMPLAR_CAN_FEEDBACK_LENGTH);
  exemplar_can_feedback_t m{};
  ASSERT_EQ(exemplar_can_feedback_unpack(&m, f.data, f.len), 0);
  EXPECT_EQ(m.seq, 200);
  EXPECT_EQ(m.limp, 1);
  EXPECT_NEAR(exemplar_can_feedback_position_decode(m.position), 1.2345678, 1e-6);
  EXPECT_NEAR(exemplar_can_feedback_velocity_decode(m.velocity), -3.21, 5e-4);
  EXPECT_NEAR(exemplar_can_feedback_torque_decode(m.torque), 7.5, 2.5e-3);
  const TxFrame sat = feedback_frame(0, 0, false, false, 9.0, -99.0, 500.0);  // clamped, not wrapped
  ASSERT_EQ(exemplar_can_feedback_unpack(&m, sat.data, sat.len), 0);
  EXPECT_GT(exemplar_can_feedback_position_decode(m.position), 4.19);
  EXPECT_LT(exemplar_can_feedback_velocity_decode(m.velocity), -32.7);
  EXPECT_GT(exemplar_can_feedback_torque_decode(m.torque), 163.8);

  DriveStatus s;
  s.state = DriveState::Limp;
  s.watchdog = true;
  s.error_bits = 0x41;
  s.last_seq = 9;
  const TxFrame h = heartbeat_frame(16, s, 77);
  EXPECT_EQ(h.id, EXEMPLAR_CAN_ID(17u, EXEMPLAR_CAN_CMD_HEARTBEAT));
  exemplar_can_heartbeat_t hb{};
  ASSERT_EQ(exemplar_can_heartbeat_unpack(&hb, h.data, h.len), 0);
  EXPECT_EQ(hb.state, 2);
  EXPECT_EQ(hb.watchdog, 1);
  EXPECT_EQ(hb.error_bits, 0x41u);
  EXPECT_EQ(hb.counter, 77);
  EXPECT_EQ(hb.last_seq, 9);

  exemplar::box_state_t b{};
  b.utime = 1020000;
  b.capture_utime = 1000000;
  b.valid = true;
  b.position[0] = 0.45;
  b.position[1] = -0.1;
  b.position[2] = 0.8;
  b.quaternion[0] = 1;
  b.theta = 0.25f;
  const TxFrame bs = box_state_frame(b, 3);
  exemplar_can_box_state_t m2{};
  ASSERT_EQ(bs.len, EXEMPLAR_CAN_BOX_STATE_LENGTH);
  ASSERT_EQ(exemplar_can_box_state_unpack(&m2, bs.data, bs.len), 0);
  EXPECT_NEAR(exemplar_can_box_state_capture_age_decode(m2.capture_age), 0.020, 1e-9);
  EXPECT_NEAR(exemplar_can_box_state_position_y_decode(m2.position_y), -0.1, 1e-4);
  EXPECT_NEAR(exemplar_can_box_state_theta_decode(m2.theta), 0.25, 1e-6);
  EXPECT_NEAR(exemplar_can_box_state_quat_w_decode(m2.quat_w), 1.0, 1e-4);
}

TEST(CanFrames, IncomingFramesAreClassified) {
  uint8_t data[64] = {};
  const int16_t raw[4] = {200, -200, 0, 1};  // 1 N m, -1 N m, 0, 0.005
  ASSERT_EQ(exemplar_can_servo_pack(2, 17, 1, raw, data, sizeof data), 12);
  RxFrame r = classify(EXEMPLAR_CAN_SERVO_R_FOREARM_FRAME_ID, data, 12, 2);
  ASSERT_EQ(r.kind, RxFrame::Kind::Servo);
  EXPECT_EQ(r.bus, 2);
  EXPECT_EQ(r.servo.seq, 17);
  EXPECT_DOUBLE_EQ(r.servo.torque[0], 1.0);
  EXPECT_DOUBLE_EQ(r.servo.torque[1], -1.0);
  EXPECT_EQ(classify(EXEMPLAR_CAN_SERVO_R_FOREARM_FRAME_ID, data, 8, 2).kind, RxFrame::Kind::BadLength);
  EXPECT_EQ(classify(EXEMPLAR_CAN_SERVO_R_FOREARM_FRAME_ID, data, 12, 1).kind, RxFrame::Kind::WrongBus);
  EXPECT_EQ(classify(0x006, data, 8, 0).kind, RxFrame::Kind::UnknownId);          // node 0, no such SERVO
  // the cmd no frame kind has (all cmd bits set: test_can_dbc.py keeps it unused)
  EXPECT_EQ(classify(EXEMPLAR_CAN_ID(1u, EXEMPLAR_CAN_CMD_MASK), data, 8, 0).kind, RxFrame::Kind::UnknownId);
  data[1] = 7;  // mode 7
  EXPECT_EQ(classify(EXEMPLAR_CAN_SERVO_R_FOREARM_FRAME_ID, data, 12, 2).kind, RxFrame::Kind::BadValue);
  const uint8_t clear = 1;
  r = classify(EXEMPLAR_CAN_L_WRIST_ROLL_REQUEST_FRAME_ID, &clear, 1, 4);
  EXPECT_EQ(r.kind, RxFrame::Kind::ClearErrors);
  EXPECT_EQ(r.joint, 16);
  EXPECT_EQ(classify(EXEMPLAR_CAN_L_WRIST_ROLL_REQUEST_FRAME_ID, &clear, 2, 4).kind, RxFrame::Kind::BadLength);
  EXPECT_EQ(classify(EXEMPLAR_CAN_FW_HEARTBEAT_FRAME_ID, data, 8, 3).kind, RxFrame::Kind::FwHeartbeat);
}

TEST(CanFaults, ParsesTheThreeKindsAndRefusesNonsense) {
  CanFault f = parse_can_fault("drive_silent:7@0.5");
  EXPECT_EQ(f.kind, CanFault::Kind::DriveSilent);
  EXPECT_EQ(f.node, 7);
  EXPECT_DOUBLE_EQ(f.time, 0.5);
  EXPECT_LT(f.duration, 0);
  f = parse_can_fault("drive_silent:17@1+0.25");
  EXPECT_DOUBLE_EQ(f.duration, 0.25);
  f = parse_can_fault("drive_error:8:2@0.3");
  EXPECT_EQ(f.kind, CanFault::Kind::DriveError);
  EXPECT_EQ(f.node, 8);
  EXPECT_EQ(f.bit, 2);
  f = parse_can_fault("bad_frames@0.2");
  EXPECT_EQ(f.kind, CanFault::Kind::BadFrames);
  EXPECT_EQ(f.count, 1);
  EXPECT_EQ(parse_can_fault("bad_frames:3@0").count, 3);
  for (const char* bad : {"drive_silent:0@1", "drive_silent:18@1", "drive_silent:3", "drive_error:3@1",
                          "drive_error:3:32@1", "bad_frames:0@1", "nonsense@1", "drive_silent:3@-1", "drive_silent:x@1"})
    EXPECT_THROW(parse_can_fault(bad), std::invalid_argument) << bad;
}
