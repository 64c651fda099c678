// The whole plan on the shipped demonstration: every sample in equilibrium and
// inside its cones, hands on their contact points, joints within limits, the
// critical point kept in time, the table within its size budget and decodable.
#include "exemplar/robot/arm_ik.hpp"
#include "exemplar/planner/plan_pipeline.hpp"
#include "shipped_fixture.hpp"
#include "standoff.hpp"

#include <gtest/gtest.h>

#include <algorithm>

#include <cmath>

using namespace exemplar;

namespace {

using test::target_file;

void check_plan(const Plan& plan, const Target& target) {
  const test::Shipped& f = test::shipped();
  const size_t n = plan.target.t.size();
  ASSERT_GT(n, 250u);
  const double mu = 0.8 * target.mu_hand.value_or(f.demo.mu_hand);
  for (size_t k = 0; k < n; ++k) {
    const ForceSolution& s = plan.target.forces[k];
    EXPECT_LT(s.residual, 1e-6) << "t " << plan.target.t[k];
    for (size_t c = 0; c < s.normal.size(); ++c) {
      EXPECT_GE(s.normal[c], -1e-9);
      EXPECT_LE(std::abs(s.tangential[c]), mu * s.normal[c] + 1e-9);
      if (!plan.target.active[k][c]) EXPECT_EQ(s.hand_force[c].norm(), 0.0);
    }
    // Hands: sphere centre on the contact point pushed out by the radius.
    const Eigen::VectorXd q = plan.q.row(static_cast<Eigen::Index>(k)).transpose();
    for (size_t c = 0; c < plan.target.points.size(); ++c) {
      if (!plan.target.active[k][c]) continue;
      const Object& o = *plan.target.object;
      const Vec2 rel = rotate(plan.target.points[c] - o.pivot(), plan.target.theta[k]);
      const Vec2 out = -rotate(plan.target.normals[c], plan.target.theta[k]);
      const double lateral = f.demo.contacts[c].lateral * target.object.depth / f.demo.object.depth;
      const Eigen::Vector3d want = f.scene.to_world(rel + f.robot.hand_radius() * out, lateral);
      const Hand hand = plan.hand_of[c] == 0 ? Hand::Right : Hand::Left;
      EXPECT_LT((f.robot.hand_center(q, hand) - want).norm(), 1e-3) << "contact " << c << " t " << plan.target.t[k];
    }
    for (size_t j = 0; j < f.robot.dof(); ++j) {
      const JointInfo& info = f.robot.joints()[j];
      const Eigen::Index jj = static_cast<Eigen::Index>(j);
      EXPECT_GE(q(jj), info.lower);
      EXPECT_LE(q(jj), info.upper);
      EXPECT_LE(std::abs(plan.qd(static_cast<Eigen::Index>(k), jj)), info.velocity);
    }
  }
  // Eq 13 keeps the critical point at the demonstration's time (to a sample).
  EXPECT_NEAR(plan.target.t_critical, plan.example.t_critical, 1.0 / 100);
  EXPECT_NEAR(plan.target.theta.back(), target.object.shape.tumble_angle, 1e-9);
  EXPECT_LE(plan.bytes.size(), 64u * 1024u);
  const PlanTable back = decode_plan(plan.bytes, f.robot.identity(), f.robot.dof());
  EXPECT_EQ(back.samples.rows(), static_cast<Eigen::Index>(n));
}

}  // namespace

TEST(PlanPipeline, ShippedDemonstrationOntoEveryShippedTarget) {
  for (const char* name : {"box-30x52.json", "box-tall.json", "box-wide.json", "box-heavy.json", "prism-pentagon.json"}) {
    SCOPED_TRACE(name);
    const Target target = target_file(name);
    const Plan plan = make_plan(test::shipped().demo, target, test::shipped().robot, test::shipped().scene);
    check_plan(plan, target);
  }
}

