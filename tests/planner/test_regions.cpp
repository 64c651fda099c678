// Properties of the region planner the spec and the issue demand: the affine
// (u, sigma) wrench on an edge, beta >= 1 of the example on itself, monotonicity
// in mu_hand and beta, scale invariance, and exact endpoints against sampling.
#include "exemplar/planner/problem_json.hpp"
#include "exemplar/planner/regions.hpp"
#include "wrench.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <random>

using namespace exemplar;

namespace {

Problem shipped() { return parse_problem(read_json_file(EXEMPLAR_DATA "/example_problem.json")); }

Object pentagon() { return make_object({{0, 0}, {0.4, 0}, {0.5, 0.25}, {0.25, 0.45}, {-0.05, 0.3}}, std::nullopt); }

Object scaled(const Object& o, double k) {
  std::vector<Vec2> v;
  for (const Vec2& p : o.vertices) v.push_back(k * p);
  return make_object(v, Vec2(k * o.com));
}

// Interval of contact i on edge e, or an empty marker.
std::pair<double, double> iv(const RegionPlanner& p, size_t i, int e) {
  const auto r = p.hand_interval(i, e);
  return r ? std::make_pair(r->u0, r->u1) : std::make_pair<double, double>(NAN, NAN);
}

bool contains(std::pair<double, double> outer, std::pair<double, double> inner) {
  if (std::isnan(inner.first)) return true;
  if (std::isnan(outer.first)) return false;
  return outer.first <= inner.first + 1e-12 && outer.second >= inner.second - 1e-12;
}

}  // namespace

TEST(EdgeWrench, IsAffineInUAndSigma) {
  const Object obj = pentagon();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(0, 1), S(-1, 1);
  const double mu = 0.7;
  for (int e = 0; e < static_cast<int>(obj.edge_count()); ++e) {
    const EdgeWrench w = edge_wrench(obj, e, mu);
    const Vec2 n = obj.inward_normal(e), t(-n.y(), n.x());
    for (int k = 0; k < 50; ++k) {
      const double u = U(rng), s = S(rng);
      const Vec3 direct = wrench(obj, obj.point_on_edge(e, u), n + s * mu * t);
      EXPECT_LT((direct - w.at(u, s)).norm(), 1e-13);
      // No u*sigma term: the mixed second difference of the direct wrench vanishes.
      const double u2 = U(rng), s2 = S(rng);
      const Vec3 mixed = wrench(obj, obj.point_on_edge(e, u2), n + s2 * mu * t) -
                         wrench(obj, obj.point_on_edge(e, u2), n + s * mu * t) -
                         wrench(obj, obj.point_on_edge(e, u), n + s2 * mu * t) + direct;
      EXPECT_LT(mixed.norm(), 1e-13);
    }
  }
}

TEST(Regions, ExampleContactsHaveBetaAtLeastOneOnTheExample) {
  for (double mu : {0.0, 0.3, 0.5, 1.0}) {
    Problem pb = shipped();
    pb.target = pb.example;
    pb.mu_hand = mu;
    if (mu == 0.0) continue;  // frictionless push+press cannot hold the start grasp; covered below
    const RegionPlanner planner(pb);
    for (size_t i = 0; i < pb.contacts.size(); ++i)
      EXPECT_GE(planner.hand_beta(i, pb.contacts[i].edge, pb.contacts[i].u), 1.0 - 1e-9)
          << pb.contacts[i].name << " mu " << mu;
    EXPECT_GE(*planner.ground_beta(), 1.0 - 1e-9);
  }
}

