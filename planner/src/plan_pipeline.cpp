// The offline planning pipeline: from a demonstration and a target object to a
// validated plan table, one function per stage over one Plan (plan_pipeline.hpp).
#include "exemplar/planner/plan_pipeline.hpp"
#include "standoff.hpp"

#include "exemplar/common/geometry.hpp"
#include "exemplar/planner/problem_json.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

namespace exemplar {

namespace {

using Clock = std::chrono::steady_clock;

// Preload scaling (solve_track): the share of the most the object can take
// (max_preload_scale) that a scaled-down preload asks for.
constexpr double kPreloadShare = 0.8;

std::string at_time(double t) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << "t = " << t << " s";
  return s.str();
}

// While the box still rests flat (a pre-roll: rotation, rate and acceleration
// all zero) the table holds it along its whole bottom face, but the LP's
// ground is the pivot alone, so it asks the hands for the torque that holds
// the box up about the pivot from the first sample of their windows: the push
// force stepped from 0 to 8.6 N in 10 ms on a 2.2 kg box (a 58 N arrival
// spike in closed loop, the 200-object campaign, seed 1218). Here each flat
// sample's forces become a blend of the flat solution (every active hand
// presses only its least force along its normal, the bottom face carries the
// rest) and the LP's, the LP's share rising along a smoothstep from the
// first flat sample with a hand on the box to the first moving sample, so the
// hands take the box's weight off its far corner gradually and hold it all
// when it lifts. Both are equilibria under the same load, so the blend is one
// as long as the flat solution's ground force stays on the bottom face inside
// its friction cone (checked; a sample where it does not keeps the LP's).
// Sample k has the box at rest on its bottom face: no rotation, rate or acceleration.
bool rests_flat(const ForceTrack& tr, size_t k) {
  return tr.theta[k] == 0.0 && (tr.theta_ddot.empty() || (tr.theta_dot[k] == 0.0 && tr.theta_ddot[k] == 0.0));
}

// Sample k has the box landed: at its tumble angle (within 1e-6 rad: the
// retimed motion's last sample can fall 1e-11 rad short of it).
bool landed(const ForceTrack& tr, size_t k) { return tr.theta[k] >= tr.object->tumble_angle - 1e-6; }

// The forces on a box resting flat: each active hand presses `least[c]` along
// its normal, the table carries the rest. Returns false (and leaves `out`
// partly filled) where the table's resultant would leave the bottom face or
// its friction cone, i.e. where the table alone cannot take the rest.
bool resting_forces(const ForceTrack& tr, const std::vector<bool>& active, const std::vector<double>& least,
                    double gravity, ForceSolution& out) {
  const Object& o = *tr.object;
  const Vec2 pivot = o.pivot(), far = o.vertices[(static_cast<size_t>(o.pivot_index) + 1) % o.vertices.size()];
  const double W = tr.mass * gravity;
  out = ForceSolution{};
  out.hand_force.assign(tr.points.size(), Vec2::Zero());
  out.normal.assign(tr.points.size(), 0.0);
  out.tangential.assign(tr.points.size(), 0.0);
  Vec2 sum(0.0, -W);
  for (size_t c = 0; c < tr.points.size(); ++c) {
    if (!active[c]) continue;
    out.normal[c] = least[c];
    out.hand_force[c] = out.normal[c] * tr.normals[c];
    out.hand_torque += cross2(tr.points[c] - pivot, out.hand_force[c]);
    out.objective += out.normal[c];
    sum += out.hand_force[c];
  }
  out.ground_force = -sum;  // the table's resultant, acting at x_cop along the bottom face
  const double torque = cross2(o.com - pivot, Vec2(0.0, -W)) + out.hand_torque;
  const double x_cop = out.ground_force.y() > 0 ? -torque / out.ground_force.y() : -1.0;
  return out.ground_force.y() > 0 && x_cop >= 0 && x_cop <= (far - pivot).x() &&
         std::abs(out.ground_force.x()) <= tr.mu_ground * out.ground_force.y();
}

// lp becomes w_rest x rest + w_lp x lp (two equilibria under the same load: another one).
void blend_forces(ForceSolution& lp, const ForceSolution& rest, double w_rest, double w_lp) {
  for (size_t c = 0; c < lp.hand_force.size(); ++c) {
    lp.hand_force[c] = w_rest * rest.hand_force[c] + w_lp * lp.hand_force[c];
    lp.normal[c] = w_rest * rest.normal[c] + w_lp * lp.normal[c];
    lp.tangential[c] = w_rest * rest.tangential[c] + w_lp * lp.tangential[c];
  }
  lp.ground_force = w_rest * rest.ground_force + w_lp * lp.ground_force;
  lp.hand_torque = w_rest * rest.hand_torque + w_lp * lp.hand_torque;
  lp.objective = w_rest * rest.objective + w_lp * lp.objective;
}

void flat_support_ramp(ForceTrack& tr, double gravity) {
  const size_t n = tr.t.size();
  size_t moving = 0;
  while (moving < n && rests_flat(tr, moving)) ++moving;
  if (moving == 0 || moving >= n) return;
  size_t first = moving;
  for (size_t k = 0; k < moving && first == moving; ++k)
    for (bool on : tr.active[k]) if (on) { first = k; break; }
  if (first + 1 >= moving) return;
  const double span = tr.t[moving] - tr.t[first];
  for (size_t k = first; k < moving; ++k) {
    ForceSolution f;  // the flat solution
    if (!resting_forces(tr, tr.active[k], tr.min_normal[k], gravity, f)) continue;
    const double x = (tr.t[k] - tr.t[first]) / span, s = x * x * (3 - 2 * x);
    blend_forces(tr.forces[k], f, 1 - s, s);
  }
}

// Once the box has landed (the retimed motion clamped at the tumble angle, the
// samples to the plan's end) the table holds it along the face it landed on,
// but the LP's ground is still the pivot alone, so it has the hands hold the
// box up about the pivot as if it could fall back: all the table's force at
// the pivot, the box on the verge of tipping back. On the 200-object campaign
// (seed 90417) press hands kept 30-50 N on landed boxes, which rocked on their
// new face at 5 Hz (0.09-0.46 rad/s a second after the plan, 5 'at rest'
// failures). Here the landed samples' hand forces fall from the LP's, along a
// smoothstep over `ramp_s` from the landing, to the most of them (scaled
// together, each still at least its least force) that leaves the box standing
// on that face with half of gravity's torque about either end of it to spare
// (landed_forces); a sample where no such forces exist (an object that does
// not stand on that face) keeps the LP's. The press hand slides along the
// landed box as its force falls, more the faster it falls (obj-0057 of that
// campaign, 0.5 cm before the landing: 1.5 cm in all unloaded to the least
// forces over 0.15 s, 1.7 cm to these over 0.15 s, 1.0 cm over 0.4 s, the
// check's limit), hence PlanOptions::landed_ramp_s.
bool landed_forces(const ForceTrack& tr, size_t k, double gravity, double x_lo, double x_hi, ForceSolution& out) {
  const Object& o = *tr.object;
  const ForceSolution& lp = tr.forces[k];
  const double W = tr.mass * gravity;
  const double torque_g = cross2(rotate(o.com - o.pivot(), o.tumble_angle), Vec2(0.0, -W));
  const double x_com = rotate(o.com - o.pivot(), o.tumble_angle).x();
  const double lo = 0.5 * (x_lo + x_com), hi = 0.5 * (x_hi + x_com);  // the centre of pressure's range
  Vec2 hands = Vec2::Zero();
  double lambda_min = 0.0;
  for (size_t c = 0; c < tr.points.size(); ++c) {
    hands += lp.hand_force[c];
    if (tr.active[k][c] && lp.normal[c] > 0) lambda_min = std::max(lambda_min, tr.min_normal[k][c] / lp.normal[c]);
  }
  lambda_min = std::min(lambda_min, 1.0);
  auto stands = [&](double lambda) {  // the hands' forces times lambda, the table the rest
    const Vec2 ground = -(Vec2(0.0, -W) + lambda * hands);
    if (!(ground.y() > 0) || std::abs(ground.x()) > tr.mu_ground * ground.y()) return false;
    const double x_cop = -(torque_g + lambda * lp.hand_torque) / ground.y();
    return x_cop >= lo && x_cop <= hi;
  };
  double lambda = 1.0;
  if (!stands(lambda)) {
    if (!stands(lambda_min)) return false;
    double ok = lambda_min, bad = 1.0;  // the centre of pressure moves monotonically with lambda
    for (int i = 0; i < 40; ++i) (stands(0.5 * (ok + bad)) ? ok : bad) = 0.5 * (ok + bad);
    lambda = ok;
  }
  out = lp;
  for (size_t c = 0; c < tr.points.size(); ++c) {
    out.hand_force[c] = lambda * lp.hand_force[c];
    out.normal[c] = lambda * lp.normal[c];
    out.tangential[c] = lambda * lp.tangential[c];
  }
  out.hand_torque = lambda * lp.hand_torque;
  out.objective = lambda * lp.objective;
  out.ground_force = -(Vec2(0.0, -W) + lambda * hands);
  return true;
}

void landed_support_ramp(ForceTrack& tr, double gravity, double ramp_s) {
  const Object& o = *tr.object;
  const size_t n = tr.t.size();
  size_t land = n;
  while (land > 1 && landed(tr, land - 1)) --land;
  if (land >= n || !(ramp_s > 0)) return;
  const size_t m = o.vertices.size();
  const Vec2 face = rotate(o.vertices[(static_cast<size_t>(o.pivot_index) + m - 1) % m] - o.pivot(), o.tumble_angle);
  if (std::abs(face.y()) > 1e-6 * face.norm()) return;  // that face is not on the table
  for (size_t k = land; k < n; ++k) {
    ForceSolution f;
    if (!landed_forces(tr, k, gravity, std::min(face.x(), 0.0), std::max(face.x(), 0.0), f)) continue;
    const double x = std::clamp((tr.t[k] - tr.t[land]) / ramp_s, 0.0, 1.0), s = x * x * (3 - 2 * x);
    blend_forces(tr.forces[k], f, s, 1 - s);
  }
}

// Forces along a trajectory; a sample with no solution names its time.
// The preload of a contact rises over `preload_ramp` s from its activation
// (smoothstep), so that a hand arriving at the surface is not met by a force
// step: measured on prism-pentagon, a 10 N step as the press hand touched
// gave a 69 N impact.
//
// The preload is a least force, not part of the task: where the object cannot
// take it (a light object with one hand on it: the preload's torque about the
// pivot beats what gravity and the hand's friction can balance, so the forces
// had no solution although the regions were feasible), it is scaled down at
// that sample to kPreloadShare of the most the object takes there (the exact
// LP of max_preload_scale over the same equilibrium and cones), and the track
// records it (min_normal, preload_scale).
void solve_track(ForceTrack& tr, double mu, double mu_ground, double gravity, double preload = 0.0,
                 double preload_ramp = 0.0, double landed_ramp = 0.0) {
  tr.forces.clear();
  tr.min_normal.clear();
  tr.preload_scale.clear();
  tr.mu_hand = mu;
  tr.mu_ground = mu_ground;
  // Activation time per contact; NaN while inactive. (A time < 0 meant
  // "inactive" before, and a contact active from the start was given one, so
  // its ramp restarted at the second sample: the push got its full preload at
  // t = 0, almost none at t = 0.01 s, then rose again.)
  const double kInactive = std::numeric_limits<double>::quiet_NaN();
  std::vector<double> since(tr.points.size(), kInactive);
  for (size_t k = 0; k < tr.t.size(); ++k) {
    ForceProblem fp;
    fp.object = tr.object;
    fp.mass = tr.mass;
    fp.gravity = gravity;
    fp.rotation = tr.theta[k];
    fp.mu_hand = mu;
    fp.mu_ground = mu_ground;
    fp.min_normal = preload;
    if (!tr.theta_ddot.empty()) {
      fp.omega = tr.theta_dot[k];
      fp.alpha = tr.theta_ddot[k];
      fp.inertia = tr.inertia;
    }
    for (size_t c = 0; c < tr.points.size(); ++c) {
      const bool on = tr.active[k][c];
      if (!on) since[c] = kInactive;
      else if (std::isnan(since[c])) since[c] = k == 0 ? tr.t[k] - preload_ramp : tr.t[k];  // active from the start: no ramp
      double pre = preload;
      if (on && preload_ramp > 0) {
        const double s = std::clamp((tr.t[k] - since[c]) / preload_ramp, 0.0, 1.0);
        pre *= s * s * (3 - 2 * s);
      }
      fp.hands.push_back({tr.points[c], tr.normals[c], on, pre});
    }
    double scale = 1.0;
    ForceSolution sol;
    const bool untouched = std::none_of(fp.hands.begin(), fp.hands.end(), [](const HandContact& h) { return h.active; });
    if (untouched && rests_flat(tr, k)) {
      // At rest on its bottom face with no hand on it (a pre-roll): the table holds
      // the box there, which the pivot-only ground contact of the LP cannot say.
      resting_forces(tr, tr.active[k], std::vector<double>(tr.points.size(), 0.0), gravity, sol);
    } else try {
      sol = solve_contact_forces(fp);
    } catch (const ForceError& e) {
      // Preload scaled down to what the object takes at this sample.
      const double most = preload > 0 ? max_preload_scale(fp) : -1.0;
      if (!(most >= 0))
        throw PlanError("forces", std::string("force optimisation infeasible at ") + at_time(tr.t[k]) + ": " + e.what() +
                                      (preload > 0 ? " (without any preload too)" : ""));
      // SLSQP can miss a feasible point near the edge: step the share down.
      for (double share = kPreloadShare;; share -= 0.2) {
        ForceProblem q = fp;
        scale = std::max(0.0, share) * std::min(most, 1.0);
        for (HandContact& h : q.hands) h.min_normal *= scale;
        try {
          sol = solve_contact_forces(q);
          fp = q;
          break;
        } catch (const ForceError& again) {
          if (share <= 0)
            throw PlanError("forces", std::string("force optimisation infeasible at ") + at_time(tr.t[k]) + ": " +
                                          again.what());
        }
      }
    }
    tr.preload_scale.push_back(scale);
    tr.min_normal.emplace_back();
    for (const HandContact& h : fp.hands) tr.min_normal.back().push_back(h.active ? h.min_normal : 0.0);
    tr.forces.push_back(std::move(sol));
  }
  flat_support_ramp(tr, gravity);
  landed_support_ramp(tr, gravity, landed_ramp);
  // Critical point: the COM angle crosses pi/2.
  const double a = com_angle(*tr.object);
  tr.t_critical = tr.t.back();
  for (size_t k = 1; k < tr.t.size(); ++k)
    if (a + tr.theta[k - 1] < M_PI / 2 && a + tr.theta[k] >= M_PI / 2) {
      const double f = (M_PI / 2 - a - tr.theta[k - 1]) / (tr.theta[k] - tr.theta[k - 1]);
      tr.t_critical = tr.t[k - 1] + f * (tr.t[k] - tr.t[k - 1]);
      break;
    }
}

// "l_shoulder_yaw needs 5.53 rad/s at t = 0.260 s (limit 5)".
std::string speed_text(const RobotModel& robot, const JointSpeed& v) {
  std::ostringstream s;
  s << robot.joints()[v.joint].name << " needs " << v.speed << " rad/s at " << at_time(v.t) << " (limit " << v.limit
    << ")";
  return s.str();
}

bool is_active(const DemoContact& c, double t) { return t >= c.t_on && t <= c.t_off; }

// The box rotated by theta as outward half-spaces (n, d) in the world, n.x <= d
// inside: its side faces and its two end caps.
std::vector<Eigen::Vector4d> box_obstacle(const Object& obj, double depth, double theta, const Scene& scene) {
  std::vector<Eigen::Vector4d> box;
  for (size_t e = 0; e < obj.edge_count(); ++e) {
    const int edge = static_cast<int>(e);
    const Eigen::Vector3d nw = scene.dir_to_world(-rotate(obj.inward_normal(edge), theta));
    const Eigen::Vector3d on = scene.to_world(rotate(obj.edge_start(edge) - obj.pivot(), theta), 0.0);
    box.emplace_back(nw.x(), nw.y(), nw.z(), nw.dot(on));
  }
  for (double side : {1.0, -1.0}) {
    const Eigen::Vector3d nw = side * scene.axis;
    box.emplace_back(nw.x(), nw.y(), nw.z(), nw.dot(scene.pivot) + 0.5 * depth);
  }
  return box;
}

// The lead-in from a start posture (PlanOptions::start_q) to the plan
// proper's first sample q0, in joint space, rest to rest: straight there, or,
// where that line takes an arm within the IK's clearance floor of the box or a
// hand sphere within kLeadInAir of it (each less where an end already is
// nearer), through a via posture with the hands that much higher than at q0
// (an IK solve), in two legs of half the time each; the least lift of
// kLeadInLifts that clears, else the clearest.
//
// Why joint space and not the IK along a hand path: the IK's smoothing terms
// missed q0 by 0.2-0.35 rad (l_wrist_pitch, at any posture weight), and the
// miss, blended out, put forearms on the box; one IK solve through lead-in and
// plan together changed the plan proper (more joint torque and IK clearance
// refusals: 152 and 134 of seed 20261218's 200 objects planned, against 156).
struct LeadIn {
  std::vector<Eigen::VectorXd> q;  // samples 0 .. n - 1 (q0 is the plan proper's first)
  double lift_m = 0;               // of the via posture (0: straight)
  double clearance_m = 0;          // least of the arms' clearance and the hands' gap over it
};

constexpr double kLeadInLifts[] = {0.0, 0.05, 0.10, 0.15, 0.20, 0.25};  // m
constexpr double kLeadInAir = 0.02;  // m, a hand sphere's gap from the box

LeadIn lead_in_joints(const RobotModel& robot, const IkOptions& ik, const Eigen::VectorXd& start, const Eigen::VectorXd& q0,
                      const HandTargets& at_q0, const std::vector<Eigen::Vector4d>& box, const Eigen::Vector3d& up, size_t n) {
  const auto gap = [&](const Eigen::VectorXd& q) {  // the arms' clearance, and each hand sphere's (a lower bound)
    double arms = arm_clearance(robot, q, box, 5), hands = INFINITY;
    for (const Hand h : {Hand::Right, Hand::Left}) {
      double d = -INFINITY;
      for (const Eigen::Vector4d& f : box) d = std::max(d, f.head<3>().dot(robot.hand_center(q, h)) - f[3]);
      hands = std::min(hands, d - robot.hand_radius());
    }
    return std::make_pair(arms, hands);
  };
  const auto [arms_a, hands_a] = gap(start);
  const auto [arms_b, hands_b] = gap(q0);
  const double need_arms = std::min({ik.clearance_floor, arms_a, arms_b}) - 1e-9;
  const double need_hands = std::min({kLeadInAir, hands_a, hands_b}) - 1e-9;
  LeadIn best;
  double best_score = -INFINITY;
  for (const double lift : kLeadInLifts) {
    LeadIn c;
    c.lift_m = lift;
    Eigen::VectorXd via = q0;
    if (lift > 0) {
      HandTargets t = at_q0;
      t.right += lift * up, t.left += lift * up;
      t.right_carried = t.left_carried = false;
      t.obstacle = box;
      try {
        const std::vector<Eigen::VectorXd> ref{q0};
        via = ArmIk(robot, ik).solve({t}, &ref)[0];
      } catch (const IkError&) {
        break;  // the hands cannot be that high: a higher via will not do either
      }
    }
    const size_t half = lift > 0 ? n / 2 : n;
    double score = INFINITY;  // the least margin over the requirement
    for (size_t k = 0; k < n; ++k) {
      const Eigen::VectorXd q = k < half ? Eigen::VectorXd(start + (via - start) * rest_to_rest(static_cast<double>(k) / static_cast<double>(half)))
                                         : Eigen::VectorXd(via + (q0 - via) * rest_to_rest(static_cast<double>(k - half) / static_cast<double>(n - half)));
      const auto [arms, hands] = gap(q);
      score = std::min({score, arms - need_arms, hands - need_hands});
      c.clearance_m = k ? std::min({c.clearance_m, arms, hands}) : std::min(arms, hands);
      c.q.push_back(q);
    }
    if (score > best_score) best_score = score, best = c;
    if (score >= 0) break;
  }
  return best;  // never empty: the straight line (lift 0) needs no IK
}

// Central differences (second-order one-sided at the ends) along the rows.
Eigen::MatrixXd differentiate(const Eigen::MatrixXd& x, double dt) {
  const Eigen::Index n = x.rows();
  Eigen::MatrixXd d(n, x.cols());
  for (Eigen::Index k = 1; k + 1 < n; ++k) d.row(k) = (x.row(k + 1) - x.row(k - 1)) / (2 * dt);
  d.row(0) = (-3 * x.row(0) + 4 * x.row(1) - x.row(2)) / (2 * dt);
  d.row(n - 1) = (3 * x.row(n - 1) - 4 * x.row(n - 2) + x.row(n - 3)) / (2 * dt);
  return d;
}

// Low-gain joint PD (Fig 11) by joint group.
// Joint PD gains of the plan table from each joint's effective inertia, so that
// every joint servo has the same bandwidth: I_j = 1 / (M^-1)_jj, the smallest
// over the plan's postures (M from the inverse dynamics), kp = w^2 I_j,
// kd = 2 zeta w I_j, with kp capped so that `stiffness_cap_rad` of error is the
// joint's whole effort. Why: fixed per-group gains (the first cut) were either
// too soft (the hands lagged 14 mm and slid 1.8 cm on box-30x52) or, doubled
// again, rang at 100 Hz on r_shoulder_yaw (its inertia is a tenth of the
// shoulder pitch's) into its torque limit. h kd / I = 2 zeta w h stays far
// below the 1 kHz sampled-damping limit of 2 (0.08 at w = 40 rad/s).
std::vector<std::pair<float, float>> joint_gains(const RobotModel& robot, const Eigen::MatrixXd& q,
                                                 const PlanOptions& opt) {
  const Eigen::Index dof = static_cast<Eigen::Index>(robot.dof());
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(dof);
  Eigen::VectorXd inertia = Eigen::VectorXd::Constant(dof, std::numeric_limits<double>::infinity());
  const Eigen::Index step = std::max<Eigen::Index>(1, q.rows() / opt.servo_gain_postures);
  for (Eigen::Index k = 0; k < q.rows(); k += step) {
    const Eigen::VectorXd qk = q.row(k).transpose();
    const Eigen::VectorXd gravity = robot.inverse_dynamics(qk, zero, zero);
    Eigen::MatrixXd M(dof, dof);
    for (Eigen::Index i = 0; i < dof; ++i) M.col(i) = robot.inverse_dynamics(qk, zero, Eigen::VectorXd::Unit(dof, i)) - gravity;
    const Eigen::VectorXd minv = M.inverse().diagonal();
    for (Eigen::Index j = 0; j < dof; ++j) inertia(j) = std::min(inertia(j), 1.0 / minv(j));
  }
  std::vector<std::pair<float, float>> out;
  const double w = opt.servo_bandwidth_rad_per_s, zeta = opt.servo_damping;
  for (Eigen::Index j = 0; j < dof; ++j) {
    const double effort = robot.joints()[static_cast<size_t>(j)].effort;
    const double kp = std::min(w * w * inertia(j), effort / opt.stiffness_cap_rad);
    const double kd = 2 * zeta * std::sqrt(kp * inertia(j));
    out.emplace_back(static_cast<float>(kp), static_cast<float>(kd));
  }
  return out;
}

// The demonstrator's joints resampled at the plan times, in the robot's order.
std::vector<Eigen::VectorXd> reference_joints(const Demonstration& d, const RobotModel& robot,
                                              const std::vector<double>& times, const Eigen::VectorXd& home) {
  std::vector<int> map(robot.dof(), -1);
  for (size_t k = 0; k < d.joint_names.size(); ++k) {
    const int j = robot.joint_index(d.joint_names[k]);
    if (j < 0) throw InputError("joints.names[" + std::to_string(k) + "]", "the robot has no joint '" + d.joint_names[k] + "'");
    map[static_cast<size_t>(j)] = static_cast<int>(k);
  }
  std::vector<Eigen::VectorXd> out;
  const double t0 = d.t.front();
  for (double t : times) {
    const double x = (t - t0) * d.joint_rate;
    const size_t i = std::min(static_cast<size_t>(std::max(0.0, std::floor(x))), d.joint_q.size() - 1);
    const size_t i1 = std::min(i + 1, d.joint_q.size() - 1);
    const double f = std::clamp(x - static_cast<double>(i), 0.0, 1.0);
    Eigen::VectorXd q = home;
    for (size_t j = 0; j < robot.dof(); ++j)
      if (map[j] >= 0) {
        const size_t k = static_cast<size_t>(map[j]);
        q(static_cast<Eigen::Index>(j)) = (1 - f) * d.joint_q[i][k] + f * d.joint_q[i1][k];
      }
    out.push_back(q);
  }
  return out;
}

}  // namespace

