// The box as a body: prism mass properties (against the closed forms of a
// cuboid), its placement from scene + scenario (pivot on the scene's pivot,
// theta read back), and the exact hand-sphere and table contacts.
#include "box_body.hpp"
#include "box_prism.hpp"
#include "prism_colliders.hpp"
#include "sim_test_support.hpp"

#include <gtest/gtest.h>

namespace exemplar::sim {
namespace {

BoxPrism shipped_prism() { return make_box_prism(test::shipped_inputs().target.object); }

TEST(BoxPrism, CuboidMassPropertiesMatchTheClosedForms) {
  const BoxPrism p = shipped_prism();  // 0.30 x 0.52 x 0.30 m, 5.4 kg
  const double m = 5.4, a = 0.30, b = 0.52, d = 0.30;
  EXPECT_DOUBLE_EQ(p.mass, m);
  EXPECT_NEAR(p.inertia(0, 0), m * (b * b + d * d) / 12, 1e-12);
  EXPECT_NEAR(p.inertia(1, 1), m * (a * a + d * d) / 12, 1e-12);
  EXPECT_NEAR(p.inertia(2, 2), m * (a * a + b * b) / 12, 1e-12);
  EXPECT_NEAR(p.inertia(0, 1), 0, 1e-12);
  EXPECT_TRUE(p.pivot.isApprox(Eigen::Vector2d(-0.15, -0.26)));
  EXPECT_EQ(p.corners().size(), 8u);
}

TEST(BoxPrism, ScenarioMassOverridesTheTargets) {
  const BoxPrism p = make_box_prism(test::shipped_inputs().target.object, 9.0);
  EXPECT_DOUBLE_EQ(p.mass, 9.0);
  EXPECT_NEAR(p.inertia(2, 2), 9.0 * (0.09 + 0.2704) / 12, 1e-12);
}

TEST(BoxPlacement, PivotOnTheScenesPivotMovedByTheScenario) {
  const SimInputs in = test::shipped_inputs();
  const BoxPrism p = make_box_prism(in.target.object);
  const Eigen::Vector3d local_pivot(p.pivot.x(), p.pivot.y(), 0);
  Eigen::Isometry3d t = box_rest_pose(in.scene, p, {});
  EXPECT_LT((t * local_pivot - in.scene.pivot).norm(), 1e-12);
  EXPECT_NEAR(box_theta(in.scene, t.linear()), 0, 1e-12);

  BoxPlacement moved;
  moved.along = 0.02;
  moved.across = -0.03;
  moved.yaw = 0.1;
  moved.theta = 0.3;
  t = box_rest_pose(in.scene, p, moved);
  const Eigen::Vector3d expect = in.scene.pivot + 0.02 * in.scene.plane_x - 0.03 * in.scene.axis;
  EXPECT_LT((t * local_pivot - expect).norm(), 1e-12);
  EXPECT_NEAR(box_theta(in.scene, t.linear()), 0.3, 1e-9) << "yaw about up leaves the tumble angle alone";
  double lowest = INFINITY;
  for (const Eigen::Vector3d& c : p.corners()) lowest = std::min(lowest, (t * c).z());
  EXPECT_NEAR(lowest, in.scene.table_height, 1e-12);
}

TEST(PrismColliders, SphereAgainstFaceEdgeAndInside) {
  const BoxPrism p = shipped_prism();
  const Eigen::Isometry3d id = Eigen::Isometry3d::Identity();
  // Against the +x face (x = 0.15 from the COM): 1 mm overlap.
  auto c = sphere_prism_contact(Eigen::Vector3d(0.15 + 0.039, 0.0, 0.0), 0.04, p, id);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->depth, 0.001, 1e-12);
  EXPECT_TRUE(c->normal.isApprox(Eigen::Vector3d::UnitX()));
  EXPECT_TRUE(c->position.isApprox(Eigen::Vector3d(0.15, 0, 0)));
  EXPECT_FALSE(sphere_prism_contact(Eigen::Vector3d(0.15 + 0.041, 0.0, 0.0), 0.04, p, id));
  // Off the corner edge (x = 0.15, y = 0.26): the normal points at the centre.
  c = sphere_prism_contact(Eigen::Vector3d(0.15 + 0.02, 0.26 + 0.02, 0.0), 0.04, p, id);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->depth, 0.04 - std::sqrt(0.0008), 1e-12);
  EXPECT_TRUE(c->normal.isApprox(Eigen::Vector3d(1, 1, 0).normalized()));
  // Centre inside, nearest the top face (y = 0.26): pushed out through it.
  c = sphere_prism_contact(Eigen::Vector3d(0.0, 0.25, 0.0), 0.04, p, id);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->depth, 0.05, 1e-12);
  EXPECT_TRUE(c->normal.isApprox(Eigen::Vector3d::UnitY()));
  // A cap (z = +0.15).
  c = sphere_prism_contact(Eigen::Vector3d(0.0, 0.0, 0.18), 0.04, p, id);
  ASSERT_TRUE(c);
  EXPECT_NEAR(c->depth, 0.01, 1e-12);
  EXPECT_NEAR(prism_signed_distance(Eigen::Vector3d(0.0, 0.0, 0.18), p, id), 0.03, 1e-12);
  EXPECT_NEAR(prism_signed_distance(Eigen::Vector3d(0.0, 0.0, 0.0), p, id), -0.15, 1e-12);
}

TEST(PrismColliders, TableContactsAtTheCornersBelowTheTopAndOverTheTable) {
  const SimInputs in = test::shipped_inputs();
  const BoxPrism p = make_box_prism(in.target.object);
  Eigen::Isometry3d t = box_rest_pose(in.scene, p, {});
  t.translation().z() -= 1e-4;  // sunk 0.1 mm
  const TableTop top = table_from_scene(in.scene);
  auto cs = prism_table_contacts(p, t, top);
  ASSERT_EQ(cs.size(), 4u);
  for (const ContactPoint& c : cs) {
    EXPECT_NEAR(c.depth, 1e-4, 1e-12);
    EXPECT_TRUE(c.normal.isApprox(Eigen::Vector3d::UnitZ()));
  }
  t.translation().y() += 2.0;  // off the table's side
  EXPECT_TRUE(prism_table_contacts(p, t, top).empty());
}

TEST(PrismColliders, AFaceOverhangingTheTableIsHeldAlongTheTableEdge) {
  // The box moved towards the robot until its near bottom corners are 2 cm
  // past the table's near edge (x = lo): those corners get no contact, and the
  // two edges along the box's bottom that leave the table get one each, on the
  // table's edge at the edges' depth.
  const SimInputs in = test::shipped_inputs();
  const BoxPrism p = make_box_prism(in.target.object);
  Eigen::Isometry3d t = box_rest_pose(in.scene, p, {});
  t.translation().z() -= 1e-4;
  const TableTop top = table_from_scene(in.scene);
  double near = 1e9;
  for (const Eigen::Vector3d& c : p.corners()) near = std::min(near, (t * c).x());
  t.translation().x() += top.lo.x() - near - 0.02;
  const auto cs = prism_table_contacts(p, t, top);
  ASSERT_EQ(cs.size(), 4u);
  int on_edge = 0;
  for (const ContactPoint& c : cs) {
    EXPECT_TRUE(top.contains(c.position.x(), c.position.y()));
    EXPECT_NEAR(c.depth, 1e-4, 1e-12);
    on_edge += std::abs(c.position.x() - top.lo.x()) < 1e-12;
  }
  EXPECT_EQ(on_edge, 2);
}

}  // namespace
}  // namespace exemplar::sim
