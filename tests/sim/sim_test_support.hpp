// Shared set-up of the simulator tests: the shipped robot, scene and target,
// the plans' joint PD gains (planner/src/plan_pipeline.cpp: waist 200/20,
// shoulder 100/8, elbow 60/5, wrist 10/0.8) and a gravity-compensated PD hold
// like the firmware's joint servo, computed with the planner's KDL model.
#pragma once

#include "sim_inputs.hpp"
#include "sim_world.hpp"

#include "exemplar/robot/robot_model.hpp"

#include <string>

namespace exemplar::sim::test {

inline InputPaths shipped_paths(const std::string& target = "box-30x52.json") {
  InputPaths p;
  p.robot = EXEMPLAR_DATA "/robot/humanoid.urdf";
  p.scene = EXEMPLAR_DATA "/scene.json";
  p.target = std::string(EXEMPLAR_DATA "/targets/") + target;
  return p;
}

inline SimInputs shipped_inputs(const std::string& target = "box-30x52.json") { return load_inputs(shipped_paths(target)); }

inline const RobotModel& planner_model() {
  static const RobotModel model = RobotModel::load(EXEMPLAR_DATA "/robot/humanoid.urdf");
  return model;
}

struct Gains {
  Eigen::VectorXd kp, kd;
};

inline Gains plan_gains(const RobotDescription& robot) {
  Gains g{Eigen::VectorXd(robot.dof()), Eigen::VectorXd(robot.dof())};
  for (size_t j = 0; j < robot.dof(); ++j) {
    const std::string& n = robot.joints[j].name;
    const Eigen::Index i = static_cast<Eigen::Index>(j);
    if (n.find("waist") != std::string::npos) { g.kp(i) = 200; g.kd(i) = 20; }
    else if (n.find("shoulder") != std::string::npos) { g.kp(i) = 100; g.kd(i) = 8; }
    else if (n.find("elbow") != std::string::npos) { g.kp(i) = 60; g.kd(i) = 5; }
    else { g.kp(i) = 10; g.kd(i) = 0.8; }
  }
  return g;
}

// PD about q_des plus gravity compensation at the measured posture.
inline Eigen::VectorXd pd_hold(const SimWorld& w, const Eigen::VectorXd& q_des, const Gains& g) {
  const Eigen::VectorXd q = w.robot().q(), qd = w.robot().qd();
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(q.size());
  return g.kp.cwiseProduct(q_des - q) - g.kd.cwiseProduct(qd) + planner_model().inverse_dynamics(q, zero, zero);
}

}  // namespace exemplar::sim::test
