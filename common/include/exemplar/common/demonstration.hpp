// The demonstration and target files (docs/demonstration-format.md): one human
// demonstration of a tumble (object, its rotation about the pivot over time,
// the hand contacts and when each is active) and the new object to adapt it to.
#pragma once

#include "exemplar/common/json_fields.hpp"
#include "exemplar/common/object.hpp"

#include <optional>
#include <string>
#include <vector>

namespace exemplar {

struct Body {
  Object shape;
  double mass = 0;   // kg
  double depth = 0;  // m, extent along the tumble axis
};

struct DemoContact {
  std::string name;
  int hand = 0;        // 0 right, 1 left
  int edge = 0;
  double u = 0;
  double lateral = 0;  // m along the tumble axis from the object's mid-plane
  double t_on = 0, t_off = 0;  // s, active interval
};

struct Demonstration {
  Body object;
  double capture_rate = 0;         // Hz
  std::vector<double> t, theta;    // s, rad (rotation about the pivot, CCW)
  std::vector<DemoContact> contacts;
  double mu_hand = 0.5, mu_ground = 6.0;
  std::vector<std::string> joint_names;  // optional demonstrator joints
  double joint_rate = 0;
  std::vector<std::vector<double>> joint_q;
};

struct Target {
  Body object;
  std::optional<double> mu_hand, mu_ground;
};

// Both throw InputError naming the field ("trajectory.theta[12]", ...).
Demonstration parse_demonstration(const Json& doc);
Target parse_target(const Json& doc);

}  // namespace exemplar
