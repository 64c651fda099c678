// The task scene (data/scene.json): where the table and the box's pivot edge
// are in the robot's world, how the object's planar frame sits in it, and the
// robot's ready pose. Maps planar object-frame points and directions to world.
#pragma once

#include <Eigen/Core>

#include <string>
#include <utility>
#include <vector>

namespace exemplar {

struct RobotDescription;

struct Scene {
  double table_height = 0;  // world z of the table top (m)
  Eigen::Vector3d pivot;    // middle of the box's pivot edge, on the table top
  Eigen::Vector3d plane_x;  // world direction of the planar +x axis (unit)
  Eigen::Vector3d up;       // world direction of planar +y: (0, 0, 1)
  Eigen::Vector3d axis;     // tumble axis = plane_x x up: out of the plane (unit)
  double gravity = 9.81;    // m/s^2
  std::vector<std::pair<std::string, double>> home;  // joint name -> angle (rad)

  // Throws InputError("scene", ...) on a missing file, bad JSON or bad values.
  static Scene load(const std::string& path);
  // The same for the file's text, already read (`path` names it in errors).
  static Scene parse(const std::string& text, const std::string& path);

  // `planar`: a point relative to the pivot in the planar frame (already
  // rotated with the object); `lateral`: offset along `axis`.
  Eigen::Vector3d to_world(const Eigen::Vector2d& planar, double lateral) const;
  Eigen::Vector3d dir_to_world(const Eigen::Vector2d& planar_dir) const;

  // robot.home() with the joints named in `home` set. Throws
  // InputError("scene", ...) for a name the robot does not have or an angle
  // outside that joint's limits.
  Eigen::VectorXd home_pose(const RobotDescription& robot) const;
};

}  // namespace exemplar