// 1. Regions and contacts (Eqs 1-12).
void plan_stage::regions(const PlanInputs& in, const PlanOptions& opt, Plan& plan) {
  plan.problem = region_problem(in.demo, in.target, opt.beta);
  {
    const RegionPlanner planner(plan.problem);
    plan.regions = planner.regions(opt.select);
  }
  if (plan.regions.ground_beta && *plan.regions.ground_beta < opt.beta) {
    std::ostringstream s;
    s << "the target's ground contact cannot play the example's ground role (beta " << *plan.regions.ground_beta
      << " < " << opt.beta << ")";
    throw PlanError("ground role", s.str());
  }
  for (const ContactRegion& r : plan.regions.contacts)
    if (!r.chosen) throw PlanError("empty region", "no point of the target can play the role of contact '" + r.name + "'");
}

// 2. Retiming (Eq 13) on the plan's time grid, the chosen contacts, and the
// plan's contact windows.
void plan_stage::retiming(const PlanInputs& in, const PlanOptions& opt, Plan& plan) {
  const Demonstration& demo = in.demo;
  const Target& target = in.target;
  const double t0 = demo.t.front(), T = demo.t.back() - t0;
  plan.retiming = make_retiming(demo.object.shape, target.object.shape, t0, T);
  Trajectory demo_traj{demo.t, demo.theta};
  const double dt = 1.0 / opt.rate_hz;
  // Slowed by time_scale (make_plan): plan time t0 + s (t - t0) shows the
  // retimed motion of demonstration time t. At s = 1 the arithmetic is the
  // unslowed plan's, bit for bit.
  const double scale = plan.time_scale;
  const bool slowed = scale != 1.0;
  const double t_end = slowed ? t0 + scale * T : demo.t.back();
  const size_t n = static_cast<size_t>(std::llround((slowed ? scale * T : T) * opt.rate_hz)) + 1;
  // The pre-roll: whole samples of the box at rest before the demonstrated motion,
  // which (and every contact window) then starts `pre` later; with a start
  // posture, first start_blend_s in which the hands come from it (arm_motion).
  const double lead_in = opt.start_q.size() ? opt.start_blend_s : 0.0;
  const size_t n_pre = static_cast<size_t>(std::llround((opt.preroll_s + lead_in) * opt.rate_hz));
  const double pre = static_cast<double>(n_pre) * dt;
  ForceTrack& tg = plan.target;
  tg.object = &plan.problem.target;
  tg.mass = target.object.mass;
  tg.t.clear(), tg.theta.clear(), tg.points.clear(), tg.normals.clear(), tg.active.clear();
  plan.theta_dot.clear(), plan.hand_of.clear();
  for (size_t k = 0; k < n_pre; ++k) {
    tg.t.push_back(t0 + static_cast<double>(k) * dt);
    tg.theta.push_back(0.0);
    plan.theta_dot.push_back(0.0);
  }
  for (size_t k = 0; k < n; ++k) {
    const double t = std::min(t0 + static_cast<double>(k) * dt, t_end);
    const double td = slowed ? std::min(t0 + (t - t0) / scale, demo.t.back()) : t;  // demonstration time
    const RetimedSample s = retime(plan.retiming, td, demo_traj.at(td), demo_traj.rate(td));
    tg.t.push_back(t + pre);
    tg.theta.push_back(std::clamp(s.theta, 0.0, target.object.shape.tumble_angle));
    plan.theta_dot.push_back(slowed ? s.theta_dot / scale : s.theta_dot);
  }
  // The post-roll: the box at rest where the motion left it (landed).
  const size_t n_post = static_cast<size_t>(std::llround(opt.postroll_s * opt.rate_hz));
  const double t_motion_end = tg.t.back(), theta_end = tg.theta.back();
  for (size_t k = 1; k <= n_post; ++k) {
    tg.t.push_back(t_motion_end + static_cast<double>(k) * dt);
    tg.theta.push_back(theta_end);
    plan.theta_dot.push_back(0.0);
  }
  plan.postroll_s = static_cast<double>(n_post) * dt;
  plan.preroll_s = pre;
  plan.lead_in_samples = opt.start_q.size() ? std::min(n_pre, static_cast<size_t>(std::llround(opt.start_blend_s * opt.rate_hz))) : 0;
  plan.lead_in_s = static_cast<double>(plan.lead_in_samples) * dt;
  for (size_t c = 0; c < demo.contacts.size(); ++c) {
    const Chosen& ch = *plan.regions.contacts[c].chosen;
    tg.points.push_back(ch.point);
    tg.normals.push_back(plan.problem.target.inward_normal(ch.edge));
    plan.hand_of.push_back(demo.contacts[c].hand);
  }
  // The plan's contact windows: each opens `contact_lead_s` before the
  // demonstrated one (not before the start), so the hand is on the surface and
  // pressing its preload when the demonstration says it touches. Measured in
  // closed loop: with the windows as demonstrated, the press hand met the box
  // 50-60 ms late (a 'left surface' failure on box-wide) and hit it at 55 N.
  // A window open at the motion's end stays open through the post-roll.
  plan.windows = demo.contacts;
  for (DemoContact& c : plan.windows) {
    if (slowed) c.t_on = t0 + scale * (c.t_on - t0), c.t_off = t0 + scale * (c.t_off - t0);
    c.t_on = std::max(demo.t.front(), c.t_on + pre - opt.contact_lead_s);
    c.t_off += pre;
    if (c.t_off >= t_motion_end - 0.5 * dt) c.t_off = tg.t.back();
  }
  for (double t : tg.t) {
    std::vector<bool> a;
    for (const DemoContact& c : plan.windows) a.push_back(is_active(c, t));
    tg.active.push_back(a);
  }
}