TEST(Regions, PureFrictionlessGraspOnItselfHasBetaAtLeastOne) {
  // The paper's Fig 7: four frictionless contacts holding the box while it rotates.
  Problem pb = shipped();
  pb.ground = false;
  pb.mu_hand = 0;
  // Force closure: left low and right high turn one way, bottom left and top right the other.
  pb.contacts = {{"left", 3, 0.75}, {"bottom", 0, 0.3}, {"right", 1, 0.75}, {"top", 2, 0.3}};
  pb.target = pb.example;
  const RegionPlanner planner(pb);
  EXPECT_EQ(planner.grasps().size(), 1u);
  EXPECT_FALSE(planner.ground_beta().has_value());
  for (size_t i = 0; i < pb.contacts.size(); ++i)
    EXPECT_GE(planner.hand_beta(i, pb.contacts[i].edge, pb.contacts[i].u), 1.0 - 1e-9) << pb.contacts[i].name;
}

TEST(Regions, ShippedExampleRegionsContainTheExampleContacts) {
  Problem pb = shipped();
  pb.target = pb.example;
  const RegionResult r = RegionPlanner(pb).regions();
  EXPECT_TRUE(r.feasible);
  for (size_t i = 0; i < pb.contacts.size(); ++i) {
    bool inside = false;
    for (const Interval& v : r.contacts[i].intervals)
      inside |= v.edge == pb.contacts[i].edge && v.u0 <= pb.contacts[i].u && pb.contacts[i].u <= v.u1;
    EXPECT_TRUE(inside) << pb.contacts[i].name;
    ASSERT_TRUE(r.contacts[i].chosen.has_value());
    // Nearest choice on the example itself is the example contact.
    EXPECT_EQ(r.contacts[i].chosen->edge, pb.contacts[i].edge);
    EXPECT_NEAR(r.contacts[i].chosen->u, pb.contacts[i].u, 1e-12);
  }
}

// The example's own hull changes with mu_hand too, so growth is a property of the
// cases, not a theorem: on this pentagon the end grasp's facet structure changes
// between mu 1.2 and 1.3 and the press region on edge 3 shrinks (planner/README.md).
TEST(Regions, GrowAsMuHandGrows) {
  for (const auto& [target, mu_top] : {std::make_pair(shipped().target, 2.0), std::make_pair(pentagon(), 1.2)}) {
    Problem pb = shipped();
    pb.target = target;
    std::vector<std::vector<std::pair<double, double>>> prev;
    for (double mu = 0.1; mu <= mu_top + 1e-9; mu += 0.05) {
      pb.mu_hand = mu;
      const RegionPlanner planner(pb);
      std::vector<std::vector<std::pair<double, double>>> now(pb.contacts.size());
      for (size_t i = 0; i < pb.contacts.size(); ++i)
        for (int e = 0; e < static_cast<int>(target.edge_count()); ++e) now[i].push_back(iv(planner, i, e));
      if (!prev.empty())
        for (size_t i = 0; i < now.size(); ++i)
          for (size_t e = 0; e < now[i].size(); ++e)
            EXPECT_TRUE(contains(now[i][e], prev[i][e])) << "contact " << i << " edge " << e << " mu " << mu;
      prev = now;
    }
  }
}

TEST(Regions, GrowAsBetaFalls) {
  Problem pb = shipped();
  pb.target = pentagon();
  std::vector<std::pair<double, double>> prev;
  for (double beta = 1.0; beta >= 0.1; beta -= 0.05) {
    pb.beta = beta;
    const RegionPlanner planner(pb);
    std::vector<std::pair<double, double>> now;
    for (size_t i = 0; i < pb.contacts.size(); ++i)
      for (int e = 0; e < static_cast<int>(pb.target.edge_count()); ++e) now.push_back(iv(planner, i, e));
    for (size_t k = 0; k < prev.size(); ++k) EXPECT_TRUE(contains(now[k], prev[k])) << k << " beta " << beta;
    prev = now;
  }
}

