// ArmIk: trajectory inverse kinematics, one NLopt SLSQP problem per sample k:
//   min  sum_i wp_i (q_i - ref_i)^2 + w_s |q - q_prev|^2 + w_a |q - q_pred|^2 + soft limits
//   s.t. hand_center(q, h) = target_h for each active hand,   lo + margin <= q <= hi - margin
//        max_f (n_f . p - d_f) >= r + clearance for sample points p on the arm capsules, if the
//        sample has an obstacle (gradient through the face active at the iterate)
//   + w_carry |R_h(q) m_h - n_h|^2 for each carried hand: n_h the box's surface normal
//        at its contact now, m_h that normal in the hand's frame at its first carried
//        sample; only a spin about the normal is left free, so the sphere does not roll
// q_prev is the last sample and q_pred the last two extrapolated, both shifted
// by the reference's own motion. Analytic gradients (the hand Jacobians),
// warm-started from q_pred. A sample that fails is retried from the closest
// reachable pose; if no pose brings the hands within tolerance, IkError names
// the sample. With IkOptions::max_step_s, a sample whose solution would jump
// (more than that many seconds of any joint's top speed in one sample), or
// would only reach by leaving the arm clearance, is solved again inside that
// step bound from the previous sample (continuation: the targets sub-sampled
// between the two samples, the clearance relaxed step by step to its floor),
// so that the trajectory stays on one solution branch; where none is found
// IkError says which constraint ends the branch. Why: the closest reachable
// pose ignores the clearance, so a sample that could not keep it drifted
// along the box for a while and then the full problem, solved from there,
// snapped to another branch (0.48 rad of waist yaw in one 10 ms sample).
#include "exemplar/robot/arm_ik.hpp"

