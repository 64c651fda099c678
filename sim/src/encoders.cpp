// Encoders: joint_state_t from the ODE hinges.
#include "encoders.hpp"

#include <cmath>

namespace exemplar::sim {

double quantise(double x, double resolution) { return resolution > 0 ? std::round(x / resolution) * resolution : x; }

exemplar::joint_state_t Encoders::read(const OdeRobot& robot, const Eigen::VectorXd& applied_torque, int64_t step,
                                       int64_t utime, int32_t drive_flags) const {
  exemplar::joint_state_t m{};
  m.utime = utime;
  m.step = step;
  const Eigen::VectorXd q = robot.q(), qd = robot.qd();
  m.num_joints = static_cast<int8_t>(q.size());
  for (Eigen::Index j = 0; j < q.size() && j < 24; ++j) {
    m.position[j] = static_cast<float>(quantise(q(j), params_.position_resolution));
    m.velocity[j] = static_cast<float>(quantise(qd(j), params_.velocity_resolution));
    m.torque[j] = j < applied_torque.size() ? static_cast<float>(applied_torque(j)) : 0.0f;
  }
  m.drive_flags = drive_flags;
  return m;
}

}  // namespace exemplar::sim
