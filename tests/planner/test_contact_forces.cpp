// Section 3.4 force optimisation: equilibrium, cones, optimality against a
// brute-force vertex enumeration of the same LP, and infeasibility reported.
#include "exemplar/planner/contact_forces.hpp"

#include <gtest/gtest.h>

#include <Eigen/Dense>

#include <cmath>

using namespace exemplar;

namespace {

Object box(double w, double h) { return make_object({{0, 0}, {w, 0}, {w, h}, {0, h}}, std::nullopt); }

ForceProblem tumble(const Object& b, double theta) {
  ForceProblem pb;
  pb.object = &b;
  pb.mass = 4.5;
  pb.rotation = theta;
  const Vec2 lo = b.vertices[0], hi = b.vertices[2];
  const double w = hi.x() - lo.x(), h = hi.y() - lo.y();
  pb.hands = {{Vec2(w, 0.8 * h), Vec2(-1, 0), true}, {Vec2(0.75 * w, h), Vec2(0, -1), true}};
  pb.mu_hand = 0.4;
  pb.mu_ground = 6.0;
  return pb;
}

void expect_valid(const ForceProblem& pb, const ForceSolution& s) {
  EXPECT_LT(s.residual, 1e-6);
  for (size_t h = 0; h < pb.hands.size(); ++h) {
    EXPECT_GE(s.normal[h], -1e-9);
    EXPECT_LE(std::abs(s.tangential[h]), pb.mu_hand * s.normal[h] + 1e-9);
  }
  EXPECT_GE(s.ground_force.y(), -1e-9);
  EXPECT_LE(std::abs(s.ground_force.x()), pb.mu_ground * s.ground_force.y() + 1e-9);
}

// Brute force: the LP optimum is at a vertex; enumerate bases of the equality
// system plus active inequalities. Independent of NLopt and of the polish.
double brute_force_optimum(const ForceProblem& pb) {
  const Object& o = *pb.object;
  const double W = pb.mass * pb.gravity;
  // Variables: per hand (a, b) weights of the two cone edges, ground (c, d): all >= 0.
  std::vector<Eigen::Vector3d> cols;
  std::vector<double> cost;
  for (const HandContact& hc : pb.hands) {
    const Vec2 N = rotate(hc.normal, pb.rotation), T(-N.y(), N.x());
    const Vec2 r = rotate(hc.point - o.pivot(), pb.rotation);
    for (double sgn : {1.0, -1.0}) {
      const Vec2 f = N + sgn * pb.mu_hand * T;
      cols.emplace_back(f.x(), f.y(), r.x() * f.y() - r.y() * f.x());
      cost.push_back(1.0);  // unit normal component per edge
    }
  }
  for (double sgn : {1.0, -1.0}) {
    const Vec2 f = Vec2(0, 1) + sgn * pb.mu_ground * Vec2(-1, 0);
    cols.emplace_back(f.x(), f.y(), 0.0);
    cost.push_back(0.0);
  }
  const Vec2 rc = rotate(o.com - o.pivot(), pb.rotation);
  const Eigen::Vector3d e(0, W, -(rc.x() * -W));
  double best = INFINITY;
  const int n = static_cast<int>(cols.size());
  for (int i = 0; i < n; ++i)
    for (int j = i + 1; j < n; ++j)
      for (int k = j + 1; k < n; ++k) {
        Eigen::Matrix3d M;
        M << cols[i], cols[j], cols[k];
        if (std::abs(M.determinant()) < 1e-12) continue;
        const Eigen::Vector3d x = M.fullPivLu().solve(e);
        if (x.minCoeff() < -1e-9) continue;
        best = std::min(best, cost[i] * x(0) + cost[j] * x(1) + cost[k] * x(2));
      }
  return best;
}

}  // namespace

TEST(ContactForces, EquilibriumConesAndOptimalityThroughTheTumble) {
  const Object b = box(0.30, 0.52);
  for (int k = 0; k <= 45; ++k) {
    const ForceProblem pb = tumble(b, k * M_PI / 90);
    const ForceSolution s = solve_contact_forces(pb);
    expect_valid(pb, s);
    EXPECT_NEAR(s.objective, brute_force_optimum(pb), 1e-6 * std::max(1.0, s.objective)) << "step " << k;
    // The hands' torque about the pivot balances the weight's.
    const Vec2 rc = rotate(b.com - b.pivot(), pb.rotation);
    EXPECT_NEAR(s.hand_torque, pb.mass * pb.gravity * rc.x(), 1e-6);
  }
}

TEST(ContactForces, InactiveHandCarriesNothing) {
  const Object b = box(0.32, 0.44);
  ForceProblem pb = tumble(b, 0.3);
  pb.hands[1].active = false;
  const ForceSolution s = solve_contact_forces(pb);
  expect_valid(pb, s);
  EXPECT_EQ(s.hand_force[1], Vec2::Zero());
  EXPECT_GT(s.normal[0], 0);
}

TEST(ContactForces, NoHandsBeforeTheCriticalPointIsInfeasible) {
  const Object b = box(0.32, 0.44);
  ForceProblem pb = tumble(b, 0.3);
  for (HandContact& h : pb.hands) h.active = false;
  EXPECT_THROW(solve_contact_forces(pb), ForceError);
}

TEST(ContactForces, PreloadKeepsEveryActiveHandPressing) {
  const Object b = box(0.30, 0.52);
  for (int k = 0; k <= 45; k += 5) {
    ForceProblem pb = tumble(b, k * M_PI / 90);
    const double free = solve_contact_forces(pb).objective;
    pb.min_normal = 2.0;
    const ForceSolution s = solve_contact_forces(pb);
    expect_valid(pb, s);
    for (double fn : s.normal) EXPECT_GE(fn, 2.0 - 1e-9) << "step " << k;
    EXPECT_GE(s.objective, free - 1e-9);
    EXPECT_GE(s.objective, 4.0 - 1e-9);
  }
}
