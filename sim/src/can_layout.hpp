// The generated CAN protocol code (build/can, from can/exemplar.dbc; CMake
// target exemplar_can_c) for the simulator's C++: the C headers inside
// extern "C", and the layout's counts as C++ constants.
#pragma once

extern "C" {
#include "exemplar_can_layout.h"
}

namespace exemplar::sim {

inline constexpr int kCanBuses = static_cast<int>(EXEMPLAR_CAN_BUS_COUNT);
inline constexpr int kCanJoints = static_cast<int>(EXEMPLAR_CAN_JOINT_COUNT);
inline constexpr int kCanWatchdogSteps = static_cast<int>(EXEMPLAR_CAN_DRIVE_WATCHDOG_MS);  // at 1 kHz

// Joint index of a drive node id, or -1.
inline int can_joint_of_node(int node) {
  return node < 0 ? -1 : exemplar_can_joint_of_node(static_cast<uint32_t>(node));
}

}  // namespace exemplar::sim
