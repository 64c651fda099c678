// The vision system for the box: captures at a fixed rate (default 60 Hz) on
// simulated time, adds Gaussian noise (position of the pivot-edge midpoint per
// axis; orientation as a small random rotation, from which theta is then
// computed like the real tracker would) and publishes each capture `latency`
// (default 20 ms) after it was taken. Seeded: the same seed, the same noise.
#pragma once

#include "box_body.hpp"
#include "normal_noise.hpp"
#include "scenario.hpp"

#include "exemplar/box_state_t.hpp"

#include <deque>
#include <vector>

namespace exemplar::sim {

class Vision {
 public:
  Vision(const VisionParams& params, const Scene& scene, uint64_t seed);

  // Called once per physics state at simulated time sim_us: captures the box
  // if a capture is due and returns the captures whose publication time has
  // come, oldest first. utime_base is added to the message times.
  std::vector<exemplar::box_state_t> update(int64_t sim_us, int64_t utime_base, const BoxBody& box);

 private:
  VisionParams params_;
  Scene scene_;
  NormalNoise noise_;
  int64_t captures_ = 0;  // captures taken so far
  int64_t latency_us_;
  std::deque<exemplar::box_state_t> pending_;
};

}  // namespace exemplar::sim