#include <Eigen/Geometry>
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace exemplar {
namespace {

const char* hand_name(Hand h) { return h == Hand::Right ? "right" : "left"; }

// Sample points along one arm capsule's axis, in its link frame.
struct ArmPoints {
  std::string link;
  Eigen::Matrix3Xd offsets;
  double radius = 0;
};

std::vector<ArmPoints> arm_points(const RobotModel& robot, int points) {
  std::vector<ArmPoints> out;
  const int np = std::max(points, 2);
  for (const LinkCapsule& c : robot.arm_capsules()) {
    ArmPoints a{c.link, Eigen::Matrix3Xd(3, np), c.radius};
    for (int i = 0; i < np; ++i) a.offsets.col(i) = c.a + (c.b - c.a) * (static_cast<double>(i) / (np - 1));
    out.push_back(std::move(a));
  }
  return out;
}

// max over the half-spaces of n.p - d, and which one.
double face_value(const std::vector<Eigen::Vector4d>& planes, const Eigen::Vector3d& x, size_t* face = nullptr) {
  double best = -std::numeric_limits<double>::infinity();
  for (size_t f = 0; f < planes.size(); ++f) {
    const double v = planes[f].head<3>().dot(x) - planes[f](3);
    if (v > best) {
      best = v;
      if (face) *face = f;
    }
  }
  return best;
}

// Clearance of one capsule's points (min over them).
double capsule_clearance(const RobotModel& robot, const ArmPoints& a, const Eigen::VectorXd& q,
                         const std::vector<Eigen::Vector4d>& planes) {
  const Eigen::Matrix3Xd pts = robot.point_positions(q, a.link, a.offsets);
  double c = std::numeric_limits<double>::infinity();
  for (Eigen::Index i = 0; i < pts.cols(); ++i) c = std::min(c, face_value(planes, pts.col(i)) - a.radius);
  return c;
}

struct Problem {
  const RobotModel* robot = nullptr;
  const IkOptions* opt = nullptr;
  Eigen::VectorXd ref, prev, pred, wp, lo, hi, zone;
  Eigen::VectorXd blo, bhi;                // the solve's box if set (a step bound inside lo, hi)
  std::vector<Hand> hands;                 // active hands, constraint order
  std::vector<Eigen::Vector3d> targets;    // per active hand
  double w_smooth = 0, w_accel = 0;
  double scale = 1;                        // objective multiplier
  bool reach_only = false;                 // objective = squared distance to targets
  std::vector<ArmPoints> arms;             // every arm capsule
  std::vector<size_t> watched;             // those constrained in this solve
  const std::vector<Eigen::Vector4d>* planes = nullptr;  // this sample's obstacle
  double clearance = 0;
  size_t points = 0;                       // per capsule
  std::vector<Hand> carried;               // hands whose axis has a target this sample
  std::vector<Eigen::Vector3d> carry_local;   // per carried hand: its link-frame vector that was along the normal
  std::vector<Eigen::Vector3d> carry_normal;  // per carried hand: the surface normal now (world, unit)
};

const char* hand_link(Hand h) { return h == Hand::Right ? "r_hand" : "l_hand"; }


// A unit vector fixed in a hand's link (`local`, link frame) as a world
// vector, and if asked its 3 x dof Jacobian.
constexpr double kAxisLength = 0.1;  // m: the point's offset from the link origin

Eigen::Vector3d hand_vector(const RobotModel& robot, const Eigen::VectorXd& q, Hand h, const Eigen::Vector3d& local,
                            Eigen::MatrixXd* jacobian = nullptr) {
  Eigen::Matrix3Xd offsets = Eigen::Matrix3Xd::Zero(3, 2);
  offsets.col(1) = kAxisLength * local;
  const Eigen::Matrix3Xd p = robot.point_positions(q, hand_link(h), offsets, jacobian);
  if (jacobian) *jacobian = Eigen::MatrixXd((jacobian->middleRows<3>(3) - jacobian->middleRows<3>(0)) / kAxisLength);
  return (p.col(1) - p.col(0)) / kAxisLength;
}

// The hand link's world rotation (columns: its x, y, z axes).
Eigen::Matrix3d hand_rotation(const RobotModel& robot, const Eigen::VectorXd& q, Hand h) {
  Eigen::Matrix3d R;
  for (int i = 0; i < 3; ++i) R.col(i) = hand_vector(robot, q, h, Eigen::Vector3d::Unit(i));
  return R;
}

double objective(unsigned n, const double* x, double* grad, void* data) {
  const Problem& p = *static_cast<const Problem*>(data);
  Eigen::Map<const Eigen::VectorXd> q(x, n);
  if (p.reach_only) {
    double f = 0;
    Eigen::VectorXd g = 1e-6 * (q - p.prev);  // a whisper of smoothness keeps it well posed
    f += 0.5e-6 * (q - p.prev).squaredNorm();
    for (size_t k = 0; k < p.hands.size(); ++k) {
      const Eigen::Vector3d e = p.robot->hand_center(q, p.hands[k]) - p.targets[k];
      f += e.squaredNorm();
      if (grad) g += 2 * p.robot->hand_jacobian(q, p.hands[k]).transpose() * e;
    }
    if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = g;
    return f;
  }
  const Eigen::VectorXd dr = q - p.ref, ds = q - p.prev, da = q - p.pred;
  double f = (p.wp.array() * dr.array().square()).sum() + p.w_smooth * ds.squaredNorm() +
             p.w_accel * da.squaredNorm();
  Eigen::VectorXd g;
  if (grad) g = 2 * (p.wp.array() * dr.array()).matrix() + 2 * p.w_smooth * ds + 2 * p.w_accel * da;
  for (size_t k = 0; k < p.carried.size(); ++k) {
    Eigen::MatrixXd J;
    const Eigen::Vector3d e = hand_vector(*p.robot, q, p.carried[k], p.carry_local[k], grad ? &J : nullptr) - p.carry_normal[k];
    f += p.opt->w_carry * e.squaredNorm();
    if (grad) g += 2 * p.opt->w_carry * (J.transpose() * e);
  }
  for (unsigned i = 0; i < n; ++i) {  // soft limits: cubic (C2, no kink) inside the zone next to each bound
    const double z = p.zone(i);
    if (z <= 0) continue;
    const double below = (p.lo(i) + z - q(i)) / z, above = (q(i) - (p.hi(i) - z)) / z;
    if (below > 0) {
      f += p.opt->w_limit * below * below * below;
      if (grad) g(i) -= 3 * p.opt->w_limit * below * below / z;
    }
    if (above > 0) {
      f += p.opt->w_limit * above * above * above;
      if (grad) g(i) += 3 * p.opt->w_limit * above * above / z;
    }
  }
  // Scaled so that the objective's Hessian is about the identity, SLSQP's
  // initial quasi-Newton guess: a warm-started sample then converges in a few steps.
  if (grad) Eigen::Map<Eigen::VectorXd>(grad, n) = p.scale * g;
  return p.scale * f;
}

void constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const Problem& p = *static_cast<const Problem*>(data);
  Eigen::Map<const Eigen::VectorXd> q(x, n);
  for (size_t k = 0; k < p.hands.size() && 3 * k < m; ++k) {
    Eigen::Map<Eigen::Vector3d>(result + 3 * k) = p.robot->hand_center(q, p.hands[k]) - p.targets[k];
    if (grad)  // row-major m x n: grad[r * n + j] = d c_r / d q_j
      Eigen::Map<Eigen::Matrix<double, 3, Eigen::Dynamic, Eigen::RowMajor>>(grad + 3 * k * n, 3, n) =
          p.robot->hand_jacobian(q, p.hands[k]);
  }
}

// c_r = r + clearance - max_f (n_f . p_r - d_f) <= 0 for every watched capsule point.
void clearance_constraints(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const Problem& p = *static_cast<const Problem*>(data);
  Eigen::Map<const Eigen::VectorXd> q(x, n);
  Eigen::MatrixXd J;
  unsigned r = 0;
  for (size_t w : p.watched) {
    const ArmPoints& a = p.arms[w];
    const Eigen::Matrix3Xd pts = p.robot->point_positions(q, a.link, a.offsets, grad ? &J : nullptr);
    for (Eigen::Index i = 0; i < pts.cols() && r < m; ++i, ++r) {
      size_t f = 0;
      result[r] = a.radius + p.clearance - face_value(*p.planes, pts.col(i), &f);
      if (grad)
        Eigen::Map<Eigen::RowVectorXd>(grad + r * n, n) = -(*p.planes)[f].head<3>().transpose() * J.middleRows<3>(3 * i);
    }
  }
}

// Runs SLSQP from x0 (clamped into the bounds); returns the final point.
Eigen::VectorXd run(Problem& p, const Eigen::VectorXd& x0, int max_evaluations) {
  const unsigned n = static_cast<unsigned>(x0.size());
  const Eigen::VectorXd& lo = p.blo.size() ? p.blo : p.lo;
  const Eigen::VectorXd& hi = p.bhi.size() ? p.bhi : p.hi;
  nlopt::opt opt(nlopt::LD_SLSQP, n);
  opt.set_lower_bounds(std::vector<double>(lo.data(), lo.data() + n));
  opt.set_upper_bounds(std::vector<double>(hi.data(), hi.data() + n));
  opt.set_min_objective(objective, &p);
  if (!p.reach_only && !p.hands.empty())
    opt.add_equality_mconstraint(constraints, &p, std::vector<double>(3 * p.hands.size(), 1e-7));
  if (!p.reach_only && !p.watched.empty())
    opt.add_inequality_mconstraint(clearance_constraints, &p, std::vector<double>(p.watched.size() * p.points, 1e-7));
  opt.set_xtol_abs(1e-6);
  opt.set_ftol_abs(1e-14);
  opt.set_maxeval(max_evaluations);
  std::vector<double> x(n);
  for (unsigned i = 0; i < n; ++i) x[i] = std::clamp(x0(i), lo(i), hi(i));
  double f = 0;
  try {
    opt.optimize(x, f);
  } catch (const std::exception&) {
    // roundoff_limited and friends: x holds the last iterate; the caller checks it.
  }
  return Eigen::Map<Eigen::VectorXd>(x.data(), n);
}

// Largest distance from an active hand to its target, and which hand.
std::pair<double, Hand> worst(const Problem& p, const Eigen::VectorXd& q) {
  std::pair<double, Hand> w{0.0, Hand::Right};
  for (size_t k = 0; k < p.hands.size(); ++k) {
    const double d = (p.robot->hand_center(q, p.hands[k]) - p.targets[k]).norm();
    if (d > w.first) w = {d, p.hands[k]};
  }
  return w;
}

bool finite(const Eigen::VectorXd& q) { return q.allFinite(); }

// Capsules within `watch` of violating their clearance at q.
std::vector<size_t> near_capsules(const Problem& p, const Eigen::VectorXd& q, double watch) {
  std::vector<size_t> out;
  if (!p.planes || p.planes->empty()) return out;
  for (size_t c = 0; c < p.arms.size(); ++c)
    if (capsule_clearance(*p.robot, p.arms[c], q, *p.planes) < p.clearance + watch) out.push_back(c);
  return out;
}

}  // namespace