TEST(PlanPipeline, DemonstrationOntoItselfKeepsItsContactsAndTiming) {
  Target self;
  self.object = test::shipped().demo.object;
  const Plan plan = make_plan(test::shipped().demo, self, test::shipped().robot, test::shipped().scene);
  check_plan(plan, self);
  EXPECT_NEAR(plan.retiming.psi, 1.0, 1e-12);
  EXPECT_NEAR(plan.retiming.phi, 1.0, 1e-12);
  for (size_t c = 0; c < test::shipped().demo.contacts.size(); ++c) {
    EXPECT_EQ(plan.regions.contacts[c].chosen->edge, test::shipped().demo.contacts[c].edge);
    EXPECT_NEAR(plan.regions.contacts[c].chosen->u, test::shipped().demo.contacts[c].u, 1e-12);
  }
}

TEST(PlanPipeline, InfeasibleTargetNamesTheFailedCheck) {
  // A box whose pivot-to-COM angle is 30 degrees: outside the range that admits a plan.
  Target flat;
  flat.object.shape = make_object({{0, 0}, {0.6, 0}, {0.6, 0.6 * std::tan(M_PI / 6)}, {0, 0.6 * std::tan(M_PI / 6)}},
                                  std::nullopt);
  flat.object.mass = 5;
  flat.object.depth = 0.3;
  try {
    make_plan(test::shipped().demo, flat, test::shipped().robot, test::shipped().scene);
    FAIL() << "planned an infeasible target";
  } catch (const PlanError& e) {
    EXPECT_EQ(e.check(), "ground role") << e.what();
  }
}

TEST(PlanPipeline, FollowsTheDemonstratorsJointsWhenTheFileHasThem) {
  // Demonstrator joints: the home posture with the waist turned 0.25 rad. The IK
  // must keep the hands on their contacts and lean towards that reference.
  Demonstration demo = test::shipped().demo;
  const Eigen::VectorXd home = test::shipped().scene.home_pose(test::shipped().robot.description());
  for (const JointInfo& j : test::shipped().robot.joints()) demo.joint_names.push_back(j.name);
  demo.joint_rate = demo.capture_rate;
  for (size_t k = 0; k < demo.t.size(); ++k) {
    std::vector<double> q(home.data(), home.data() + home.size());
    q[0] += 0.25;
    demo.joint_q.push_back(q);
  }
  const Target target = target_file("box-30x52.json");
  const Plan plain = make_plan(test::shipped().demo, target, test::shipped().robot, test::shipped().scene);
  const Plan following = make_plan(demo, target, test::shipped().robot, test::shipped().scene);
  check_plan(following, target);
  // The hands pin most of the arm; the redundant waist yaw moves towards the
  // demonstrator's by a good part of the 0.25 rad offset (measured: 0.13 rad
  // without the arm-box clearance, 0.099 rad with it: the clearance stiffens
  // the waist's posture weight, plan_pipeline.cpp).
  const double shift = (following.q.col(0) - plain.q.col(0)).mean();
  EXPECT_GT(shift, 0.08) << "waist yaw moved by " << shift << " rad towards the demonstrator's";
  EXPECT_LT(shift, 0.25 + 1e-9);
}

TEST(PlanPipeline, DemonstratorJointNamesMustExistOnTheRobot) {
  Demonstration demo = test::shipped().demo;
  demo.joint_names = {"tail_wag"};
  demo.joint_rate = 120;
  demo.joint_q.assign(demo.t.size(), std::vector<double>{0.0});
  EXPECT_THROW(make_plan(demo, target_file("box-30x52.json"), test::shipped().robot, test::shipped().scene), InputError);
}

