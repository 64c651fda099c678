// Report documents of a plan (planner/README.md): the summary, and the inputs
// of the exemplar.plot_forces (Fig 3) and exemplar.plot_joints plots.
#pragma once

#include "exemplar/common/demonstration.hpp"
#include "exemplar/common/json_fields.hpp"
#include "exemplar/planner/plan_pipeline.hpp"
#include "exemplar/robot/robot_model.hpp"

namespace exemplar {

Json plan_summary_json(const Plan& plan, const RobotModel& robot);
Json plan_forces_json(const Plan& plan, const Demonstration& demo, const Target& target, double gravity);
Json plan_joints_json(const Plan& plan, const RobotModel& robot);

}  // namespace exemplar
