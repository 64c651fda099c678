// Exact support of the tumbling task arc and the F_max of Eq 4.
#include "task.hpp"

#include <algorithm>
#include <cmath>

namespace exemplar {

double task_support(double nx, double ny, double t0, double t1) {
  // nx sin t + ny cos t = R cos(t - phi): the peak is at phi when the arc holds it.
  auto f = [&](double t) { return nx * std::sin(t) + ny * std::cos(t); };
  double m = std::max(f(t0), f(t1));
  const double phi = std::atan2(nx, ny);
  const double k = std::ceil((t0 - phi) / (2 * M_PI));  // first phi + 2 pi k >= t0
  if (phi + 2 * M_PI * k <= t1) m = std::hypot(nx, ny);
  return std::max(0.0, m);
}

std::optional<double> fmax_of(const std::vector<Facet>& facets) {
  double fmax = 0;
  for (const Facet& f : facets) {
    if (f.d > 1e-9) fmax = std::max(fmax, f.dprime / f.d);
    else if (f.dprime > 1e-9) return std::nullopt;
  }
  return fmax;
}

}  // namespace exemplar