TEST(PlanPipeline, ArmClearanceKeepsTheArmsOutOfTheBox) {
  // On by default (plan_pipeline.hpp): the arms stay 1 cm out of the box at
  // every sample while the hands stay on their contacts.
  PlanOptions opt;
  ASSERT_TRUE(opt.arm_clearance);
  const Target target = target_file("box-30x52.json");
  const Plan plan = make_plan(test::shipped().demo, target, test::shipped().robot, test::shipped().scene, opt);
  check_plan(plan, target);
  const Object& o = *plan.target.object;
  double worst = INFINITY;
  for (size_t k = 0; k < plan.target.t.size(); ++k) {
    const auto box = test::box_faces(o, target.object.depth, plan.target.theta[k], test::shipped().scene);
    worst = std::min(worst, arm_clearance(test::shipped().robot, plan.q.row(static_cast<Eigen::Index>(k)).transpose(), box, 5));
  }
  EXPECT_GE(worst, 0.01 - 1e-4) << "m, worst arm clearance from the box over the plan";
}

TEST(PlanPipeline, PreloadKeepsEveryActiveHandPressingAfterItsRamp) {
  // The least normal force rises as a smoothstep over preload_ramp from a
  // contact's activation (a contact active from the start has it at once).
  PlanOptions opt;
  opt.preload_n = 2.0;
  const Target target = target_file("box-30x52.json");
  const Plan plan = make_plan(test::shipped().demo, target, test::shipped().robot, test::shipped().scene, opt);
  check_plan(plan, target);
  for (size_t c = 0; c < plan.target.points.size(); ++c) {
    double on = -1;
    for (size_t k = 0; k < plan.target.t.size(); ++k) {
      if (!plan.target.active[k][c]) { on = -1; continue; }
      if (on < 0) on = k == 0 ? plan.target.t[k] - opt.preload_ramp_s : plan.target.t[k];
      const double s = std::clamp((plan.target.t[k] - on) / opt.preload_ramp_s, 0.0, 1.0);
      EXPECT_GE(plan.target.forces[k].normal[c], opt.preload_n * s * s * (3 - 2 * s) - 1e-9) << "t " << plan.target.t[k];
      if (s >= 1) EXPECT_GE(plan.target.forces[k].normal[c], opt.preload_n - 1e-9) << "t " << plan.target.t[k];
    }
  }
}

TEST(PlanPipeline, HandsTakeTheBoxOffItsFarCornerGraduallyBeforeItLifts) {
  // With a pre-roll the push hand's window opens while the box still rests
  // flat. Its force must not step from 0 to the torque that holds the box up
  // about the pivot in one sample (the LP's pivot-only ground asked for that:
  // 0 -> 8.6 N in 10 ms on a 2.2 kg box); it rises smoothly from the preload,
  // reaching the LP's value as the box starts to turn, and every flat
  // sample's ground force stays on the bottom face inside its cone.
  PlanOptions opt;
  opt.preroll_s = 0.8;
  const Target target = target_file("box-30x52.json");
  const Plan plan = make_plan(test::shipped().demo, target, test::shipped().robot, test::shipped().scene, opt);
  const ForceTrack& tg = plan.target;
  size_t moving = 0;
  while (tg.theta[moving] == 0.0 && tg.theta_dot[moving] == 0.0 && tg.theta_ddot[moving] == 0.0) ++moving;
  ASSERT_GT(moving, 10u);
  const size_t c = 0;  // the push: open before the motion
  size_t first = 0;
  while (!tg.active[first][c]) ++first;
  ASSERT_LT(first + 5, moving) << "the push opens before the box moves";
  EXPECT_NEAR(tg.forces[first].normal[c], tg.min_normal[first][c], 1e-9) << "at its opening: the preload only";
  const Object& o = *tg.object;
  const double W = tg.mass * 9.81, bottom = (o.vertices[(static_cast<size_t>(o.pivot_index) + 1) % o.vertices.size()] - o.pivot()).x();
  double worst_step = 0;
  for (size_t k = first; k < moving; ++k) {
    const ForceSolution& s = tg.forces[k];
    if (k > first) worst_step = std::max(worst_step, std::abs(s.normal[c] - tg.forces[k - 1].normal[c]));
    // force balance with the table's resultant; its centre of pressure on the bottom face
    Eigen::Vector2d sum = s.ground_force + Eigen::Vector2d(0, -W);
    double torque = cross2(tg.object->com - tg.object->pivot(), Eigen::Vector2d(0, -W));
    for (size_t h = 0; h < s.hand_force.size(); ++h) {
      sum += s.hand_force[h];
      torque += cross2(tg.points[h] - tg.object->pivot(), s.hand_force[h]);
    }
    EXPECT_LT(sum.norm(), 1e-9) << "t " << tg.t[k];
    ASSERT_GT(s.ground_force.y(), 0.0);
    const double x_cop = -torque / s.ground_force.y();
    EXPECT_GE(x_cop, -1e-9) << "t " << tg.t[k];
    EXPECT_LE(x_cop, bottom + 1e-9) << "t " << tg.t[k];
    EXPECT_LE(std::abs(s.ground_force.x()), tg.mu_ground * s.ground_force.y());
  }
  // the push's share of holding the box rises over the flat samples, to the
  // LP's force at the first moving sample without a step
  const double lift = tg.forces[moving].normal[c];
  EXPECT_GT(lift, 2 * tg.min_normal[first][c] + 1.0) << "the box needs the push to lift";
  EXPECT_GT(tg.forces[moving - 1].normal[c], 0.6 * lift);
  worst_step = std::max(worst_step, lift - tg.forces[moving - 1].normal[c]);  // the box's acceleration starts there
  EXPECT_LT(worst_step, 0.35 * lift) << "N between samples 10 ms apart (the LP alone: a step of 0.73 of it)";
}

