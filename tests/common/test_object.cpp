// Object validation and derived quantities (pivot, tumble angle, ell, centroid).
#include "exemplar/common/object.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace exemplar;

TEST(Object, BoxHasPivotAtOriginAndTumbleAngleHalfPi) {
  const Object b = make_object({{0, 0}, {0.32, 0}, {0.32, 0.44}, {0, 0.44}}, std::nullopt);
  EXPECT_EQ(b.pivot_index, 0);
  EXPECT_NEAR(b.tumble_angle, M_PI / 2, 1e-15);
  EXPECT_NEAR(b.com.x(), 0.16, 1e-15);
  EXPECT_NEAR(b.com.y(), 0.22, 1e-15);
  EXPECT_NEAR(b.ell, std::hypot(0.16, 0.22), 1e-15);
  EXPECT_NEAR(b.inward_normal(1).x(), -1, 1e-15);  // right face pushes left
  EXPECT_NEAR(b.inward_normal(2).y(), -1, 1e-15);  // top face presses down
}

TEST(Object, PivotIsLeftEndOfBottomWhateverTheStartVertex) {
  // A pentagon listed from a top vertex; bottom edge from (1,0) to (3,0); face before
  // the pivot from (0,1) down to (1,0): exterior angle 45 degrees.
  const Object p = make_object({{2, 3}, {0, 1}, {1, 0}, {3, 0}, {3, 2}}, std::nullopt);
  EXPECT_EQ(p.pivot_index, 2);
  EXPECT_NEAR(p.tumble_angle, M_PI / 4, 1e-12);
}

TEST(Object, RejectsBadPolygons) {
  auto field_of = [](std::vector<Vec2> v, std::optional<Vec2> c = std::nullopt) {
    try {
      make_object(std::move(v), c);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_NE(field_of({{0, 0}, {0, 1}, {1, 1}, {1, 0}}).find("clockwise"), std::string::npos);
  EXPECT_NE(field_of({{0, 0}, {2, 0}, {1, 0.2}, {2, 2}, {0, 2}}).find("not convex"), std::string::npos);
  EXPECT_NE(field_of({{0, 0}, {1, 0}, {2, 0}}).find("zero area"), std::string::npos);
  EXPECT_NE(field_of({{0, 0}, {1, 0.1}, {0.5, 1}}).find("bottom face"), std::string::npos);
  EXPECT_NE(field_of({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, Vec2(2, 0.5)).find("com"), std::string::npos);
  EXPECT_EQ(field_of({{0, 0}, {1, 0}, {1, 1}, {0, 1}}, Vec2(0.3, 0.6)), "accepted");
}
