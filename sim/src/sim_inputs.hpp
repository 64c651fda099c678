// Everything a run reads from files, loaded and checked in one place: the
// robot (exemplar_common's RobotDescription: the one read of the URDF, in
// Exemplar's joint order, checked for what the simulator can build),
// the scene, the target object, the scenario, and the initial posture (row 0
// of a plan table's q channels, or the scene's home pose).
#pragma once

#include "exemplar/common/robot_description.hpp"
#include "scenario.hpp"

#include "exemplar/common/demonstration.hpp"
#include "exemplar/common/scene.hpp"

#include <Eigen/Core>

#include <string>

namespace exemplar::sim {

struct InputPaths {
  std::string robot, scene, target;
  std::string scenario;  // empty: all defaults
  std::string plan;      // empty: start at the scene's home pose
};

struct SimInputs {
  RobotDescription robot;
  Scene scene;
  Target target;
  Scenario scenario;
  Eigen::VectorXd q0;
  std::string q0_source;  // "plan PATH q[0]" or "scene home pose"
};

// Throws std::runtime_error (or exemplar::InputError) naming the file and field.
SimInputs load_inputs(const InputPaths& paths);

// Throws std::runtime_error naming the file for what the simulator cannot
// build: a fixed joint (it drives revolute joints only), a link without mass,
// a collision other than a sphere, box or cylinder.
void check_simulable(const RobotDescription& robot, const std::string& urdf_path);

// The q channels of a plan table's first row, in joint order. The plan must
// be for this robot file (its identity is the URDF's CRC-32) and joint count.
Eigen::VectorXd plan_initial_posture(const std::string& plan_path, const std::string& robot_path, size_t dof);

}  // namespace exemplar::sim