double arm_clearance(const RobotModel& robot, const Eigen::VectorXd& q, const std::vector<Eigen::Vector4d>& obstacle,
                     int points) {
  double c = std::numeric_limits<double>::infinity();
  if (obstacle.empty()) return c;
  for (const ArmPoints& a : arm_points(robot, points)) c = std::min(c, capsule_clearance(robot, a, q, obstacle));
  return c;
}

IkError::IkError(size_t sample_, Hand hand_, double distance_, const std::string& what, std::string reason_)
    : std::runtime_error(what), sample(sample_), hand(hand_), distance(distance_), reason(std::move(reason_)) {}

ArmIk::ArmIk(const RobotModel& robot, IkOptions options) : robot_(robot), options_(std::move(options)) {}

std::vector<Eigen::VectorXd> ArmIk::solve(const std::vector<HandTargets>& targets,
                                          const std::vector<Eigen::VectorXd>* reference) const {
  const auto n = static_cast<Eigen::Index>(robot_.dof());
  if (reference && reference->size() != targets.size())
    throw std::invalid_argument("ArmIk: the reference has " + std::to_string(reference->size()) +
                                " samples, the targets " + std::to_string(targets.size()));
  const Eigen::VectorXd posture = options_.posture.size() ? options_.posture : robot_.home();
  if (posture.size() != n) throw std::invalid_argument("ArmIk: the posture needs one angle per joint");

  Problem p;
  p.robot = &robot_;
  p.opt = &options_;
  p.lo.resize(n);
  p.hi.resize(n);
  p.zone.resize(n);
  p.wp.resize(n);
  for (Eigen::Index i = 0; i < n; ++i) {
    const JointInfo& j = robot_.joints()[static_cast<size_t>(i)];
    const double margin = std::min(options_.limit_margin, 0.25 * (j.upper - j.lower));
    p.lo(i) = j.lower + margin;
    p.hi(i) = j.upper - margin;
    p.zone(i) = std::min(options_.limit_zone, 0.25 * (p.hi(i) - p.lo(i)));
    p.wp(i) = options_.w_posture * (i < 3 ? options_.waist_factor : 1.0);
  }
  auto clamp = [&](const Eigen::VectorXd& q) { return q.cwiseMax(p.lo).cwiseMin(p.hi); };
  p.arms = arm_points(robot_, options_.capsule_points);
  p.points = static_cast<size_t>(std::max(options_.capsule_points, 2));
  p.clearance = options_.arm_clearance;
  // A capsule further than this from its clearance at the warm start is left
  // out of the sample's problem (checked after the solve).
  constexpr double kWatch = 0.08;
  std::vector<Eigen::VectorXd> out;
  out.reserve(targets.size());
  constexpr double kClearanceSlack = 2e-4;  // m an accepted solve may fall short of its clearance

  // Continuity (IkOptions::max_step_s): the largest step per sample, per joint.
  Eigen::VectorXd step(n);
  for (Eigen::Index i = 0; i < n; ++i) step(i) = options_.max_step_s * robot_.joints()[static_cast<size_t>(i)].velocity;
  auto box_around = [&](const Eigen::VectorXd& from) {
    p.blo = (from - step).cwiseMax(p.lo);
    p.bhi = (from + step).cwiseMin(p.hi);
  };
  auto clearance_of = [&](const Eigen::VectorXd& q, size_t* which) {
    double c = std::numeric_limits<double>::infinity();
    if (!p.planes || p.planes->empty()) return c;
    for (size_t a = 0; a < p.arms.size(); ++a) {
      const double ca = capsule_clearance(robot_, p.arms[a], q, *p.planes);
      if (ca < c) c = ca, *which = a;
    }
    return c;
  };
  // Hands on their targets and every capsule clear of the obstacle by `clearance`.
  auto good = [&](const Eigen::VectorXd& q, double clearance) {
    size_t a = 0;
    return finite(q) && worst(p, q).first <= options_.tolerance && clearance_of(q, &a) >= clearance - kClearanceSlack;
  };
  auto joint_list = [&](const std::vector<size_t>& js) {
    std::string s;
    for (size_t i = 0; i < js.size(); ++i) s += (i ? ", " : "") + robot_.joints()[js[i]].name;
    return s;
  };

  // The clearance kept at the last sample: relaxed by a continuation, it comes
  // back by kRecover per sample (at once it would be a jump of its own).
  constexpr double kRecover = 5e-4;  // m
  // A continuation takes at once a solution that moves at most this fraction
  // of the step bound; otherwise the gentlest step found over the clearances
  // (a higher clearance can be kept only by hurrying round a fold of its branch).
  constexpr double kGentle = 0.25;
  double clearance_now = options_.arm_clearance;
  // Sample k within the step bound around sample k-1 (see the file comment);
  // p holds sample k's problem. Throws IkError if no continuous solution is found.
  auto continuation = [&](size_t k, const Eigen::VectorXd& x0, int evals) -> Eigen::VectorXd {
    const Eigen::VectorXd& q0 = out[k - 1];
    const HandTargets& a = targets[k - 1];
    const HandTargets& b = targets[k];
    const bool same_hands = a.right_active == b.right_active && a.left_active == b.left_active &&
                            a.obstacle.size() == b.obstacle.size();
    const std::vector<Eigen::Vector3d> goal = p.targets;
    const std::vector<Eigen::Vector4d>* planes = p.planes;
    const std::vector<size_t> watched = p.watched;
    const double full = p.clearance;
    // Clearances tried, from this sample's down: the last sample's, then down to the floor.
    std::vector<double> ladder{full};
    if (planes && !planes->empty())
      for (double c : {full - kRecover, 0.5 * (full + options_.clearance_floor), options_.clearance_floor})
        if (c < ladder.back() - 1e-9 && c >= options_.clearance_floor - 1e-9) ladder.push_back(c);
    std::vector<Eigen::Vector4d> mid;
    constexpr int kSubsteps = 4;
    // Over the levels: the first within kGentle of the step bound, else the gentlest.
    Eigen::VectorXd best;
    double best_clearance = full;
    double best_ratio = std::numeric_limits<double>::infinity();
    box_around(q0);
    for (double c : ladder) {
      Eigen::VectorXd found;
      p.clearance = c;
      p.watched.resize(p.arms.size());
      for (size_t i = 0; i < p.arms.size(); ++i) p.watched[i] = i;
      for (const Eigen::VectorXd& start : {x0, q0}) {
        const Eigen::VectorXd q = run(p, start, evals);
        if (good(q, c)) {
          found = q;
          break;
        }
      }
      if (found.size() == 0 && same_hands) {
        // Sub-sampled: the targets (and the obstacle) moved from sample k-1's
        // to k's in small steps, each solve starting from the last.
        Eigen::VectorXd cur = q0;
        bool ok = true;
        for (int i = 1; i <= kSubsteps && ok; ++i) {
          const double s = static_cast<double>(i) / kSubsteps;
          size_t h = 0;
          if (a.right_active) p.targets[h] = (1 - s) * a.right + s * b.right, ++h;
          if (a.left_active) p.targets[h] = (1 - s) * a.left + s * b.left, ++h;
          if (planes && !planes->empty()) {
            mid.resize(planes->size());
            for (size_t f = 0; f < mid.size(); ++f) {
              const Eigen::Vector3d nf = ((1 - s) * a.obstacle[f].head<3>() + s * b.obstacle[f].head<3>()).normalized();
              mid[f] << nf, (1 - s) * a.obstacle[f](3) + s * b.obstacle[f](3);
            }
            p.planes = &mid;
          }
          cur = run(p, cur, evals);
          ok = good(cur, c);
        }
        p.targets = goal;
        p.planes = planes;
        if (ok) found = cur;
      }
      if (found.size() == 0) continue;
      const double ratio = (found - q0).cwiseAbs().cwiseQuotient(step).maxCoeff();
      if (ratio < best_ratio) best = found, best_ratio = ratio, best_clearance = c;
      if (ratio <= kGentle) break;
    }
    p.clearance = full;
    if (best.size()) {
      clearance_now = best_clearance;
      return best;
    }
    p.watched = watched;
    // None: the closest continuous pose that reaches says which constraint ends the branch.
    p.reach_only = true;
    const Eigen::VectorXd reach = run(p, q0, 4 * evals);
    p.reach_only = false;
    const auto [d, h] = worst(p, reach);
    char text[320];
    if (d > options_.tolerance || !finite(reach)) {
      std::vector<size_t> at_limit, at_step;
      for (Eigen::Index i = 0; i < n; ++i) {
        if (reach(i) <= p.lo(i) + 1e-4 || reach(i) >= p.hi(i) - 1e-4) at_limit.push_back(static_cast<size_t>(i));
        else if (reach(i) <= p.blo(i) + 1e-6 || reach(i) >= p.bhi(i) - 1e-6) at_step.push_back(static_cast<size_t>(i));
      }
      if (!at_limit.empty()) {
        std::snprintf(text, sizeof text, "IK joint limit at sample %zu: the %s hand stays %.0f mm from its contact point "
                      "on a continuous motion, %s at %s limit", k, hand_name(h), d * 1000, joint_list(at_limit).c_str(),
                      at_limit.size() > 1 ? "their" : "its");
        throw IkError(k, h, d, text, "joint limit");
      }
      std::snprintf(text, sizeof text, "IK discontinuous at sample %zu: the %s hand reaches its contact point only by "
                    "a jump (a continuous motion stays %.0f mm from it; %s at %.3g s of top speed per sample)", k,
                    hand_name(h), d * 1000, joint_list(at_step).c_str(), options_.max_step_s);
      throw IkError(k, h, d, text, "continuity");
    }
    size_t arm = 0;
    const double c = clearance_of(reach, &arm);
    std::snprintf(text, sizeof text, "IK clearance at sample %zu: the %s cannot keep %.0f mm from the box on a "
                  "continuous motion (the closest pose that reaches is %.1f mm %s it)", k, p.arms[arm].link.c_str(),
                  options_.clearance_floor * 1000, std::abs(c) * 1000, c < 0 ? "into" : "from");
    throw IkError(k, h, 0.0, text, "clearance");
  };

  // Per hand: its axis and the box rotation at its first carried sample.
  struct Carry {
    bool started = false;
    Eigen::Vector3d local;     // the contact normal at the first carried sample, in the hand's link frame
  } carry[2];
  Eigen::VectorXd ref1, ref2;  // the reference one and two samples back
  for (size_t k = 0; k < targets.size(); ++k) {
    const Eigen::VectorXd& r = reference ? (*reference)[k] : posture;
    if (r.size() != n) throw std::invalid_argument("ArmIk: reference sample " + std::to_string(k) + " has the wrong size");
    ref2 = ref1;
    ref1 = p.ref;
    p.ref = clamp(r);
    // Velocity and acceleration are measured against the reference's own, so
    // that following a moving reference does not lag. The first sample has
    // no past: it is the pure posture solution, the state the later samples
    // would relax to, so that they start without a transient; the second
    // starts at rest.
    if (k == 0) {
      p.prev = p.pred = p.ref;
    } else {
      const Eigen::VectorXd v = k >= 2 ? Eigen::VectorXd(out[k - 1] - out[k - 2] - (ref1 - ref2)) : Eigen::VectorXd::Zero(n);
      p.prev = out[k - 1] + (p.ref - ref1);
      p.pred = p.prev + v;
    }
    p.w_smooth = k ? options_.w_smooth : 0.0;
    p.w_accel = k ? options_.w_accel : 0.0;
    p.scale = 0.5 / (p.w_smooth + p.w_accel + p.wp.mean());
    p.hands.clear();
    p.targets.clear();
    if (targets[k].right_active) p.hands.push_back(Hand::Right), p.targets.push_back(targets[k].right);
    if (targets[k].left_active) p.hands.push_back(Hand::Left), p.targets.push_back(targets[k].left);
    p.carried.clear();
    p.carry_local.clear();
    p.carry_normal.clear();
    for (Hand h : {Hand::Right, Hand::Left}) {
      Carry& c = carry[static_cast<int>(h)];
      if (!(h == Hand::Right ? targets[k].right_carried : targets[k].left_carried)) {
        c.started = false;
        continue;
      }
      if (!c.started) continue;  // its first carried sample: free, and recorded below
      p.carried.push_back(h);
      p.carry_local.push_back(c.local);
      p.carry_normal.push_back(h == Hand::Right ? targets[k].right_normal : targets[k].left_normal);
    }

    // The first sample may be far from the reference: give it more evaluations.
    const int evals = k ? options_.max_evaluations : 4 * options_.max_evaluations;
    p.reach_only = false;
    // Start from the extrapolation: nearly feasible and nearly optimal.
    const Eigen::VectorXd x0 = clamp(p.pred);
    p.planes = &targets[k].obstacle;
    p.clearance = std::min(options_.arm_clearance, clearance_now + kRecover);
    clearance_now = p.clearance;
    p.watched = near_capsules(p, x0, kWatch);
    Eigen::VectorXd q = run(p, x0, evals);
    if (!finite(q) || worst(p, q).first > options_.tolerance) {
      // Closest pose first (unconstrained, bounded), then the full problem from there.
      p.reach_only = true;
      const Eigen::VectorXd reach = run(p, p.prev, 4 * options_.max_evaluations);
      p.reach_only = false;
      const auto [d, h] = worst(p, reach);
      if (!finite(reach) || d > options_.tolerance) {
        std::string what = "IK unreachable at sample " + std::to_string(k) + ":";
        const char* sep = " ";
        for (size_t i = 0; i < p.hands.size(); ++i) {
          const double di = (robot_.hand_center(reach, p.hands[i]) - p.targets[i]).norm();
          if (di <= options_.tolerance) continue;
          char mm[32];
          std::snprintf(mm, sizeof mm, "%.0f", di * 1000);
          what += sep + std::string(hand_name(p.hands[i])) + " hand " + mm + " mm from its contact point";
          sep = ", ";
        }
        throw IkError(k, h, d, what);
      }
      q = run(p, reach, 4 * options_.max_evaluations);
      if (!finite(q) || worst(p, q).first > options_.tolerance) q = reach;
    }
    const bool bounded = k > 0 && options_.max_step_s > 0;
    // While the clearance comes back from a relaxation, only a gentle step is
    // taken as is (a hurried one is the branch folding again).
    const double allowed = p.clearance < options_.arm_clearance ? kGentle : 1.0;
    if (bounded && !(good(q, p.clearance) && (q - out[k - 1]).cwiseAbs().cwiseQuotient(step).maxCoeff() <= allowed + 1e-9))
      q = continuation(k, x0, evals);
    if (bounded) box_around(out[k - 1]);
    // A capsule left out that came too close: solve again with every capsule.
    if (p.watched.size() < p.arms.size() && finite(q)) {
      const std::vector<size_t> near = near_capsules(p, q, 0.0);
      if (std::any_of(near.begin(), near.end(), [&](size_t c) {
            return std::find(p.watched.begin(), p.watched.end(), c) == p.watched.end();
          })) {
        p.watched.resize(p.arms.size());
        for (size_t c = 0; c < p.arms.size(); ++c) p.watched[c] = c;
        const Eigen::VectorXd q2 = run(p, q, 4 * options_.max_evaluations);
        if (finite(q2) && worst(p, q2).first <= options_.tolerance) q = q2;
      }
    }
    p.blo.resize(0);
    p.bhi.resize(0);
    // The first sample has no branch to keep yet: if its solve could not
    // clear the box (the closest reachable pose was kept), try other starts,
    // so that the trajectory does not begin inside the box and jump out of it.
    if (k == 0 && options_.max_step_s > 0 && !good(q, p.clearance)) {
      p.watched.resize(p.arms.size());
      for (size_t c = 0; c < p.arms.size(); ++c) p.watched[c] = c;
      double best = std::numeric_limits<double>::infinity();
      for (int s = 1; s <= 16; ++s) {
        Eigen::VectorXd x = p.ref;
        for (Eigen::Index i = 0; i < n; ++i) x(i) += 0.6 * std::sin(1.7 * s * static_cast<double>(i + 1) + s);
        const Eigen::VectorXd qs = run(p, clamp(x), evals);
        const double cost = (p.wp.array() * (qs - p.ref).array().square()).sum();
        if (good(qs, p.clearance) && cost < best) best = cost, q = qs;
      }
    }
    for (Hand h : {Hand::Right, Hand::Left}) {
      Carry& c = carry[static_cast<int>(h)];
      if ((h == Hand::Right ? targets[k].right_carried : targets[k].left_carried) && !c.started) {
        c.started = true;
        c.local = hand_rotation(robot_, q, h).transpose() * (h == Hand::Right ? targets[k].right_normal : targets[k].left_normal);
      }
    }
    out.push_back(q);
  }
  return out;
}

}  // namespace exemplar