TEST(PlanPipeline, APostRollHoldsTheLandedBoxAfterTheMotion) {
  // postroll_s after the demonstrated motion: the box at rest where it landed,
  // the windows open at the motion's end open to the plan's end, the joints
  // at rest; 0 gives the plan as demonstrated.
  PlanOptions opt, none;
  none.postroll_s = 0.0;
  const Target target = target_file("box-30x52.json");
  const Plan plan = make_plan(test::shipped().demo, target, test::shipped().robot, test::shipped().scene, opt);
  const Plan bare = make_plan(test::shipped().demo, target, test::shipped().robot, test::shipped().scene, none);
  const size_t post = static_cast<size_t>(std::llround(opt.postroll_s * opt.rate_hz));
  ASSERT_GT(post, 0u);
  ASSERT_EQ(plan.target.t.size(), bare.target.t.size() + post);
  EXPECT_NEAR(plan.postroll_s, opt.postroll_s, 1e-12);
  EXPECT_EQ(bare.postroll_s, 0.0);
  const size_t n = plan.target.t.size(), motion_end = n - post - 1;
  for (size_t k = motion_end; k < n; ++k) {
    EXPECT_EQ(plan.target.theta[k], plan.target.theta[motion_end]) << "t " << plan.target.t[k];
    EXPECT_EQ(plan.target.active[k], plan.target.active[motion_end]) << "t " << plan.target.t[k];
  }
  EXPECT_NEAR(plan.target.theta.back(), target.object.shape.tumble_angle, 1e-9);
  for (size_t c = 0; c < plan.windows.size(); ++c) {
    if (bare.windows[c].t_off >= bare.target.t.back() - 1e-9)
      EXPECT_EQ(plan.windows[c].t_off, plan.target.t.back()) << "contact " << c;
    else
      EXPECT_EQ(plan.windows[c].t_off, bare.windows[c].t_off) << "contact " << c;
  }
  // no joint moves in it faster than at the motion's end, and they slow down
  // (the retreated push arm's wrist still eases back to its posture: 0.35 rad/s at the motion's end)
  const Eigen::Index e = static_cast<Eigen::Index>(motion_end), p = static_cast<Eigen::Index>(post);
  const double at_end = plan.qd.row(e).cwiseAbs().maxCoeff();
  EXPECT_LE(plan.qd.bottomRows(p).cwiseAbs().maxCoeff(), at_end + 1e-9);
  EXPECT_LT(plan.qd.row(static_cast<Eigen::Index>(n) - 1).cwiseAbs().maxCoeff(), 0.7 * at_end);
  // until the landing, the same forces as without it
  size_t land = 0;
  while (plan.target.theta[land] < target.object.shape.tumble_angle - 1e-6) ++land;
  for (size_t k = 0; k + 1 < land; ++k)
    for (size_t c = 0; c < plan.target.points.size(); ++c)
      EXPECT_NEAR(plan.target.forces[k].normal[c], bare.target.forces[k].normal[c], 1e-6) << "t " << plan.target.t[k];
}