// 3. Contact forces: the demonstration's own (Fig 3 top) and the plan's.
void plan_stage::forces(const PlanInputs& in, const PlanOptions& opt, Plan& plan) {
  const Demonstration& demo = in.demo;
  const double g = in.scene.gravity;
  const double mu_hand = in.target.mu_hand.value_or(demo.mu_hand);
  const double mu_ground = in.target.mu_ground.value_or(demo.mu_ground);
  ForceTrack& ex = plan.example;
  ex.object = &plan.problem.example;
  ex.mass = demo.object.mass;
  ex.t = demo.t;
  ex.theta = demo.theta;
  for (const DemoContact& c : demo.contacts) {
    ex.points.push_back(demo.object.shape.point_on_edge(c.edge, c.u));
    ex.normals.push_back(demo.object.shape.inward_normal(c.edge));
  }
  for (double t : ex.t) {
    std::vector<bool> a;
    for (const DemoContact& c : demo.contacts) a.push_back(is_active(c, t));
    ex.active.push_back(a);
  }
  try {
    solve_track(ex, opt.mu_factor * demo.mu_hand, demo.mu_ground, g);
  } catch (const PlanError& e) {
    throw InputError("trajectory", std::string("the demonstration itself is not in equilibrium: ") + e.what());
  }
  ForceTrack& tg = plan.target;
  const size_t n = tg.t.size();
  if (opt.box_dynamics) {
    // Rates from the retiming; accelerations by central differences on the grid.
    const double dt = 1.0 / opt.rate_hz;
    tg.theta_dot = plan.theta_dot;
    tg.theta_ddot.assign(n, 0.0);
    for (size_t k = 1; k + 1 < n; ++k) tg.theta_ddot[k] = (tg.theta_dot[k + 1] - tg.theta_dot[k - 1]) / (2 * dt);
    // Landed (at the tumble angle: the post-roll, or the retimed motion clamped
    // there) the table has stopped the box: the demonstration's landing rate
    // (0.088 rad/s onto box-30x52) is the table's impact to take, not a
    // deceleration for the hands (it put a 7 N step into the press force).
    for (size_t k = 0; k < n; ++k)
      if (landed(tg, k)) tg.theta_dot[k] = tg.theta_ddot[k] = 0.0;
    tg.inertia = planar_inertia(*tg.object, tg.mass);
  }
  solve_track(tg, opt.mu_factor * mu_hand, mu_ground, g, opt.preload_n, opt.preload_ramp_s, opt.landed_ramp_s);
}

