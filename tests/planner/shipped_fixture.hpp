// Shared by the planner tests that plan on the shipped data: the demonstration,
// the robot and the scene (loaded once), a target by file name, and the tumbled
// box's faces rebuilt independently of the planner (for clearance checks).
#pragma once

#include "exemplar/planner/plan_pipeline.hpp"

#include <Eigen/Geometry>

#include <string>
#include <vector>

namespace exemplar::test {

struct Shipped {
  Demonstration demo = parse_demonstration(read_json_file(EXEMPLAR_DATA "/demonstration.json"));
  RobotModel robot = RobotModel::load(EXEMPLAR_DATA "/robot/humanoid.urdf");
  Scene scene = Scene::load(EXEMPLAR_DATA "/scene.json");
};

inline const Shipped& shipped() {
  static const Shipped s;
  return s;
}

inline Target target_file(const std::string& name) {
  return parse_target(read_json_file(EXEMPLAR_DATA "/targets/" + name));
}

// The box tumbled by theta as outward half-spaces (n, d), n.x <= d inside: from
// its vertices (not the planner's edge normals), so it checks the planner.
inline std::vector<Eigen::Vector4d> box_faces(const Object& obj, double depth, double theta, const Scene& s) {
  std::vector<Eigen::Vector4d> out;
  const Eigen::Rotation2Dd R(theta);
  const size_t n = obj.vertices.size();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector2d a = R * (obj.vertices[i] - obj.pivot()), b = R * (obj.vertices[(i + 1) % n] - obj.pivot());
    const Eigen::Vector2d e = b - a;
    const Eigen::Vector3d nw = s.dir_to_world(Eigen::Vector2d(e.y(), -e.x()).normalized());  // CCW polygon
    out.emplace_back(nw.x(), nw.y(), nw.z(), nw.dot(s.to_world(a, 0)));
  }
  for (double side : {1.0, -1.0}) {
    const Eigen::Vector3d nw = side * s.axis;
    out.emplace_back(nw.x(), nw.y(), nw.z(), nw.dot(s.pivot) + 0.5 * depth);
  }
  return out;
}

}  // namespace exemplar::test
