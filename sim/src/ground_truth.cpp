// ground_truth: sim_truth_t from the world after a step.
#include "ground_truth.hpp"

namespace exemplar::sim {

exemplar::sim_truth_t ground_truth(const SimWorld& world, int64_t utime) {
  exemplar::sim_truth_t m{};
  m.utime = utime;
  m.step = world.steps();
  const BoxBody& box = world.box();
  const Eigen::Isometry3d pose = box.pose();
  const Eigen::Quaterniond q(pose.linear());
  const Eigen::Vector3d v = box.linear_velocity(), w = box.angular_velocity(), pivot = box.pivot_world();
  for (int i = 0; i < 3; ++i) {
    m.box_position[i] = pose.translation()(i);
    m.box_linear_velocity[i] = v(i);
    m.box_angular_velocity[i] = w(i);
    m.box_pivot[i] = pivot(i);
  }
  m.box_quaternion[0] = q.w();
  m.box_quaternion[1] = q.x();
  m.box_quaternion[2] = q.y();
  m.box_quaternion[3] = q.z();
  m.box_theta = static_cast<float>(box.theta());

  const OdeRobot& robot = world.robot();
  const ContactModel& contacts = world.contacts();
  for (int h = 0; h < 2; ++h) {
    const HandContact& c = contacts.hands()[static_cast<size_t>(h)];
    const Eigen::Vector3d centre = robot.hand_center(h);
    m.hand_in_contact[h] = c.active;
    for (int i = 0; i < 3; ++i) {
      m.hand_force[3 * h + i] = static_cast<float>(c.force(i));
      m.hand_point[3 * h + i] = static_cast<float>(c.point(i));
      m.hand_center[3 * h + i] = static_cast<float>(centre(i));
    }
  }
  const Eigen::VectorXd qj = robot.q(), qdj = robot.qd();
  const Eigen::VectorXd& tau = world.applied_torque();
  m.num_joints = static_cast<int8_t>(qj.size());
  for (Eigen::Index j = 0; j < qj.size() && j < 24; ++j) {
    m.joint_position[j] = static_cast<float>(qj(j));
    m.joint_velocity[j] = static_cast<float>(qdj(j));
    m.joint_torque[j] = static_cast<float>(tau(j));
  }
  m.table_contacts = static_cast<int16_t>(contacts.table_contacts());
  m.robot_contacts = static_cast<int16_t>(contacts.robot_contacts());
  m.push_active = world.push_active();
  const BoxPrism& p = box.prism();
  m.box_depth = static_cast<float>(p.depth);
  m.box_num_vertices = static_cast<int8_t>(std::min<size_t>(p.polygon.size(), 16));
  for (size_t i = 0; i < p.polygon.size() && i < 16; ++i) {
    m.box_vertices[i][0] = static_cast<float>(p.polygon[i].x());
    m.box_vertices[i][1] = static_cast<float>(p.polygon[i].y());
  }
  return m;
}

}  // namespace exemplar::sim