// 4. Arm motion: each hand's sphere centre on its contact point (plus stand-off).
void plan_stage::arm_motion(const PlanInputs& in, const PlanOptions& opt, Plan& plan) {
  const Demonstration& demo = in.demo;
  const Target& target = in.target;
  const RobotModel& robot = in.robot;
  const Scene& scene = in.scene;
  const ForceTrack& tg = plan.target;
  const size_t n = tg.t.size();
  const double dt = 1.0 / opt.rate_hz;
  const double depth_scale = target.object.depth / demo.object.depth;
  const double radius = robot.hand_radius();
  std::vector<HandTargets>& targets = plan.hand_targets;
  targets.assign(n, HandTargets{});
  for (size_t k = 0; k < n; ++k) {
    for (size_t c = 0; c < demo.contacts.size(); ++c) {
      const Vec2 rel = rotate(tg.points[c] - tg.object->pivot(), tg.theta[k]);
      const Vec2 outward = -rotate(tg.normals[c], tg.theta[k]);
      const double off = radius + standoff(plan.windows[c], tg.t[k], tg.t.back(), opt);
      const Eigen::Vector3d p = scene.to_world(rel + off * outward, demo.contacts[c].lateral * depth_scale + opt.contact_shift_m);
      const bool carried = opt.carry_hands && is_active(plan.windows[c], tg.t[k]);
      const Eigen::Vector3d normal = scene.dir_to_world(outward).normalized();
      if (plan.hand_of[c] == 0) {
        targets[k].right = p, targets[k].right_active = true, targets[k].right_carried = carried, targets[k].right_normal = normal;
      } else {
        targets[k].left = p, targets[k].left_active = true, targets[k].left_carried = carried, targets[k].left_normal = normal;
      }
    }
    // The box at this sample, for the arms to keep out of.
    if (opt.arm_clearance) targets[k].obstacle = box_obstacle(*tg.object, target.object.depth, tg.theta[k], scene);
  }
  const Eigen::VectorXd home = scene.home_pose(robot.description());
  // The lead-in (PlanOptions::start_q): its first start_blend_s, from the
  // start posture to the plan proper's first sample (lead_in_joints).
  const size_t n_lead = plan.lead_in_samples;
  if (n_lead > 0 && static_cast<size_t>(opt.start_q.size()) != robot.dof())
    throw InputError("start posture", std::to_string(opt.start_q.size()) + " joint values for a robot of " +
                                          std::to_string(robot.dof()) + " joints");
  IkOptions ik_options;
  ik_options.posture = home;
  ik_options.w_carry = opt.carry_weight;
  ik_options.max_step_s = opt.ik_max_step_speeds / opt.rate_hz;
  ik_options.clearance_floor = std::min(opt.arm_clearance_floor_m, ik_options.arm_clearance);
  if (opt.arm_clearance) ik_options.waist_factor = opt.arm_clearance_waist_factor;
  if (const double s = plan.time_scale; s != 1.0) {
    // Slowed s times, a sample's step is 1/s of the unslowed one's (its
    // second difference 1/s^2): these weights keep each sample's objective, so
    // the IK follows the unslowed path. Without them the posture term wins
    // over the weaker step penalties, and the joint speeds fell only as 1/s^0.6.
    ik_options.w_smooth *= s * s;
    ik_options.w_accel *= s * s * s * s;
  }
  std::vector<Eigen::VectorXd> qs;
  try {
    // The plan proper (from the lead-in's end): as without a start posture,
    // its first sample the pure posture solution.
    const std::vector<HandTargets> proper(targets.begin() + static_cast<std::ptrdiff_t>(n_lead), targets.end());
    std::vector<double> t_proper(tg.t.begin() + static_cast<std::ptrdiff_t>(n_lead), tg.t.end());
    for (double& t : t_proper) t -= static_cast<double>(n_lead) * dt;  // the demonstrator's joints as without a lead-in
    if (!demo.joint_q.empty()) {
      const std::vector<Eigen::VectorXd> ref = reference_joints(demo, robot, t_proper, home);
      qs = ArmIk(robot, ik_options).solve(proper, &ref);
    } else {
      qs = ArmIk(robot, ik_options).solve(proper);
    }
    if (n_lead > 0) {  // (its IK failures only narrow its choice of via postures)
      const std::vector<Eigen::Vector4d> box = box_obstacle(*tg.object, target.object.depth, 0.0, scene);
      const LeadIn lead = lead_in_joints(robot, ik_options, opt.start_q, qs[0], targets[n_lead], box, scene.up, n_lead);
      plan.lead_in_lift_m = lead.lift_m;
      plan.lead_in_clearance_m = lead.clearance_m;
      qs.insert(qs.begin(), lead.q.begin(), lead.q.end());
    }
  } catch (const IkError& e) {
    throw PlanError("ik", std::string(e.what()) + " (" + at_time(tg.t[std::min(e.sample + n_lead, n - 1)]) + ")");
  }
  const Eigen::Index dof = static_cast<Eigen::Index>(robot.dof());
  plan.q.resize(static_cast<Eigen::Index>(n), dof);
  for (size_t k = 0; k < n; ++k) plan.q.row(static_cast<Eigen::Index>(k)) = qs[k].transpose();
  plan.qd = differentiate(plan.q, dt);
  plan.qdd = differentiate(plan.qd, dt);
}

