// Seeded random targets for the planner's sweep tests, drawn like the issue 12
// campaign: half boxes, half convex polygons with a flat bottom (4-6
// vertices), 0.22-0.47 m wide, 0.30-0.62 m tall, 2-9 kg, 0.3 m deep; half with
// mu_hand uniform in 0.3-0.9, half with the demonstration's. Portable: the
// uniform draws come from std::mt19937_64's raw output (its sequence is fixed
// by the standard; std's distributions are not).
#pragma once

#include "exemplar/common/demonstration.hpp"

#include <algorithm>
#include <cmath>
#include <random>
#include <sstream>
#include <string>
#include <vector>

namespace exemplar::test {

class RandomTargets {
 public:
  explicit RandomTargets(uint64_t seed) : rng_(seed) {}

  double uniform(double lo, double hi) { return lo + (hi - lo) * static_cast<double>(rng_() >> 11) * 0x1.0p-53; }

  Target next() {
    for (;;) {
      const double w = uniform(0.22, 0.47), h = uniform(0.30, 0.62), mass = uniform(2.0, 9.0);
      std::vector<Vec2> v;
      if (uniform(0, 1) < 0.5) {
        v = {{0, 0}, {w, 0}, {w, h}, {0, h}};
      } else {
        std::vector<Vec2> pts = {{0, 0},
                                 {w, 0},
                                 {w + uniform(-0.06, 0.06), uniform(0.3, 0.85) * h},
                                 {uniform(0.4, 1.0) * w, h},
                                 {uniform(0.0, 0.6) * w, h},
                                 {uniform(-0.05, 0.05), uniform(0.3, 0.9) * h}};
        if (uniform(0, 1) < 0.5) pts.erase(pts.begin() + 2 + static_cast<long>(uniform(0, 3.999)));
        v = hull(pts);
      }
      const bool own_mu = uniform(0, 1) < 0.5;
      const double mu = uniform(0.3, 0.9);
      if (!usable(v)) continue;
      Target t;
      try {
        t.object.shape = make_object(v, std::nullopt);
      } catch (const InputError&) {
        continue;
      }
      t.object.mass = mass;
      t.object.depth = 0.3;
      if (own_mu) t.mu_hand = mu;
      return t;
    }
  }

 private:
  // Counter-clockwise convex hull starting at (0, 0) (monotone chain).
  static std::vector<Vec2> hull(std::vector<Vec2> p) {
    std::sort(p.begin(), p.end(), [](const Vec2& a, const Vec2& b) { return a.x() < b.x() || (a.x() == b.x() && a.y() < b.y()); });
    auto cross = [](const Vec2& o, const Vec2& a, const Vec2& b) {
      return (a.x() - o.x()) * (b.y() - o.y()) - (a.y() - o.y()) * (b.x() - o.x());
    };
    std::vector<Vec2> h(2 * p.size());
    size_t k = 0;
    for (size_t i = 0; i < p.size(); ++i) {
      while (k >= 2 && cross(h[k - 2], h[k - 1], p[i]) <= 1e-9) --k;
      h[k++] = p[i];
    }
    for (size_t i = p.size() - 1, t = k + 1; i-- > 0;) {
      while (k >= t && cross(h[k - 2], h[k - 1], p[i]) <= 1e-9) --k;
      h[k++] = p[i];
    }
    h.resize(k - 1);
    const auto origin = std::find_if(h.begin(), h.end(), [](const Vec2& q) { return q.norm() == 0; });
    if (origin != h.end()) std::rotate(h.begin(), origin, h.end());
    return h;
  }

  // A flat bottom from (0, 0) along +x, at least 4 vertices, no edge under 3 cm.
  static bool usable(const std::vector<Vec2>& v) {
    if (v.size() < 4 || v[0].norm() != 0 || v[1].y() != 0) return false;
    for (size_t i = 0; i < v.size(); ++i)
      if ((v[(i + 1) % v.size()] - v[i]).norm() < 0.03) return false;
    return true;
  }

  std::mt19937_64 rng_;
};

// One line for a failure message: the target's vertices, mass and mu_hand.
inline std::string describe(const Target& t) {
  std::ostringstream s;
  s.precision(4);
  for (const Vec2& v : t.object.shape.vertices) s << "(" << v.x() << "," << v.y() << ") ";
  s << t.object.mass << " kg, mu_hand " << (t.mu_hand ? std::to_string(*t.mu_hand) : std::string("default"));
  return s.str();
}

}  // namespace exemplar::test
