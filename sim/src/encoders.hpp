// Joint encoders as the robot's servo boards report them: position quantised
// to the encoder's counts, velocity (the boards' estimate) quantised to its
// resolution, and the torque the drives applied in the last step.
#pragma once

#include "ode_robot.hpp"
#include "scenario.hpp"

#include "exemplar/joint_state_t.hpp"

namespace exemplar::sim {

// round(x / resolution) * resolution; resolution 0: x unchanged.
double quantise(double x, double resolution);

class Encoders {
 public:
  explicit Encoders(const EncoderParams& params) : params_(params) {}
  // drive_flags: bit j set while drive j is limp or in error.
  exemplar::joint_state_t read(const OdeRobot& robot, const Eigen::VectorXd& applied_torque, int64_t step,
                               int64_t utime, int32_t drive_flags) const;

 private:
  EncoderParams params_;
};

}  // namespace exemplar::sim