// 5. Feedforward torques: inverse dynamics along the motion, and J^T f; the
// joints' velocity and torque limits.
void plan_stage::dynamics(const PlanInputs& in, const PlanOptions& opt, Plan& plan) {
  const RobotModel& robot = in.robot;
  const Scene& scene = in.scene;
  const double g = scene.gravity;
  const ForceTrack& tg = plan.target;
  const size_t n = tg.t.size();
  const Eigen::Index dof = static_cast<Eigen::Index>(robot.dof());
  plan.tau_id.resize(static_cast<Eigen::Index>(n), dof);
  plan.tau_contact.resize(static_cast<Eigen::Index>(n), dof);
  plan.hand_force = Eigen::MatrixXd::Zero(static_cast<Eigen::Index>(n), 6);
  plan.ratio[0].assign(n, 0.0);
  plan.ratio[1].assign(n, 0.0);
  const double tau_floor = opt.torque_floor * tg.mass * g * tg.object->ell;
  for (size_t k = 0; k < n; ++k) {
    const Eigen::Index r = static_cast<Eigen::Index>(k);
    Eigen::Vector3d f[2] = {Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
    for (size_t c = 0; c < in.demo.contacts.size(); ++c)
      f[plan.hand_of[c]] = scene.dir_to_world(tg.forces[k].hand_force[c]);
    plan.hand_force.block<1, 3>(r, 0) = f[0].transpose();
    plan.hand_force.block<1, 3>(r, 3) = f[1].transpose();
    const Eigen::VectorXd qk = plan.q.row(r).transpose();
    plan.tau_id.row(r) = robot.inverse_dynamics(qk, plan.qd.row(r).transpose(), plan.qdd.row(r).transpose()).transpose();
    // Each force acts where the sphere touches the box, one radius inside its
    // centre along the face's inward normal; its moment about the centre is
    // fed forward too. Without it the low-gain wrists turned under friction
    // and the spheres rolled: 14 mm of contact-point slip on a 0.29 x 0.50 m
    // box with one-hand-top (39 N of friction under 82 N of press, wrist kp
    // 7-13 N m/rad).
    // Over the last `landing_moment_fade_rad` of the tumble the moment fades
    // out: the landing face takes the box, and a wrist still holding the
    // planned friction rocked the landed box (0.03-0.07 rad/s 1 s after the
    // plan on box-30x52 against 0.0003 without the moment).
    const HandTargets& ht = plan.hand_targets[k];
    const double fade = std::clamp((tg.object->tumble_angle - tg.theta[k]) / opt.landing_moment_fade_rad, 0.0, 1.0);
    const double rad = fade * robot.hand_radius();
    plan.tau_contact.row(r) = robot.contact_torques(qk, f[0], f[1], -rad * ht.right_normal, -rad * ht.left_normal).transpose();
    const double tau = std::max(std::abs(tg.forces[k].hand_torque), tau_floor);
    for (int h = 0; h < 2; ++h) plan.ratio[h][k] = f[h].norm() / tau;
  }
  const std::vector<JointInfo>& joints = robot.joints();
  if (const JointSpeed v = fastest_joint(robot, plan); v.ratio > 1) throw PlanError("joint velocity", speed_text(robot, v));
  for (Eigen::Index j = 0; j < dof; ++j) {
    const JointInfo& info = joints[static_cast<size_t>(j)];
    // The sum is what the joint gives; each part is a channel of the table,
    // which holds it within the effort too (docs/plan-format.md). Checking the
    // sum alone passed tau_id[2] = 150.9 N m (limit 150) under an opposing
    // contact torque (a campaign object), and the table stage then refused to
    // write the plan: an error where the verdict is a joint torque refusal.
    Eigen::Index k, k_id, k_contact;
    double tmax = (plan.tau_id.col(j) + plan.tau_contact.col(j)).cwiseAbs().maxCoeff(&k);
    const double id_max = plan.tau_id.col(j).cwiseAbs().maxCoeff(&k_id);
    const double contact_max = plan.tau_contact.col(j).cwiseAbs().maxCoeff(&k_contact);
    if (id_max > tmax) tmax = id_max, k = k_id;
    if (contact_max > tmax) tmax = contact_max, k = k_contact;
    if (tmax > info.effort) {
      std::ostringstream s;
      s << info.name << " needs " << tmax << " N m at " << at_time(tg.t[static_cast<size_t>(k)]) << " (limit "
        << info.effort << ")";
      throw PlanError("joint torque", s.str());
    }
  }
}

// 6. The table: limits, joint and box servo gains, channels, encoded bytes.
void plan_stage::table(const PlanInputs& in, const PlanOptions& opt, Plan& plan) {
  const RobotModel& robot = in.robot;
  const double g = in.scene.gravity;
  const ForceTrack& tg = plan.target;
  const size_t n = tg.t.size();
  const std::vector<JointInfo>& joints = robot.joints();
  PlanTable& table = plan.table;
  table.robot_name = robot.name();
  table.robot_identity = robot.identity();
  table.period_us = static_cast<uint32_t>(std::llround(1e6 / opt.rate_hz));
  // Gains from the plan proper's postures: the lead-in's (the arms in free
  // space) halved r_shoulder_pitch's kp on seed 20261218's obj-0008 and -0012,
  // whose pushes then went over the force bound.
  const Eigen::Index lead_rows = static_cast<Eigen::Index>(plan.lead_in_samples);
  const std::vector<std::pair<float, float>> gains = joint_gains(robot, plan.q.bottomRows(plan.q.rows() - lead_rows), opt);
  for (size_t i = 0; i < joints.size(); ++i) {
    const JointInfo& j = joints[i];
    table.lower.push_back(static_cast<float>(j.lower));
    table.upper.push_back(static_cast<float>(j.upper));
    table.velocity.push_back(static_cast<float>(j.velocity));
    table.effort.push_back(static_cast<float>(j.effort));
    table.kp.push_back(gains[i].first);
    table.kd.push_back(gains[i].second);
  }
  // Box servo (Fig 11): torsional spring and damper in "weight torques".
  const double weight_torque = tg.mass * g * tg.object->ell;
  table.box_kp = static_cast<float>(opt.box_kp_weight_torques_per_rad * weight_torque);
  table.box_kd = static_cast<float>(opt.box_kd_weight_torque_s_per_rad * weight_torque);
  table.channels = standard_layout(robot.dof());
  table.samples.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(table.channels.size()));
  for (size_t c = 0; c < table.channels.size(); ++c) {
    const PlanChannel& ch = table.channels[c];
    const Eigen::Index col = static_cast<Eigen::Index>(c), i = ch.index;
    for (size_t k = 0; k < n; ++k) {
      const Eigen::Index r = static_cast<Eigen::Index>(k);
      double v = 0;
      switch (static_cast<ChannelKind>(ch.kind)) {
        case ChannelKind::Q: v = plan.q(r, i); break;
        case ChannelKind::Qd: v = plan.qd(r, i); break;
        case ChannelKind::TauId: v = plan.tau_id(r, i); break;
        case ChannelKind::TauContact: v = plan.tau_contact(r, i); break;
        case ChannelKind::BoxTheta: v = tg.theta[k]; break;
        case ChannelKind::BoxThetad: v = plan.theta_dot[k]; break;
        case ChannelKind::HandForce: v = plan.hand_force(r, i); break;
        case ChannelKind::BoxTorque: v = tg.forces[k].hand_torque; break;
        case ChannelKind::ForceTorqueRatio: v = plan.ratio[ch.index][k]; break;
        case ChannelKind::ContactActive: {
          for (size_t cc = 0; cc < in.demo.contacts.size(); ++cc)
            if (plan.hand_of[cc] == ch.index && tg.active[k][cc]) v = 1;
          break;
        }
      }
      table.samples(r, col) = v;
    }
  }
  plan.bytes = encode_plan(table, &plan.quant_error);
}

