// Vision: capture schedule, noise and latency queue.
#include "vision.hpp"

#include <cmath>

namespace exemplar::sim {

Vision::Vision(const VisionParams& params, const Scene& scene, uint64_t seed)
    : params_(params), scene_(scene), noise_(seed ^ 0x76697369u /* "visi" */),
      latency_us_(std::llround(params.latency * 1e6)) {}

std::vector<exemplar::box_state_t> Vision::update(int64_t sim_us, int64_t utime_base, const BoxBody& box) {
  const int64_t due_us = std::llround(static_cast<double>(captures_) * 1e6 / params_.rate);
  if (sim_us >= due_us) {
    ++captures_;
    const Eigen::Isometry3d pose = box.pose();
    const Eigen::Vector3d pivot = box.pivot_world();
    const Eigen::Vector3d dp(noise_(params_.position_noise), noise_(params_.position_noise), noise_(params_.position_noise));
    const Eigen::Vector3d w(noise_(params_.angle_noise), noise_(params_.angle_noise), noise_(params_.angle_noise));
    Eigen::Matrix3d r = pose.linear();
    if (w.norm() > 0) r = Eigen::AngleAxisd(w.norm(), w.normalized()).toRotationMatrix() * r;
    const Eigen::Quaterniond q(r);
    exemplar::box_state_t m{};
    m.capture_utime = utime_base + sim_us;
    m.utime = m.capture_utime + latency_us_;
    m.valid = true;
    for (int i = 0; i < 3; ++i) m.position[i] = pivot(i) + dp(i);
    m.quaternion[0] = q.w();
    m.quaternion[1] = q.x();
    m.quaternion[2] = q.y();
    m.quaternion[3] = q.z();
    m.theta = static_cast<float>(box_theta(scene_, r));
    pending_.push_back(m);
  }
  std::vector<exemplar::box_state_t> out;
  while (!pending_.empty() && pending_.front().utime <= utime_base + sim_us) {
    out.push_back(pending_.front());
    pending_.pop_front();
  }
  return out;
}

}  // namespace exemplar::sim
