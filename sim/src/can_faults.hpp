// Fault injection of the simulated CAN nodes (--can-fault SPEC, repeatable),
// for the firmware's bus-fault tests. Times are simulated seconds.
//   drive_silent:NODE@T[+D]  drive NODE (1..17) stops sending anything (FEEDBACK,
//                            HEARTBEAT) and applies no torque from T on (for D s,
//                            then it is back; default: for good)
//   drive_error:NODE:BIT@T   drive NODE latches error bit BIT (0..31; 0 over-current
//                            ... 7 internal, can/README.md) at T: heartbeat state
//                            ERROR, FEEDBACK error = 1, no torque, until a
//                            REQUEST CLEAR_ERRORS
//   bad_frames[:N]@T         at T (and the N-1 steps after it, default N = 1), on
//                            every bus, before that step's FEEDBACK: the bus's first
//                            drive's FEEDBACK id with 5 bytes (bad length) and its
//                            unused id node << 5 | 0x1F (unknown id), 8 bytes
#pragma once

#include <string>
#include <vector>

namespace exemplar::sim {

struct CanFault {
  enum class Kind { DriveSilent, DriveError, BadFrames };
  Kind kind = Kind::DriveSilent;
  int node = 0;           // DriveSilent, DriveError
  int bit = 0;            // DriveError
  int count = 1;          // BadFrames: steps
  double time = 0;        // s, simulated
  double duration = -1;   // DriveSilent: s; < 0 for good
};

// Parses one SPEC; throws std::invalid_argument with what is wrong.
CanFault parse_can_fault(const std::string& spec);
std::string describe(const CanFault& f);

}  // namespace exemplar::sim
