// Exact solutions of the one- and two-variable LPs behind beta and the regions.
#include "role_lp.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace exemplar {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
// Slack allowed on a hard constraint g'.n >= 0 (rounding of exactly-zero
// products). Evaluating beta allows twice what the region boundary used, so a
// computed interval endpoint always evaluates as inside its own region.
constexpr double kHardSlack = 1e-12;
constexpr double kEvalSlack = 2 * kHardSlack;
// Rounding allowed when hard constraints pin sigma to a single value.
constexpr double kPinSlack = 1e-12;

struct Line {  // p + q sigma
  double p, q;
  double at(double x) const { return p + q * x; }
};

}  // namespace

double role_beta(const Vec3& a, const Vec3& s, double lo, double hi, const std::vector<Facet>& facets,
                 const std::vector<int>& rho, double fmax) {
  std::vector<Line> soft;  // b <= p + q sigma
  soft.reserve(rho.size());
  double flo = lo, fhi = hi;
  for (int j : rho) {
    const Facet& f = facets[static_cast<size_t>(j)];
    const double h = a.dot(f.n), r = s.dot(f.n);
    if (f.dprime > kDprimeZero) {
      const double k = fmax / f.dprime;
      soft.push_back({h * k, r * k});
    } else if (hi > lo && r != 0.0) {  // h + r sigma >= -slack
      const double bound = (-kEvalSlack - h) / r;
      if (r > 0) flo = std::max(flo, bound);
      else fhi = std::min(fhi, bound);
    } else if (h + r * lo < -kEvalSlack) {
      return -kInf;
    }
  }
  // The hard constraints may pin sigma to one point (a corner of the region in
  // (u, sigma)); rounding must not turn that point into an empty set.
  if (flo > fhi + kPinSlack) return -kInf;
  if (flo > fhi) flo = fhi = 0.5 * (flo + fhi);
  if (soft.empty()) return kInf;

  // Max over [flo, fhi] of the lower envelope of the lines: concave and piecewise
  // linear, so it peaks at an end or where two lines cross.
  auto envelope = [&](double x) {
    double m = kInf;
    for (const Line& l : soft) m = std::min(m, l.at(x));
    return m;
  };
  double best = std::max(envelope(flo), envelope(fhi));
  for (size_t i = 0; i < soft.size(); ++i)
    for (size_t j = i + 1; j < soft.size(); ++j) {
      const double dq = soft[i].q - soft[j].q;
      if (dq == 0.0) continue;
      const double x = (soft[j].p - soft[i].p) / dq;
      if (x > flo && x < fhi) best = std::max(best, envelope(x));
    }
  return best;
}

std::optional<std::pair<double, double>> role_interval(const EdgeWrench& w, double lo, double hi,
                                                       const std::vector<Facet>& facets,
                                                       const std::vector<int>& rho, double fmax,
                                                       double quality, double umin, double umax) {
  // Half-planes c0 + c1 u + c2 sigma >= 0.
  struct Half {
    double c0, c1, c2;
  };
  std::vector<Half> halves;
  halves.reserve(rho.size());
  for (int j : rho) {
    const Facet& f = facets[static_cast<size_t>(j)];
    const double rhs = f.dprime > kDprimeZero ? quality * f.dprime / fmax : -kHardSlack;
    halves.push_back({w.a.dot(f.n) - rhs, w.b.dot(f.n), w.s.dot(f.n)});
  }

  if (!(hi > lo)) {  // no friction: sigma is fixed, each half-plane bounds u directly
    double u0 = umin, u1 = umax;
    for (const Half& h : halves) {
      const double c = h.c0 + h.c2 * lo;
      if (h.c1 > 0) u0 = std::max(u0, -c / h.c1);
      else if (h.c1 < 0) u1 = std::min(u1, -c / h.c1);
      else if (c < 0) return std::nullopt;
    }
    if (u0 > u1) return std::nullopt;
    return std::make_pair(u0, u1);
  }

  // Sutherland-Hodgman: clip the (u, sigma) rectangle by every half-plane.
  std::vector<Vec2> poly = {{umin, lo}, {umax, lo}, {umax, hi}, {umin, hi}}, next;
  for (const Half& h : halves) {
    next.clear();
    const size_t n = poly.size();
    for (size_t i = 0; i < n; ++i) {
      const Vec2& p = poly[i];
      const Vec2& q = poly[(i + 1) % n];
      const double fp = h.c0 + h.c1 * p.x() + h.c2 * p.y();
      const double fq = h.c0 + h.c1 * q.x() + h.c2 * q.y();
      if (fp >= 0) next.push_back(p);
      if ((fp >= 0) != (fq >= 0)) next.push_back(p + (fp / (fp - fq)) * (q - p));
    }
    poly.swap(next);
    if (poly.empty()) return std::nullopt;
  }
  double u0 = umax, u1 = umin;
  for (const Vec2& p : poly) {
    u0 = std::min(u0, p.x());
    u1 = std::max(u1, p.x());
  }
  return std::make_pair(std::max(u0, umin), std::min(u1, umax));
}

}  // namespace exemplar