JointSpeed fastest_joint(const RobotModel& robot, const Plan& plan) {
  JointSpeed out;
  for (Eigen::Index j = 0; j < plan.qd.cols(); ++j) {
    const JointInfo& info = robot.joints()[static_cast<size_t>(j)];
    Eigen::Index k;
    const double v = plan.qd.col(j).cwiseAbs().maxCoeff(&k);
    if (v / info.velocity > out.ratio)
      out = {v / info.velocity, static_cast<size_t>(j), v, info.velocity, plan.target.t[static_cast<size_t>(k)]};
  }
  return out;
}

namespace {

// Headroom of a time scale over the one the fastest joint asks for: the IK's
// path shifts a little with the denser grid, so speeds are not exactly 1/s
// (measured on a 0.35 x 0.60 m box: 5.53 rad/s at s = 1, 4.83 at s = 1.117).
constexpr double kTimeScaleHeadroom = 1.01;

// The stages from retiming on that depend on the pace, for a time scale.
PlanOptions slowed_options(PlanOptions o, double scale) {
  // Every time of the plan scales, so the slowed plan is the unslowed one played slower.
  o.approach_time_s *= scale;
  o.landing_speed_mps /= scale;  // the landing takes scale times as long, over the same distance
  o.contact_lead_s *= scale;
  o.preload_ramp_s *= scale;
  o.landed_ramp_s *= scale;
  return o;
}

// The shifts to try after the demonstrated place (PlanOptions::max_contact_shift_m):
// step, -step, 2 step, ... with the sign that moves the hands towards the robot's
// base (the world origin) first, each keeping every hand's sphere inside the face.
std::vector<double> contact_shifts(const Demonstration& demo, const Target& target, const RobotModel& robot,
                                   const Scene& scene, const PlanOptions& opt) {
  std::vector<double> out;
  if (opt.max_contact_shift_m <= 0 || opt.contact_shift_step_m <= 0) return out;
  const double depth_scale = target.object.depth / demo.object.depth;
  double lo = -std::numeric_limits<double>::infinity(), hi = std::numeric_limits<double>::infinity();
  const double room = 0.5 * target.object.depth - robot.hand_radius() - opt.contact_shift_margin_m;
  for (const DemoContact& c : demo.contacts) {
    const double l = c.lateral * depth_scale + opt.contact_shift_m;  // where the caller already put it
    lo = std::max(lo, -room - l);
    hi = std::min(hi, room - l);
  }
  const double towards = scene.axis.dot(-scene.pivot) >= 0 ? 1.0 : -1.0;
  const int steps = static_cast<int>(std::floor(opt.max_contact_shift_m / opt.contact_shift_step_m + 1e-9));
  for (int i = 1; i <= steps; ++i)
    for (double sign : {towards, -towards}) {
      const double d = sign * i * opt.contact_shift_step_m;
      if (d >= lo - 1e-9 && d <= hi + 1e-9) out.push_back(d);
    }
  return out;
}

// One plan at opt.contact_shift_m; shift_reason goes into Plan::contact_shift_reason. (A Plan
// points into itself, ForceTrack::object: it is returned, never moved, so that those stay.)
Plan make_plan_at(const Demonstration& demo, const Target& target, const RobotModel& robot, const Scene& scene,
                  const PlanOptions& opt, const std::string& shift_reason = {}) {
  using Stage = void (*)(const PlanInputs&, const PlanOptions&, Plan&);
  static const std::pair<const char*, Stage> kStages[] = {
      {"regions", plan_stage::regions}, {"retiming", plan_stage::retiming}, {"forces", plan_stage::forces},
      {"ik", plan_stage::arm_motion},   {"dynamics", plan_stage::dynamics}, {"table", plan_stage::table}};
  const PlanInputs in{demo, target, robot, scene};
  Plan plan;
  auto last = Clock::now();
  auto timed = [&](const char* name, Stage run, const PlanOptions& o) {
    run(in, o, plan);
    const auto now = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(now - last).count();
    last = now;
    for (auto& [stage, total] : plan.stage_ms)
      if (stage == name) return void(total += ms);  // a stage run again for a slower pace
    plan.stage_ms.emplace_back(name, ms);
  };
  for (size_t i = 0; i < 4; ++i) timed(kStages[i].first, kStages[i].second, opt);  // regions .. ik
  // Joint velocity: slow the plan (uniform time scale) rather than refuse; the
  // joint speeds scale as 1/s, so a few tries settle it.
  JointSpeed v = fastest_joint(robot, plan);
  if (v.ratio > 1) {
    const JointSpeed first = v;
    for (int tries = 0; v.ratio > 1; ++tries) {
      if (plan.time_scale >= opt.max_time_scale || tries == 4) {
        std::ostringstream s;
        s.precision(3);
        s << speed_text(robot, first) << " at the demonstration's pace, and slowed " << plan.time_scale
          << "x (--max-time-scale " << opt.max_time_scale << ") " << speed_text(robot, v);
        throw PlanError("joint velocity", s.str());
      }
      plan.time_scale = std::min(opt.max_time_scale, plan.time_scale * v.ratio * kTimeScaleHeadroom);
      const PlanOptions slowed = slowed_options(opt, plan.time_scale);
      plan.example = ForceTrack{};
      plan.target = ForceTrack{};
      for (size_t i = 1; i < 4; ++i) timed(kStages[i].first, kStages[i].second, slowed);  // retiming .. ik
      v = fastest_joint(robot, plan);
    }
    plan.time_scale_reason = speed_text(robot, first) + " at the demonstration's pace";
  }
  const PlanOptions paced = slowed_options(opt, plan.time_scale);
  for (size_t i = 4; i < 6; ++i) timed(kStages[i].first, kStages[i].second, plan.time_scale == 1.0 ? opt : paced);
  plan.contact_shift_m = opt.contact_shift_m;
  plan.contact_shift_reason = shift_reason;
  return plan;
}

}  // namespace