TEST(PlanPipeline, AContactShiftMovesOnlyTheHandsAlongThePivotAxis) {
  // PlanOptions::contact_shift_m: both hand targets move by it along the scene's
  // axis at every sample; the planar stages (regions, timing, forces) are untouched.
  PlanOptions shifted, plain;
  shifted.contact_shift_m = 0.01;
  shifted.max_contact_shift_m = plain.max_contact_shift_m = 0.0;
  const Target target = target_file("box-30x52.json");
  const auto& sh = test::shipped();
  const Plan a = make_plan(sh.demo, target, sh.robot, sh.scene, plain);
  const Plan b = make_plan(sh.demo, target, sh.robot, sh.scene, shifted);
  EXPECT_EQ(a.contact_shift_m, 0.0);
  EXPECT_EQ(b.contact_shift_m, 0.01);
  ASSERT_EQ(a.hand_targets.size(), b.hand_targets.size());
  for (size_t k = 0; k < a.hand_targets.size(); ++k) {
    EXPECT_LT((b.hand_targets[k].right - a.hand_targets[k].right - 0.01 * sh.scene.axis).norm(), 1e-12) << k;
    EXPECT_LT((b.hand_targets[k].left - a.hand_targets[k].left - 0.01 * sh.scene.axis).norm(), 1e-12) << k;
    for (size_t c = 0; c < a.target.points.size(); ++c)
      EXPECT_EQ(a.target.forces[k].normal[c], b.target.forces[k].normal[c]) << k;
  }
}

TEST(PlanPipeline, AnIkRefusalIsPlannedAgainWithTheHandsShiftedAcrossTheFace) {
  // box-30x52 placed 6 cm nearer the robot than the scene expects: with the hands
  // where the demonstration put them the left forearm cannot keep clear of the box;
  // shifted along the pivot axis by at most max_contact_shift_m it can.
  const auto& sh = test::shipped();
  Scene nearer = sh.scene;
  nearer.pivot += 0.06 * sh.scene.axis;
  const Target target = target_file("box-30x52.json");
  PlanOptions fixed;
  fixed.max_contact_shift_m = 0.0;
  try {
    make_plan(sh.demo, target, sh.robot, nearer, fixed);
    ADD_FAILURE() << "planned without a shift: the case no longer tests the retry";
  } catch (const PlanError& e) {
    EXPECT_EQ(e.check(), "ik") << e.what();
  }
  const PlanOptions opt;
  const Plan plan = make_plan(sh.demo, target, sh.robot, nearer, opt);
  EXPECT_NE(plan.contact_shift_m, 0.0);
  EXPECT_LE(std::abs(plan.contact_shift_m), opt.max_contact_shift_m + 1e-12);
  EXPECT_EQ(plan.contact_shift_reason.rfind("ik: ", 0), 0u) << plan.contact_shift_reason;
  // every hand stays on its face: |lateral| within half the depth less the sphere and the margin
  const double room = 0.5 * target.object.depth - sh.robot.hand_radius() - opt.contact_shift_margin_m;
  for (const auto& c : sh.demo.contacts)
    EXPECT_LE(std::abs(c.lateral * target.object.depth / sh.demo.object.depth + plan.contact_shift_m), room + 1e-9);
}