TEST(Regions, UniformScalingChangesNoBeta) {
  const Problem base = [] { Problem p = shipped(); p.target = pentagon(); return p; }();
  Problem big = base;
  big.example = scaled(base.example, 3.7);
  big.target = scaled(base.target, 3.7);
  const RegionPlanner a(base), b(big);
  if (std::isinf(*a.ground_beta())) EXPECT_EQ(*a.ground_beta(), *b.ground_beta());
  else EXPECT_NEAR(*a.ground_beta(), *b.ground_beta(), 1e-9);
  for (size_t i = 0; i < base.contacts.size(); ++i)
    for (int e = 0; e < static_cast<int>(base.target.edge_count()); ++e) {
      for (double u = 0.01; u < 1; u += 0.049) {
        const double x = a.hand_beta(i, e, u), y = b.hand_beta(i, e, u);
        if (std::isinf(x)) EXPECT_EQ(x, y);
        else EXPECT_NEAR(x, y, 1e-9 * std::max(1.0, std::abs(x)));
      }
      const auto p = iv(a, i, e), q = iv(b, i, e);
      EXPECT_EQ(std::isnan(p.first), std::isnan(q.first));
      if (!std::isnan(p.first)) {
        EXPECT_NEAR(p.first, q.first, 1e-9);
        EXPECT_NEAR(p.second, q.second, 1e-9);
      }
    }
}

TEST(Regions, ExactEndpointsAgreeWithDenseSampling) {
  const int samples = 4000;
  const double h = 1.0 / samples;
  int endpoints_checked = 0;
  for (double mu : {0.0, 0.35, 0.5, 0.9}) {
    for (const Object& target : {shipped().target, pentagon()}) {
      Problem pb = shipped();
      pb.target = target;
      pb.mu_hand = mu;
      std::unique_ptr<RegionPlanner> planner;
      try {
        planner = std::make_unique<RegionPlanner>(pb);
      } catch (const InputError&) {
        continue;  // mu = 0: the example grasp itself cannot resist the task
      }
      for (size_t i = 0; i < pb.contacts.size(); ++i)
        for (int e = 0; e < static_cast<int>(target.edge_count()); ++e) {
          const auto r = planner->hand_interval(i, e);
          double lo = NAN, hi = NAN;
          for (int k = 0; k <= samples; ++k) {
            const double u = std::clamp(k * h, kVertexMargin, 1 - kVertexMargin);
            if (planner->hand_beta(i, e, u) >= pb.beta) {
              if (std::isnan(lo)) lo = u;
              hi = u;
            }
          }
          if (!r) {
            EXPECT_TRUE(std::isnan(lo)) << "sampling found beta >= quality at u=" << lo << " edge " << e;
            continue;
          }
          if (std::isnan(lo)) {  // a region narrower than the sample spacing
            EXPECT_LT(r->u1 - r->u0, h);
          } else {
            EXPECT_LE(std::abs(r->u0 - lo), h) << "contact " << i << " edge " << e << " mu " << mu;
            EXPECT_LE(std::abs(r->u1 - hi), h) << "contact " << i << " edge " << e << " mu " << mu;
          }
          // Each interior endpoint is the exact edge of {beta >= quality}: inside at the
          // endpoint, outside just beyond it, and where beta is continuous there
          // (a soft constraint binds, not a d' = 0 facet) beta equals the quality.
          for (const auto& [u, out] : {std::make_pair(r->u0, r->u0 - 1e-7), std::make_pair(r->u1, r->u1 + 1e-7)}) {
            const double b = planner->hand_beta(i, e, u);
            EXPECT_GE(b, pb.beta - 1e-9) << "contact " << i << " edge " << e << " u " << u << " mu " << mu;
            if (u <= kVertexMargin + 1e-15 || u >= 1 - kVertexMargin - 1e-15) continue;
            const double b_out = planner->hand_beta(i, e, out);
            EXPECT_LT(b_out, pb.beta) << "contact " << i << " edge " << e << " u " << u << " mu " << mu;
            if (std::isfinite(b_out)) {
              EXPECT_NEAR(b, pb.beta, 1e-9) << "contact " << i << " edge " << e << " u " << u << " mu " << mu;
              ++endpoints_checked;
            }
          }
        }
    }
  }
  EXPECT_GT(endpoints_checked, 4);  // the check must actually meet interior endpoints
}