Plan make_plan(const Demonstration& demo, const Target& target, const RobotModel& robot, const Scene& scene,
               const PlanOptions& opt) {
  auto shiftable = [](const PlanError& e) { return e.check() == "ik" || e.check() == "joint torque"; };
  try {
    return make_plan_at(demo, target, robot, scene, opt);
  } catch (const PlanError& first) {
    if (!shiftable(first)) throw;
    const std::vector<double> shifts = contact_shifts(demo, target, robot, scene, opt);
    std::string last;
    for (double d : shifts) {
      PlanOptions shifted = opt;
      shifted.contact_shift_m = opt.contact_shift_m + d;
      try {
        return make_plan_at(demo, target, robot, scene, shifted, first.what());
      } catch (const PlanError& e) {  // whatever refuses a shift (e.g. a joint velocity), the next may plan
        last = e.what();
      }
    }
    if (shifts.empty()) throw;
    std::ostringstream s;
    s.precision(3);
    const std::string what = first.what();
    s << what.substr(first.check().size() + 2) << "; with the hands shifted up to "
      << std::abs(shifts.back()) * 100 << " cm across the face (--max-contact-shift-m " << opt.max_contact_shift_m
      << "): " << last;
    throw PlanError(first.check(), s.str());
  }
}

}  // namespace exemplar