TEST(PlanPipeline, HandsLetTheLandedBoxStandOnItsNewFace) {
  // Once the box has landed (box-30x52 as the demonstrated motion ends, then
  // the post-roll; box-wide earlier, as Eq 13's retiming reaches the tumble
  // angle early) the table holds it along the face it landed on, so the press
  // force must fall smoothly from the LP's (which holds the box up about the
  // pivot alone) to forces that leave the table's centre of pressure well
  // inside that face; every sample stays in force balance.
  for (const char* name : {"box-30x52.json", "box-wide.json"}) {
  SCOPED_TRACE(name);
  PlanOptions opt;
  opt.preroll_s = 0.8;
  const Target target = target_file(name);
  const Plan plan = make_plan(test::shipped().demo, target, test::shipped().robot, test::shipped().scene, opt);
  const ForceTrack& tg = plan.target;
  const Object& o = *tg.object;
  const size_t n = tg.t.size();
  size_t land = n;
  while (land > 1 && tg.theta[land - 1] >= o.tumble_angle - 1e-6) --land;
  ASSERT_LT(land + static_cast<size_t>(opt.landed_ramp_s * opt.rate_hz), n) << "box-wide lands a ramp before the end";
  const size_t c = 1;  // the press: on the box to the end
  ASSERT_TRUE(tg.active[n - 1][c]);
  const double W = tg.mass * 9.81;
  const size_t m = o.vertices.size();
  const Vec2 face = rotate(o.vertices[(static_cast<size_t>(o.pivot_index) + m - 1) % m] - o.pivot(), o.tumble_angle);
  const double x_com = rotate(o.com - o.pivot(), o.tumble_angle).x();
  double worst_step = 0;
  for (size_t k = land; k < n; ++k) {
    const ForceSolution& s = tg.forces[k];
    if (k > land) worst_step = std::max(worst_step, std::abs(s.normal[c] - tg.forces[k - 1].normal[c]));
    EXPECT_GE(s.normal[c], tg.min_normal[k][c] - 1e-9) << "t " << tg.t[k];
    if (tg.t[k] < tg.t[land] + opt.landed_ramp_s) continue;  // (the LP's share also balances the box's inertia)
    Eigen::Vector2d sum = s.ground_force + Eigen::Vector2d(0, -W);
    for (const Vec2& f : s.hand_force) sum += f;
    EXPECT_LT(sum.norm(), 1e-9) << "t " << tg.t[k];
  }
  const ForceSolution& end = tg.forces.back();
  EXPECT_LT(end.normal[c], 0.7 * tg.forces[land].normal[c]) << "the landed box no longer held up by the press";
  const double torque = cross2(rotate(o.com - o.pivot(), o.tumble_angle), Eigen::Vector2d(0, -W)) + end.hand_torque;
  const double x_cop = -torque / end.ground_force.y();
  EXPECT_LE(x_cop, 0.5 * x_com + 1e-9) << "at least half of gravity's torque about the pivot to spare";
  EXPECT_GE(x_cop, 0.5 * (face.x() + x_com) - 1e-9);
  EXPECT_LT(worst_step, 0.1 * tg.forces[land].normal[c]) << "N between samples 10 ms apart";
  }
}

// A plan for box-30x52 from a start posture: that of the plan for the box
// moved by `wait` (m, world) as the robot's waiting posture.
struct FromStart {
  Plan plain, plan;
  Eigen::VectorXd start;
};
FromStart plan_from_start(const Eigen::Vector3d& wait) {
  PlanOptions opt;
  opt.preroll_s = 0.8;
  const Target target = target_file("box-30x52.json");
  const Scene& scene = test::shipped().scene;
  Scene waiting = scene;
  waiting.pivot += wait;
  waiting.table_height += wait.dot(scene.up);
  FromStart r;
  r.start = make_plan(test::shipped().demo, target, test::shipped().robot, waiting, opt).q.row(0).transpose();
  r.plain = make_plan(test::shipped().demo, target, test::shipped().robot, scene, opt);
  opt.start_q = r.start;
  r.plan = make_plan(test::shipped().demo, target, test::shipped().robot, scene, opt);
  return r;
}

