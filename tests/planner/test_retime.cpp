// Eq 13 retiming: the closed form for boxes, the critical point kept in time, and
// the demonstrated trajectory's interpolation.
#include "exemplar/planner/retime.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace exemplar;

namespace {

Object box(double w, double h) { return make_object({{0, 0}, {w, 0}, {w, h}, {0, h}}, std::nullopt); }

// A smooth 0..90 deg tumble over [0, T] (minimum-jerk profile).
double min_jerk(double s) { return s * s * s * (10 - 15 * s + 6 * s * s); }

}  // namespace

TEST(Retime, BoxScaleFactorsMatchTheClosedForm) {
  const Object ex = box(0.32, 0.44), tg = box(0.30, 0.52);
  const Retiming r = make_retiming(ex, tg, 0.0, 3.0);
  // Angles from horizontal of pivot-to-COM: alpha = atan(h / w).
  const double a = std::atan(0.44 / 0.32), a2 = std::atan(0.52 / 0.30);
  EXPECT_NEAR(r.psi, (M_PI / 2 - a2) / (M_PI / 2 - a), 1e-14);
  EXPECT_NEAR(r.phi, a2 / a, 1e-14);
}

TEST(Retime, StartsAtRestEndsTumbledAndCrossesTheCriticalPointTogether) {
  for (const auto& [w, h] : {std::make_pair(0.30, 0.52), std::make_pair(0.45, 0.40), std::make_pair(0.25, 0.60)}) {
    const Object ex = box(0.32, 0.44), tg = box(w, h);
    const double T = 3.0;
    const Retiming r = make_retiming(ex, tg, 0.0, T);
    EXPECT_NEAR(retime(r, 0, 0, 0).theta, 0.0, 1e-14);
    EXPECT_NEAR(retime(r, T, M_PI / 2, 0).theta, M_PI / 2, 1e-14);
    // Critical point of the example: alpha + theta = pi/2. Find its time by bisection
    // and check the target's COM angle is pi/2 at that same time.
    const double a = com_angle(ex);
    double lo = 0, hi = T;
    for (int k = 0; k < 200; ++k) {
      const double m = 0.5 * (lo + hi);
      (a + M_PI / 2 * min_jerk(m / T) < M_PI / 2 ? lo : hi) = m;
    }
    const double tc = 0.5 * (lo + hi);
    const double theta_t = retime(r, tc, M_PI / 2 * min_jerk(tc / T), 0).theta;
    EXPECT_NEAR(com_angle(tg) + theta_t, M_PI / 2, 1e-9) << w << " x " << h;
  }
}

TEST(Retime, RateIsTheDerivativeOfTheAngle) {
  const Object ex = box(0.32, 0.44), tg = box(0.30, 0.52);
  const double T = 3.0;
  const Retiming r = make_retiming(ex, tg, 0.0, T);
  auto th = [&](double t) { return M_PI / 2 * min_jerk(t / T); };
  auto thd = [&](double t) {
    const double s = t / T;
    return M_PI / 2 * 30 * s * s * (1 - s) * (1 - s) / T;
  };
  for (double t = 0.1; t < T; t += 0.37) {
    const double h = 1e-6;
    const double fd = (retime(r, t + h, th(t + h), 0).theta - retime(r, t - h, th(t - h), 0).theta) / (2 * h);
    EXPECT_NEAR(retime(r, t, th(t), thd(t)).theta_dot, fd, 1e-6);
  }
}

TEST(Retime, RefusesObjectsThatCannotTumbleThroughTheCriticalPoint) {
  // COM left of the pivot: it would fall at once.
  const Object leaning = make_object({{0, 0}, {0.3, 0}, {0.0, 0.5}, {-0.3, 0.5}}, std::nullopt);
  EXPECT_THROW(make_retiming(box(0.32, 0.44), leaning, 0, 3), InputError);
}

TEST(Trajectory, InterpolatesSamplesExactlyAndSmoothly) {
  Trajectory tr;
  for (int k = 0; k <= 360; ++k) {
    tr.t.push_back(k / 120.0);
    tr.theta.push_back(M_PI / 2 * min_jerk(k / 360.0));
  }
  EXPECT_DOUBLE_EQ(tr.at(tr.t[17]), tr.theta[17]);
  for (double t = 0.013; t < 3.0; t += 0.1) {
    EXPECT_NEAR(tr.at(t), M_PI / 2 * min_jerk(t / 3.0), 1e-6);
    const double s = t / 3.0;
    EXPECT_NEAR(tr.rate(t), M_PI / 2 * 30 * s * s * (1 - s) * (1 - s) / 3.0, 2e-3);
  }
  EXPECT_DOUBLE_EQ(tr.at(-1), tr.theta.front());
  EXPECT_DOUBLE_EQ(tr.at(10), tr.theta.back());
}
