// Scene: reads and validates data/scene.json (format "exemplar-scene", version
// 1) and maps the object's planar frame (origin at the pivot, x = plane_x,
// y = up) into the robot's world frame.
#include "exemplar/common/scene.hpp"

#include "exemplar/common/input_error.hpp"
#include "exemplar/common/robot_description.hpp"

#include <Eigen/Geometry>
#include <nlohmann/json.hpp>

#include <cmath>
#include <fstream>
#include <sstream>

namespace exemplar {
namespace {

using nlohmann::json;

[[noreturn]] void scene_bad(const std::string& what) { throw InputError("scene", what); }

double number(const json& j, const char* key) {
  if (!j.contains(key)) scene_bad(std::string("missing \"") + key + "\"");
  const json& v = j.at(key);
  if (!v.is_number() || !std::isfinite(v.get<double>())) scene_bad(std::string("\"") + key + "\" must be a finite number");
  return v.get<double>();
}

Eigen::Vector3d vec3(const json& j, const char* key, bool unit) {
  if (!j.contains(key)) scene_bad(std::string("missing \"") + key + "\"");
  const json& v = j.at(key);
  if (!v.is_array() || v.size() != 3) scene_bad(std::string("\"") + key + "\" must be an array of 3 numbers");
  Eigen::Vector3d out;
  for (int i = 0; i < 3; ++i) {
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
      scene_bad(std::string("\"") + key + "\" must be an array of 3 finite numbers");
    out(i) = v[i].get<double>();
  }
  if (unit && std::abs(out.norm() - 1) > 1e-6) scene_bad(std::string("\"") + key + "\" must be a unit vector");
  return out;
}

}  // namespace

Scene Scene::load(const std::string& path) {
  std::ifstream in(path);
  if (!in) scene_bad("cannot read '" + path + "'");
  std::ostringstream text;
  text << in.rdbuf();
  return parse(text.str(), path);
}

Scene Scene::parse(const std::string& text, const std::string& path) {
  json j;
  try {
    j = json::parse(text);
  } catch (const json::exception& e) {
    scene_bad("'" + path + "' is not valid JSON: " + e.what());
  }
  if (!j.is_object()) scene_bad("the document must be a JSON object");
  // (not j.value("format", ""): a format that is not a string threw json's type_error, found by fuzz/)
  if (!j.contains("format") || !j.at("format").is_string() || j.at("format").get<std::string>() != "exemplar-scene")
    scene_bad("\"format\" must be \"exemplar-scene\"");
  if (!j.contains("version") || !j.at("version").is_number_integer() || j.at("version").get<int>() != 1)
    scene_bad("\"version\" must be 1");

  Scene s;
  s.table_height = number(j, "table_height");
  s.pivot = vec3(j, "pivot", false);
  s.plane_x = vec3(j, "plane_x", true);
  s.up = vec3(j, "up", true);
  s.axis = vec3(j, "axis", true);
  s.gravity = number(j, "gravity");
  if (!(s.gravity > 0)) scene_bad("\"gravity\" must be positive");
  if ((s.up - Eigen::Vector3d::UnitZ()).norm() > 1e-6) scene_bad("\"up\" must be [0, 0, 1] (the robot's gravity is -z)");
  if (std::abs(s.plane_x.dot(s.up)) > 1e-6) scene_bad("\"plane_x\" must be horizontal (perpendicular to \"up\")");
  if ((s.axis - s.plane_x.cross(s.up)).norm() > 1e-6) scene_bad("\"axis\" must equal plane_x x up");
  if (std::abs(s.pivot.dot(s.up) - s.table_height) > 1e-6) scene_bad("\"pivot\" must lie on the table top (z = table_height)");

  if (j.contains("home")) {
    const json& h = j.at("home");
    if (!h.is_object()) scene_bad("\"home\" must be an object {joint: angle}");
    for (const auto& [name, v] : h.items()) {
      if (!v.is_number() || !std::isfinite(v.get<double>())) scene_bad("home." + name + " must be a finite number");
      s.home.emplace_back(name, v.get<double>());
    }
  }
  return s;
}

Eigen::Vector3d Scene::to_world(const Eigen::Vector2d& planar, double lateral) const {
  return pivot + planar.x() * plane_x + planar.y() * up + lateral * axis;
}

Eigen::Vector3d Scene::dir_to_world(const Eigen::Vector2d& planar_dir) const {
  return planar_dir.x() * plane_x + planar_dir.y() * up;
}

Eigen::VectorXd Scene::home_pose(const RobotDescription& robot) const {
  Eigen::VectorXd q = robot.home();
  for (const auto& [name, angle] : home) {
    const int i = robot.joint_index(name);
    if (i < 0) scene_bad("home." + name + ": the robot has no such joint");
    const JointDescription& j = robot.joints[static_cast<size_t>(i)];
    if (angle < j.lower || angle > j.upper)
      scene_bad("home." + name + " = " + std::to_string(angle) + " is outside the joint's limits [" +
          std::to_string(j.lower) + ", " + std::to_string(j.upper) + "]");
    q(i) = angle;
  }
  return q;
}

}  // namespace exemplar
