// load_inputs: robot, scene, target, scenario and the initial posture.
#include "sim_inputs.hpp"

#include "exemplar/common/plan_table.hpp"
#include "exemplar/common/json_fields.hpp"

#include <stdexcept>

namespace exemplar::sim {

Eigen::VectorXd plan_initial_posture(const std::string& plan_path, const std::string& robot_path, size_t dof) {
  PlanTable plan;
  try {
    plan = decode_plan(read_plan_file(plan_path), file_crc32(robot_path), dof);
  } catch (const std::exception& e) {
    throw std::runtime_error("plan '" + plan_path + "': " + e.what());
  }
  Eigen::VectorXd q = Eigen::VectorXd::Constant(static_cast<Eigen::Index>(dof), NAN);
  for (size_t c = 0; c < plan.channels.size(); ++c)
    if (plan.channels[c].kind == static_cast<uint16_t>(ChannelKind::Q) && plan.channels[c].index < dof)
      q(plan.channels[c].index) = plan.samples(0, static_cast<Eigen::Index>(c));
  if (!q.allFinite()) throw std::runtime_error("plan '" + plan_path + "': it lacks a q channel for some joint");
  return q;
}

void check_simulable(const RobotDescription& robot, const std::string& urdf_path) {
  const std::string where = "robot '" + urdf_path + "'";
  if (!robot.fixed_joints.empty())
    throw std::runtime_error(where + ": joint '" + robot.fixed_joints.front() +
                             "' is not revolute (the simulator drives revolute joints only)");
  for (size_t i = 0; i < robot.links.size(); ++i) {
    const LinkDescription& l = robot.links[i];
    if (i > 0 && !(l.mass > 0)) throw std::runtime_error(where + ": link '" + l.name + "' has no mass");
    for (const CollisionShape& c : l.collisions)
      if (c.kind == CollisionShape::Kind::Other)
        throw std::runtime_error(where + " link '" + l.name + "': only sphere, box and cylinder collisions are simulated");
  }
}

SimInputs load_inputs(const InputPaths& paths) {
  SimInputs in;
  in.robot = RobotDescription::load(paths.robot);
  check_simulable(in.robot, paths.robot);
  in.scene = Scene::load(paths.scene);
  try {
    in.target = parse_target(read_json_file(paths.target));
  } catch (const InputError& e) {
    throw std::runtime_error("target '" + paths.target + "': " + e.what());
  }
  if (!paths.scenario.empty()) in.scenario = load_scenario(paths.scenario);
  if (!paths.plan.empty()) {
    in.q0 = plan_initial_posture(paths.plan, paths.robot, in.robot.dof());
    in.q0_source = "plan " + paths.plan + " q[0]";
  } else {
    in.q0 = in.scene.home_pose(in.robot);
    in.q0_source = "scene home pose";
  }
  return in;
}

}  // namespace exemplar::sim
