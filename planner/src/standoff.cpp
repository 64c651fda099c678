// The stand-off profile of an inactive hand (standoff.hpp).
#include "standoff.hpp"

#include <algorithm>

namespace exemplar {

namespace {

double landing_standoff(double tau, double speed) {  // d(tau) of the landing, at rest at tau = 0
  return tau <= kEndBlend ? speed * tau * tau / (2 * kEndBlend) : speed * (tau - 0.5 * kEndBlend);
}

}  // namespace

double rest_to_rest(double s) { return s * s * s * (10 + s * (6 * s - 15)); }

double landing_time(const PlanOptions& o) {
  if (!(o.landing_distance_m > 0) || !(o.landing_speed_mps > 0)) return 0.0;
  return o.landing_distance_m / o.landing_speed_mps + 0.5 * kEndBlend;
}

double standoff(const DemoContact& c, double t, double t_end, const PlanOptions& o) {
  const bool before = t < c.t_on;
  const double tau = before ? c.t_on - t : (t > c.t_off ? t - c.t_off : 0.0);  // time to (from) the window
  const double room = before ? c.t_on : t_end - c.t_off;  // time between the plan's end and the window
  if (tau <= 0.0) return 0.0;
  const double land = landing_time(o);
  if (before && land > 0 && room >= o.approach_time_s + land) {
    const double v = o.landing_speed_mps;
    if (tau <= land) return landing_standoff(tau, v);
    // The quintic: from the landing's start (d1, closing at v, no acceleration)
    // back to rest at the clearance, approach_time_s earlier: the rest-to-rest
    // blend for the rise plus the quintic Hermite basis x (1 - x)^3 (1 + 3x),
    // which leaves x = 0 at unit slope and comes to rest at x = 1.
    const double far = o.approach_time_s;
    const double d1 = landing_standoff(land, v);
    const double rise = std::max(o.approach_clearance_m - d1, 0.0);
    const double x = std::clamp((tau - land) / far, 0.0, 1.0);
    const double h = x * (1 - x) * (1 - x) * (1 - x) * (1 + 3 * x);
    return d1 + rise * rest_to_rest(x) + v * far * h;
  }
  const double span = std::min(o.approach_time_s, room);
  if (span < 0.25 * o.approach_time_s) return 0.0;
  const double s = std::clamp(tau / span, 0.0, 1.0);
  return o.approach_clearance_m * (span / o.approach_time_s) * rest_to_rest(s);
}

}  // namespace exemplar