// The least arm clearance and hand-sphere gap from box-30x52 at rest over rows [0, rows) of q (the
// box from plan.problem: a copied Plan's target.object still points into the original).
std::pair<double, double> least_gaps(const Plan& plan, Eigen::Index rows) {
  const RobotModel& robot = test::shipped().robot;
  const auto box = test::box_faces(plan.problem.target, target_file("box-30x52.json").object.depth, 0.0, test::shipped().scene);
  double arms = INFINITY, hands = INFINITY;
  for (Eigen::Index k = 0; k < rows; ++k) {
    const Eigen::VectorXd q = plan.q.row(k).transpose();
    arms = std::min(arms, arm_clearance(robot, q, box, 5));
    for (const Hand h : {Hand::Right, Hand::Left}) {
      double d = -INFINITY;
      for (const Eigen::Vector4d& f : box) d = std::max(d, f.head<3>().dot(robot.hand_center(q, h)) - f[3]);
      hands = std::min(hands, d - robot.hand_radius());
    }
  }
  return {arms, hands};
}

TEST(PlanPipeline, AStartPostureLeadsTheJointsInFromWhereTheRobotStands) {
  // The robot waits where a plan for the box 10 cm higher and 5 cm farther
  // along starts (as exemplar.run's first posture waits for a box not yet
  // seen). Given that posture, the plan for the box where it is starts in it,
  // one lead-in longer; over the lead-in the arms keep the IK's clearance
  // floor and the hand spheres 2 cm from the box; after it the plan is the
  // one without a start posture, gains included.
  const Scene& scene = test::shipped().scene;
  const FromStart r = plan_from_start(0.05 * scene.plane_x + 0.10 * scene.up);
  const PlanOptions opt;
  const Eigen::Index lead = static_cast<Eigen::Index>(std::llround(opt.start_blend_s * opt.rate_hz));
  EXPECT_NEAR(r.plan.lead_in_s, opt.start_blend_s, 1e-9);
  EXPECT_NEAR(r.plan.preroll_s, r.plain.preroll_s + opt.start_blend_s, 1e-9);
  ASSERT_EQ(r.plan.q.rows(), r.plain.q.rows() + lead);
  EXPECT_LT((r.plan.q.row(0).transpose() - r.start).cwiseAbs().maxCoeff(), 1e-12) << "rad: row 0 is the start posture";
  EXPECT_GT((r.start - r.plain.q.row(0).transpose()).cwiseAbs().maxCoeff(), 0.1) << "rad: which is not the plain plan's";
  EXPECT_LT((r.plan.q.bottomRows(r.plain.q.rows()) - r.plain.q).cwiseAbs().maxCoeff(), 1e-12) << "rad";
  EXPECT_EQ(r.plan.table.kp, r.plain.table.kp);
  EXPECT_EQ(r.plan.table.kd, r.plain.table.kd);
  const auto [arms, hands] = least_gaps(r.plan, lead + 1);
  EXPECT_GE(arms, opt.arm_clearance_floor_m - 1e-9) << "m";
  EXPECT_GE(hands, 0.02 - 1e-9) << "m";
  EXPECT_NEAR(std::min(arms, hands), r.plan.lead_in_clearance_m, 1e-9) << "m, as the plan reports it";
}

