// Eq 13 and the demonstrated trajectory's interpolation.
#include "exemplar/planner/retime.hpp"

#include <algorithm>
#include <cmath>

namespace exemplar {

double com_angle(const Object& obj) {
  const Vec2 r = obj.com - obj.pivot();
  return std::atan2(r.y(), r.x());
}

namespace {

void check_tumbles(const Object& o, const std::string& field) {
  const double a = com_angle(o);
  if (!(a < M_PI / 2 - 1e-9))
    throw InputError(field, "the centre of mass is not right of the pivot: the object would already fall");
  if (!(a + o.tumble_angle > M_PI / 2 + 1e-9))
    throw InputError(field, "the centre of mass never passes above the pivot within the tumble");
}

}  // namespace

Retiming make_retiming(const Object& example, const Object& target, double t0, double duration) {
  check_tumbles(example, "object");
  check_tumbles(target, "target.object");
  Retiming r;
  r.alpha_example = com_angle(example);
  r.alpha_target = com_angle(target);
  r.t0 = t0;
  r.duration = duration;
  // theta'(0) = alpha' and theta'(T) = alpha' + Theta' (angles from horizontal).
  r.psi = (M_PI / 2 - r.alpha_target) / (M_PI / 2 - r.alpha_example);
  r.phi = (r.alpha_target + target.tumble_angle - M_PI / 2) / (r.alpha_example + example.tumble_angle - M_PI / 2);
  return r;
}

RetimedSample retime(const Retiming& r, double t, double theta_ex, double theta_ex_dot) {
  const double s = std::clamp((t - r.t0) / r.duration, 0.0, 1.0);
  const double k = r.psi + s * (r.phi - r.psi);
  const double dk = (r.phi - r.psi) / r.duration;
  const double dev = r.alpha_example + theta_ex - M_PI / 2;  // example's COM angle minus pi/2
  const double angle = k * dev + M_PI / 2;                   // Eq 13
  return {angle - r.alpha_target, dk * dev + k * theta_ex_dot};
}

namespace {

// Index i with t[i] <= time < t[i+1], clamped to the ends.
size_t segment(const std::vector<double>& t, double time) {
  const auto it = std::upper_bound(t.begin(), t.end(), time);
  const size_t i = static_cast<size_t>(std::max<std::ptrdiff_t>(it - t.begin() - 1, 0));
  return std::min(i, t.size() - 2);
}

double slope(const Trajectory& tr, size_t i) {
  const size_t n = tr.t.size();
  const size_t a = i == 0 ? 0 : i - 1, b = std::min(i + 1, n - 1);
  return (tr.theta[b] - tr.theta[a]) / (tr.t[b] - tr.t[a]);
}

}  // namespace

double Trajectory::at(double time) const {
  const size_t i = segment(t, time);
  const double h = t[i + 1] - t[i];
  const double s = std::clamp((time - t[i]) / h, 0.0, 1.0);
  const double s2 = s * s, s3 = s2 * s;
  return (2 * s3 - 3 * s2 + 1) * theta[i] + (s3 - 2 * s2 + s) * h * slope(*this, i) +
         (-2 * s3 + 3 * s2) * theta[i + 1] + (s3 - s2) * h * slope(*this, i + 1);
}

double Trajectory::rate(double time) const {
  const size_t i = segment(t, time);
  const double h = t[i + 1] - t[i];
  const double s = std::clamp((time - t[i]) / h, 0.0, 1.0);
  const double s2 = s * s;
  return ((6 * s2 - 6 * s) * theta[i] + (3 * s2 - 4 * s + 1) * h * slope(*this, i) +
          (-6 * s2 + 6 * s) * theta[i + 1] + (3 * s2 - 2 * s) * h * slope(*this, i + 1)) /
         h;
}

}  // namespace exemplar
