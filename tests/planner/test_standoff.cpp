// The stand-off profile of an inactive hand (planner/src/standoff.hpp): it
// lands at the landing speed, starts and ends at rest, never turns back, and
// is squeezed into the time before t = 0 without speeding up.
#include "standoff.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <vector>

using namespace exemplar;

namespace {

constexpr double kDt = 1e-4;  // s, the sampling of these checks

struct Profile {
  std::vector<double> t, d, v;  // time, stand-off, d/dt
};

// The stand-off of a window opening at t_on (closing at t_off) over [0, t_end].
Profile sample(double t_on, double t_off, double t_end, const PlanOptions& o) {
  DemoContact c;
  c.t_on = t_on;
  c.t_off = t_off;
  Profile p;
  for (double t = 0; t <= t_end + 1e-12; t += kDt) {
    p.t.push_back(t);
    p.d.push_back(standoff(c, t, t_end, o));
  }
  p.v.assign(p.d.size(), 0.0);
  for (size_t k = 1; k + 1 < p.d.size(); ++k) p.v[k] = (p.d[k + 1] - p.d[k - 1]) / (2 * kDt);
  return p;
}

// Largest closing speed while the hand is within `within` m of its face, before t_on.
double landing_speed(const Profile& p, double t_on, double within) {
  double worst = 0;
  for (size_t k = 1; k + 1 < p.d.size(); ++k)
    if (p.t[k] < t_on && p.d[k] <= within) worst = std::max(worst, -p.v[k]);
  return worst;
}

}  // namespace

TEST(Standoff, AFullApproachLandsSlowlyFromRestAtTheClearance) {
  const PlanOptions o;
  const double t_on = 1.5;
  const Profile p = sample(t_on, 2.5, 3.0, o);
  const size_t start = static_cast<size_t>(std::lround((t_on - o.approach_time_s - landing_time(o)) / kDt));
  EXPECT_NEAR(p.d[start], o.approach_clearance_m, 1e-9);
  EXPECT_NEAR(p.d[0], o.approach_clearance_m, 1e-9);  // waiting before the approach
  EXPECT_NEAR(p.v[start], 0.0, 1e-3);
  // inside the landing distance, never faster than the landing speed
  EXPECT_LE(landing_speed(p, t_on, o.landing_distance_m), o.landing_speed_mps * (1 + 1e-3));
  // the quintic alone came in at 0.12 m/s with 2 mm to go (full approach, 6 cm in 0.4 s)
  EXPECT_LE(landing_speed(p, t_on, 0.002), o.landing_speed_mps * (1 + 1e-3));
  // at rest on the face in the window, and no step in the speed anywhere
  const size_t on = static_cast<size_t>(std::lround(t_on / kDt));
  EXPECT_EQ(p.d[on + 1], 0.0);
  double jump = 0;
  for (size_t k = 2; k + 2 < p.v.size(); ++k) jump = std::max(jump, std::abs(p.v[k + 1] - p.v[k]));
  EXPECT_LT(jump, 0.01) << "m/s between samples 0.1 ms apart";
}

TEST(Standoff, NeverTurnsBackOnTheWayIn) {
  const PlanOptions o;
  for (double t_on : {0.15, 0.25, 0.35, 0.5, 0.8, 1.2}) {
    const Profile p = sample(t_on, t_on + 1.0, t_on + 2.0, o);
    for (size_t k = 1; k < p.d.size() && p.t[k] <= t_on; ++k)
      ASSERT_LE(p.d[k], p.d[k - 1] + 1e-12) << "t_on " << t_on << " at t " << p.t[k];
  }
}

TEST(Standoff, ASqueezedApproachStartsAtRestAndIsNoFaster) {
  const PlanOptions o;
  const Profile full = sample(1.5, 2.5, 3.0, o);
  double full_peak = 0;
  for (double v : full.v) full_peak = std::max(full_peak, std::abs(v));
  for (double t_on : {0.12, 0.2, 0.3, 0.4, 0.5, 0.7}) {
    const Profile p = sample(t_on, t_on + 1.0, t_on + 2.0, o);
    EXPECT_GT(p.d[0], 0.0) << t_on;
    EXPECT_LE(p.d[0], o.approach_clearance_m + 1e-12) << t_on;
    // the clearance at t = 0 shrinks only with the time there is (the first posture needs it)
    EXPECT_NEAR(p.d[0], o.approach_clearance_m * std::min(1.0, t_on / o.approach_time_s), 1e-9) << t_on;
    EXPECT_NEAR((p.d[1] - p.d[0]) / kDt, 0.0, 0.01) << "at rest at t = 0, t_on " << t_on;
    double peak = 0;
    for (double v : p.v) peak = std::max(peak, std::abs(v));
    EXPECT_LE(peak, full_peak * 1.5) << t_on;
    // with time for it, it lands
    if (t_on >= o.approach_time_s + landing_time(o))
      EXPECT_LE(landing_speed(p, t_on, o.landing_distance_m), o.landing_speed_mps * (1 + 1e-3)) << t_on;
  }
  // too little time to move at all: the hand waits on its contact point
  const Profile none = sample(0.05, 1.0, 2.0, o);
  EXPECT_EQ(none.d[0], 0.0);
}

TEST(Standoff, ARetreatLeavesAlongTheQuintic) {
  const PlanOptions o;
  DemoContact c;
  c.t_on = 0.2;
  c.t_off = 1.0;
  for (double tau : {0.01, 0.05, 0.2, 0.35}) {
    const double s = tau / o.approach_time_s;
    EXPECT_NEAR(standoff(c, c.t_off + tau, 4.0, o), o.approach_clearance_m * s * s * s * (10 + s * (6 * s - 15)), 1e-12);
  }
  EXPECT_NEAR(standoff(c, c.t_off + 1.0, 4.0, o), o.approach_clearance_m, 1e-12);
}
