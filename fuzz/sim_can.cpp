// Fuzz harness: the simulator's CAN frame decoding (sim/src/can_frames.cpp
// classify(), over the DBC-generated unpack code of build-fuzz/can/) and the
// drive state machines the frames feed (sim/src/can_drives.cpp), as
// CanTransport::handle uses them (no sockets).
//
// Input: records [ctl][node][cmd][len][len data bytes] (a frame on bus
// ctl % 5, flags in the id when ctl & 0x80) or, when ctl >= 0xF0, one physics
// step of the drives (loop limp when ctl & 1) or a latched drive error
// (ctl & 2).
// Invariants: classify never reads past len; a frame it takes as Servo came
// on its own bus with the SERVO length, mode LIMP or TORQUE and finite
// torques within the signal's range; a REQUEST names a real joint; the drives'
// command has 17 joints and finite torques; a step zeroes exactly the limp
// drives' torques.
#include "can_drives.hpp"
#include "can_frames.hpp"

#include <linux/can.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <memory>

extern "C" {
#include "fuzz_input.h"
}

#define FZ_CHECK(cond)                                                                   \
  do {                                                                                   \
    if (!(cond)) {                                                                       \
      std::fprintf(stderr, "%s:%d: invariant broken: %s\n", __FILE__, __LINE__, #cond); \
      std::abort();                                                                      \
    }                                                                                    \
  } while (0)

using namespace exemplar::sim;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  fz_in_t in{data, size};
  CanDrives drives;
  int records = 0;
  while (fz_left(&in) && records++ < 4096) {
    const uint8_t ctl = fz_u8(&in);
    if (ctl >= 0xF0) {
      if (ctl & 2) {
        drives.latch_error(fz_u8(&in) % kCanJoints, fz_u8(&in) % 32);
        continue;
      }
      Eigen::VectorXd tau = Eigen::VectorXd::Constant(kCanJoints, 1.0);
      const int32_t mask = drives.step(tau, (ctl & 1) != 0);
      for (int j = 0; j < kCanJoints; ++j) {
        FZ_CHECK(((mask >> j) & 1) == (drives.status(j).limp ? 1 : 0));
        FZ_CHECK(tau(j) == (drives.status(j).limp ? 0.0 : 1.0));
      }
      const exemplar::joint_command_t c = drives.command(0);
      FZ_CHECK(c.num_joints == kCanJoints);
      for (int j = 0; j < kCanJoints; ++j) FZ_CHECK(std::isfinite(c.torque[j]));
      (void)drives.take_watchdog_events();
      continue;
    }
    const int bus = ctl % kCanBuses;
    uint32_t id = EXEMPLAR_CAN_ID(fz_u8(&in) & 0x3Fu, fz_u8(&in) & EXEMPLAR_CAN_CMD_MASK);
    if (ctl & 0x80) id |= (ctl & 0x40) ? CAN_EFF_FLAG : CAN_RTR_FLAG;
    uint8_t len = fz_u8(&in);
    len = len > 64 ? 64 : len;
    // exactly len bytes on the heap, so that ASan sees a read past the frame's length
    std::unique_ptr<uint8_t[]> frame(new uint8_t[len ? len : 1]);
    fz_bytes(&in, frame.get(), len);
    const RxFrame r = classify(id, frame.get(), len, bus);
    switch (r.kind) {
      case RxFrame::Kind::Servo: {
        FZ_CHECK(r.bus == bus && len == exemplar_can_buses[bus].servo_length);
        FZ_CHECK(r.servo.mode <= EXEMPLAR_CAN_SERVO_TORSO_MODE_TORQUE_CHOICE);
        for (unsigned s = 0; s < exemplar_can_buses[bus].joint_count; ++s)
          FZ_CHECK(std::isfinite(r.servo.torque[s]) && r.servo.torque[s] >= EXEMPLAR_CAN_SERVO_TORQUE_MIN - 1e-9 &&
                   r.servo.torque[s] <= EXEMPLAR_CAN_SERVO_TORQUE_MAX + 1e-9);
        drives.servo(bus, r.servo);
        break;
      }
      case RxFrame::Kind::ClearErrors:
        FZ_CHECK(r.joint >= 0 && r.joint < kCanJoints && exemplar_can_joints[r.joint].bus == bus);
        drives.clear_errors(r.joint);
        FZ_CHECK(drives.status(r.joint).error_bits == 0);
        break;
      case RxFrame::Kind::RequestNone:
        FZ_CHECK(r.joint >= 0 && r.joint < kCanJoints);
        break;
      default: break;
    }
  }
  return 0;
}
