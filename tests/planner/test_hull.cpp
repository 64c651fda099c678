// Hull facets (Qhull wrapper) and the task fit: the spec's Fig 6 check and flat inputs.
#include "hull.hpp"
#include "task.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace exemplar;

TEST(Hull, Fig6DiscFmaxIsSqrt2) {
  // Frictionless disc, four evenly spaced contacts: wrench space (fx, fy).
  Eigen::MatrixXd pts(2, 4);
  for (int k = 0; k < 4; ++k) {
    const double a = M_PI / 4 + k * M_PI / 2;  // contact at 45 deg + k 90 deg
    pts.col(k) << -std::cos(a), -std::sin(a);  // inward unit normal force
  }
  std::vector<Facet> facets;
  for (const Hyperplane& h : convex_hull_facets(pts)) {
    ASSERT_EQ(h.n.size(), 2);
    EXPECT_NEAR(h.n.norm(), 1.0, 1e-12);
    // Task: unit forces from 45 to 135 deg, i.e. [sin t, cos t] for t in [-45, 45] deg.
    facets.push_back({Vec3(h.n(0), h.n(1), 0), h.d, task_support(h.n(0), h.n(1), -M_PI / 4, M_PI / 4)});
  }
  EXPECT_EQ(facets.size(), 4u);
  const auto fmax = fmax_of(facets);
  ASSERT_TRUE(fmax.has_value());
  EXPECT_NEAR(*fmax, std::sqrt(2.0), 1e-12);
}

TEST(Hull, CubeFacetsAreMergedOrKeptButCorrect) {
  Eigen::MatrixXd pts(3, 8);
  int c = 0;
  for (int x : {-1, 1})
    for (int y : {-1, 1})
      for (int z : {-1, 1}) pts.col(c++) << x, y, z;
  const auto facets = convex_hull_facets(pts);
  ASSERT_GE(facets.size(), 6u);
  for (const Hyperplane& h : facets) {
    EXPECT_NEAR(h.n.norm(), 1.0, 1e-12);
    EXPECT_NEAR(h.d, 1.0, 1e-12);
    for (int k = 0; k < 8; ++k) EXPECT_LE(pts.col(k).dot(h.n), h.d + 1e-12);
  }
}

TEST(Hull, FlatInputGetsComplementFacets) {
  // Points in the z = 0 plane of 3-space: the hull is the square plus +/- z facets with d = 0.
  Eigen::MatrixXd pts(3, 4);
  pts << 1, 0, -1, 0,  //
      0, 1, 0, -1,     //
      0, 0, 0, 0;
  const auto facets = convex_hull_facets(pts);
  int flat = 0;
  for (const Hyperplane& h : facets) {
    if (std::abs(std::abs(h.n.z()) - 1) < 1e-12) {
      ++flat;
      EXPECT_EQ(h.d, 0.0);
    } else {
      EXPECT_NEAR(h.d, std::sqrt(0.5), 1e-12);
    }
  }
  EXPECT_EQ(flat, 2);
  EXPECT_EQ(facets.size(), 6u);
}

TEST(Task, SupportIsExactOverTheArc) {
  for (int k = 0; k < 360; k += 7) {
    const double a = k * M_PI / 180;
    const double nx = std::cos(a), ny = std::sin(a);
    double sampled = 0;
    for (int s = 0; s <= 90000; ++s) {
      const double t = (M_PI / 2) * s / 90000.0;
      sampled = std::max(sampled, nx * std::sin(t) + ny * std::cos(t));
    }
    EXPECT_NEAR(task_support(nx, ny, 0, M_PI / 2), sampled, 1e-9) << "normal angle " << k;
  }
}

TEST(Task, FacetThroughOriginFacingTheTaskMeansCannotResist) {
  std::vector<Facet> f = {{Vec3(0, 1, 0), 0.0, 1.0}, {Vec3(1, 0, 0), 1.0, 0.5}};
  EXPECT_FALSE(fmax_of(f).has_value());
  f[0].dprime = 0.0;
  EXPECT_DOUBLE_EQ(*fmax_of(f), 0.5);
}
