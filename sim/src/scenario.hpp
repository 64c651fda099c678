// Scenario files (JSON, format "exemplar-sim-scenario", version 1): what varies
// between simulated runs of one plan. Every key is optional; unknown keys are
// errors (a typo must not silently run the nominal case). Shape:
//   {"format": "exemplar-sim-scenario", "version": 1, "description": "...",
//    "box": {"offset_along": 0.0, "offset_across": 0.0, "yaw": 0.0, "theta": 0.0, "mass": 5.4},
//    "friction": {"hand_box": 0.5, "box_table": 6.0},
//    "vision": {"rate": 60, "latency": 0.020, "position_noise": 0.001, "angle_noise": 0.003},
//    "encoders": {"position_resolution": 9.587e-5, "velocity_resolution": 0.001},
//    "push": {"force": [0, 20, 0], "point": [0.15, 0.4], "lateral": 0.0, "time": 1.0, "duration": 0.1},
//    "contacts": {"arms_with_box": true},
//    "seed": 1}
// box: pivot moved along the tumble direction (plane_x) and across it (the
// tumble axis), m; yaw about up through the pivot and initial tilt about the
// pivot edge, rad; mass overrides the target's. push: a world force (N) at a
// point of the object's planar frame (the target's vertex coordinates) plus a
// lateral offset along the axis (m), from `time` for `duration` (s).
// contacts.arms_with_box false: only the hand spheres touch the box (the arms,
// torso and head pass through it), for plans whose arms would hit the box.
#pragma once

#include "box_body.hpp"

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <cstdint>
#include <optional>
#include <string>

namespace exemplar::sim {

struct VisionParams {
  double rate = 60;              // Hz
  double latency = 0.020;        // s, capture to publication
  double position_noise = 0.001; // m, standard deviation per axis
  double angle_noise = 0.003;    // rad, standard deviation per axis of a small rotation
};

struct EncoderParams {
  double position_resolution = 2 * 3.14159265358979323846 / 65536;  // rad per count (16 bits a turn)
  double velocity_resolution = 0.001;                               // rad/s
};

struct PushDisturbance {
  bool enabled = false;
  Eigen::Vector3d force = Eigen::Vector3d::Zero();  // N, world
  Eigen::Vector2d point = Eigen::Vector2d::Zero();  // object planar frame (target coordinates)
  double lateral = 0;                               // m along the tumble axis from the mid-plane
  double time = 0, duration = 0.1;                  // s
};

struct Scenario {
  std::string description;
  BoxPlacement box;
  std::optional<double> box_mass;
  std::optional<double> mu_hand_box, mu_box_table;
  VisionParams vision;
  EncoderParams encoders;
  PushDisturbance push;
  bool arms_with_box = true;
  uint64_t seed = 1;
};

// Throws std::runtime_error "scenario 'PATH': FIELD: what" on bad input.
Scenario load_scenario(const std::string& path);
// The file's text, already read: `where` is "scenario 'PATH'".
Scenario parse_scenario_text(const std::string& text, const std::string& where);
Scenario parse_scenario(const nlohmann::json& doc, const std::string& where = "scenario");

}  // namespace exemplar::sim