TEST(PlanPipeline, ALeadInThatWouldCutTheBoxGoesOverIt) {
  // Waiting for a box 10 cm farther along and 8 cm higher, the arms start
  // 5.9 cm clear of the box, but their straight way to the plan's first
  // posture takes the left forearm 15 mm into it; the lead-in goes through a
  // posture with the hands higher and stays out of it. (Not by the IK's 5 mm
  // floor: 2 mm at the least, as the descent to the first posture, itself
  // 10 mm clear, passes the box's near top edge; the plan reports it.)
  const Scene& scene = test::shipped().scene;
  const FromStart r = plan_from_start(0.10 * scene.plane_x + 0.08 * scene.up);
  const PlanOptions opt;
  const Eigen::Index lead = static_cast<Eigen::Index>(std::llround(opt.start_blend_s * opt.rate_hz));
  Plan straight = r.plan;
  for (Eigen::Index k = 0; k < lead; ++k)
    straight.q.row(k) = r.start.transpose() + (r.plain.q.row(0) - r.start.transpose()) * rest_to_rest(static_cast<double>(k) / static_cast<double>(lead));
  ASSERT_GT(least_gaps(straight, 1).first, 0.05) << "m: the start is clear";
  EXPECT_LT(least_gaps(straight, lead + 1).first, -0.01) << "m: the straight way is not";
  EXPECT_GT(r.plan.lead_in_lift_m, 0.0);
  const auto [arms, hands] = least_gaps(r.plan, lead + 1);
  EXPECT_GT(arms, 0.0) << "m";
  EXPECT_GE(hands, 0.02 - 1e-9) << "m";
  EXPECT_NEAR(std::min(arms, hands), r.plan.lead_in_clearance_m, 1e-9) << "m, as the plan reports it";
}

TEST(PlanPipeline, TooFastForAJointIsSlowedByAUniformTimeScale) {
  // A 0.354 x 0.604 m, 6.3 kg box (mu_hand 0.53) from the random campaign:
  // at the demonstration's pace l_shoulder_yaw needs 5.43 rad/s (limit 5).
  Target box;
  box.object.shape = make_object({{0, 0}, {0.3542, 0}, {0.3542, 0.6037}, {0, 0.6037}}, std::nullopt);
  box.object.mass = 6.3;
  box.object.depth = 0.3;
  box.mu_hand = 0.53;
  const Plan plan = make_plan(test::shipped().demo, box, test::shipped().robot, test::shipped().scene);
  EXPECT_GT(plan.time_scale, 1.05);
  EXPECT_LT(plan.time_scale, 1.2);
  EXPECT_NE(plan.time_scale_reason.find("l_shoulder_yaw"), std::string::npos) << plan.time_scale_reason;
  // The whole plan is slower: its length, its critical point, its contact windows.
  const double T = test::shipped().demo.t.back() - test::shipped().demo.t.front();
  EXPECT_NEAR(plan.target.t.back() - plan.target.t.front(), plan.time_scale * T + plan.postroll_s, 0.01);  // (the post-roll is a rest, not slowed)
  EXPECT_NEAR(plan.target.t_critical, plan.time_scale * plan.example.t_critical, 0.011);
  EXPECT_NEAR(plan.windows[0].t_off, plan.time_scale * test::shipped().demo.contacts[0].t_off, 1e-9);
  for (size_t j = 0; j < test::shipped().robot.dof(); ++j)
    EXPECT_LE(plan.qd.col(static_cast<Eigen::Index>(j)).cwiseAbs().maxCoeff(), test::shipped().robot.joints()[j].velocity);
  for (const ForceSolution& s : plan.target.forces) EXPECT_LT(s.residual, 1e-6);
  // Not allowed to slow: refused, naming the joint, its speed and limit.
  PlanOptions strict;
  strict.max_time_scale = 1.0;
  try {
    make_plan(test::shipped().demo, box, test::shipped().robot, test::shipped().scene, strict);
    FAIL() << "planned beyond --max-time-scale";
  } catch (const PlanError& e) {
    EXPECT_EQ(e.check(), "joint velocity");
    EXPECT_NE(std::string(e.what()).find("l_shoulder_yaw needs 5.4"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("(limit 5)"), std::string::npos) << e.what();
  }
}

TEST(PlanPipeline, UnslowedPlansReportTimeScaleOne) {
  const Plan plan = make_plan(test::shipped().demo, target_file("box-30x52.json"), test::shipped().robot, test::shipped().scene);
  EXPECT_EQ(plan.time_scale, 1.0);
  EXPECT_TRUE(plan.time_scale_reason.empty());
}
