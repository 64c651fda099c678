// Per-instant force optimisation (Sec 3.4) with NLopt's SLSQP, plus an exact
// polish onto the active set (SLSQP stops at a tolerance; the plan needs
// equilibrium to rounding).
#include "exemplar/planner/contact_forces.hpp"

#include "exemplar/common/geometry.hpp"

#include <Eigen/Dense>
#include <nlopt.hpp>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace exemplar {

namespace {

// The LP, scaled by the weight m g:  min c.x  s.t.  E x = e,  A x <= 0,  x_n >= lower_n.
// x = [n_1, t_1, ..., n_H, t_H, n_g, t_g] for the active hands and the ground.
struct Lp {
  Eigen::VectorXd c;
  Eigen::MatrixXd E;
  Eigen::Vector3d e;
  Eigen::MatrixXd A;          // rows: t - mu n <= 0, -t - mu n <= 0 per contact
  std::vector<int> normals;   // indices of the n variables
  Eigen::VectorXd lower;      // lower bound of every variable (n: 0 or the preload; t: -inf)
};

struct Data {
  const Lp* lp;
};

double objective(unsigned n, const double* x, double* grad, void* data) {
  const Lp& lp = *static_cast<Data*>(data)->lp;
  if (grad) std::copy(lp.c.data(), lp.c.data() + n, grad);
  return lp.c.dot(Eigen::Map<const Eigen::VectorXd>(x, n));
}

void equalities(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const Lp& lp = *static_cast<Data*>(data)->lp;
  const Eigen::Map<const Eigen::VectorXd> xv(x, n);
  Eigen::Map<Eigen::VectorXd>(result, m) = lp.E * xv - lp.e;
  if (grad) Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, m, n) = lp.E;
}

void inequalities(unsigned m, double* result, unsigned n, const double* x, double* grad, void* data) {
  const Lp& lp = *static_cast<Data*>(data)->lp;
  const Eigen::Map<const Eigen::VectorXd> xv(x, n);
  Eigen::Map<Eigen::VectorXd>(result, m) = lp.A * xv;
  if (grad) Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(grad, m, n) = lp.A;
}

double violation(const Lp& lp, const Eigen::VectorXd& x) {
  double v = (lp.E * x - lp.e).cwiseAbs().maxCoeff();
  if (lp.A.rows()) v = std::max(v, (lp.A * x).maxCoeff());
  for (int i : lp.normals) v = std::max(v, lp.lower(i) - x(i));
  return v;
}

// Project x onto {E x = e} and the constraints active at x (min-norm correction).
Eigen::VectorXd polish(const Lp& lp, const Eigen::VectorXd& x) {
  constexpr double kActive = 1e-7;
  std::vector<Eigen::VectorXd> rows;
  std::vector<double> rhs;
  for (int k = 0; k < lp.E.rows(); ++k) { rows.push_back(lp.E.row(k)); rhs.push_back(lp.e(k)); }
  for (int k = 0; k < lp.A.rows(); ++k)
    if (lp.A.row(k).dot(x) > -kActive) { rows.push_back(lp.A.row(k)); rhs.push_back(0); }
  for (int i : lp.normals)
    if (x(i) < lp.lower(i) + kActive) {
      Eigen::VectorXd r = Eigen::VectorXd::Zero(x.size());
      r(i) = 1;
      rows.push_back(r);
      rhs.push_back(lp.lower(i));
    }
  Eigen::MatrixXd M(static_cast<Eigen::Index>(rows.size()), x.size());
  Eigen::VectorXd b(static_cast<Eigen::Index>(rows.size()));
  for (size_t k = 0; k < rows.size(); ++k) {
    M.row(static_cast<Eigen::Index>(k)) = rows[k].transpose();
    b(static_cast<Eigen::Index>(k)) = rhs[k];
  }
  const Eigen::VectorXd delta = M.completeOrthogonalDecomposition().solve(b - M * x);
  return x + delta;
}

}  // namespace

ForceSolution solve_contact_forces(const ForceProblem& pb) {
  const Object& obj = *pb.object;
  const double W = pb.mass * pb.gravity;
  std::vector<size_t> active;
  for (size_t h = 0; h < pb.hands.size(); ++h)
    if (pb.hands[h].active) active.push_back(h);
  const Eigen::Index n = static_cast<Eigen::Index>(2 * active.size() + 2);

  Lp lp;
  lp.c = Eigen::VectorXd::Zero(n);
  lp.lower = Eigen::VectorXd::Constant(n, -1e3);
  lp.E = Eigen::MatrixXd::Zero(3, n);
  lp.A = Eigen::MatrixXd::Zero(2 * static_cast<Eigen::Index>(active.size()) + 2, n);
  // Contact k: normal N, tangent T (N rotated +90 deg), lever r from the pivot.
  auto add_contact = [&](Eigen::Index k, const Vec2& N, const Vec2& r, double mu) {
    const Vec2 T(-N.y(), N.x());
    const Eigen::Index in = 2 * k, it = 2 * k + 1;
    lp.E.block<2, 1>(0, in) = N;
    lp.E.block<2, 1>(0, it) = T;
    lp.E(2, in) = cross2(r, N);
    lp.E(2, it) = cross2(r, T);
    lp.A(2 * k, it) = 1;
    lp.A(2 * k, in) = -mu;
    lp.A(2 * k + 1, it) = -1;
    lp.A(2 * k + 1, in) = -mu;
    lp.normals.push_back(static_cast<int>(in));
    lp.lower(in) = 0;
  };
  for (size_t k = 0; k < active.size(); ++k) {
    const HandContact& hc = pb.hands[active[k]];
    add_contact(static_cast<Eigen::Index>(k), rotate(hc.normal, pb.rotation),
                rotate(hc.point - obj.pivot(), pb.rotation), pb.mu_hand);
    lp.c(2 * static_cast<Eigen::Index>(k)) = 1;
    lp.lower(2 * static_cast<Eigen::Index>(k)) = (hc.min_normal >= 0 ? hc.min_normal : pb.min_normal) / W;
  }
  add_contact(static_cast<Eigen::Index>(active.size()), Vec2(0, 1), Vec2::Zero(), pb.mu_ground);
  // Weight (0, -1) at the COM, moved to the right-hand side, plus the inertial
  // wrench (zero when quasistatic): sum F = m a_com - m g, sum r x F = I_p alpha - r_c x m g.
  const Vec2 rc = rotate(obj.com - obj.pivot(), pb.rotation);
  const Vec2 a_com = pb.alpha * Vec2(-rc.y(), rc.x()) - pb.omega * pb.omega * rc;
  const double i_pivot = pb.inertia + pb.mass * rc.squaredNorm();
  lp.e = Eigen::Vector3d(pb.mass * a_com.x() / W, 1 + pb.mass * a_com.y() / W,
                         i_pivot * pb.alpha / W - cross2(rc, Vec2(0, -1)));

  Data data{&lp};
  std::vector<double> x(static_cast<size_t>(n), 0.0);
  x[static_cast<size_t>(n - 2)] = 1;  // start with the ground carrying the weight,
  for (int i : lp.normals) x[static_cast<size_t>(i)] = std::max(x[static_cast<size_t>(i)], lp.lower(i));  // inside the bounds
  if (n > 3) {  // with only the ground there is nothing to optimise: E x = e decides
    nlopt::opt opt(nlopt::LD_SLSQP, static_cast<unsigned>(n));
    std::vector<double> lower(lp.lower.data(), lp.lower.data() + n), upper(static_cast<size_t>(n), 1e3);
    opt.set_lower_bounds(lower);
    opt.set_upper_bounds(upper);
    opt.set_min_objective(objective, &data);
    opt.add_equality_mconstraint(equalities, &data, std::vector<double>(3, 1e-12));
    opt.add_inequality_mconstraint(inequalities, &data,
                                   std::vector<double>(static_cast<size_t>(lp.A.rows()), 1e-12));
    opt.set_xtol_abs(1e-13);
    opt.set_ftol_abs(1e-14);
    opt.set_maxeval(1000);
    double f = 0;
    try {
      opt.optimize(x, f);
    } catch (const std::exception&) {
      // SLSQP reports "more than 3 iterations in the line search" and similar as
      // exceptions; what counts is whether the point it reached is feasible.
    }
  }
  Eigen::VectorXd xv = Eigen::Map<Eigen::VectorXd>(x.data(), n);
  const Eigen::VectorXd polished = polish(lp, xv);
  if (violation(lp, polished) <= 1e-12 && lp.c.dot(polished) <= lp.c.dot(xv) + 1e-9) xv = polished;
  const double viol = violation(lp, xv);
  if (!(viol <= 1e-9)) {
    std::ostringstream s;
    s << "no contact forces hold the object at rotation " << pb.rotation * 180 / M_PI
      << " deg (constraint violation " << viol * W << " N)";
    throw ForceError(s.str());
  }

  ForceSolution sol;
  sol.hand_force.assign(pb.hands.size(), Vec2::Zero());
  sol.normal.assign(pb.hands.size(), 0.0);
  sol.tangential.assign(pb.hands.size(), 0.0);
  for (size_t k = 0; k < active.size(); ++k) {
    const size_t h = active[k];
    const Vec2 N = rotate(pb.hands[h].normal, pb.rotation), T(-N.y(), N.x());
    const double fn = W * std::max(0.0, xv(2 * static_cast<Eigen::Index>(k)));
    const double ft = W * xv(2 * static_cast<Eigen::Index>(k) + 1);
    sol.normal[h] = fn;
    sol.tangential[h] = ft;
    sol.hand_force[h] = fn * N + ft * T;
    sol.hand_torque += cross2(rotate(pb.hands[h].point - obj.pivot(), pb.rotation), sol.hand_force[h]);
    sol.objective += fn;
  }
  const Eigen::Index g = static_cast<Eigen::Index>(active.size());
  sol.ground_force = W * Vec2(xv(2 * g + 1) * -1.0, xv(2 * g));  // N = (0,1), T = (-1, 0)
  // Equilibrium residual in physical units.
  Vec2 fsum = sol.ground_force + Vec2(0, -W);
  double tau = cross2(rc, Vec2(0, -W));
  for (size_t h = 0; h < pb.hands.size(); ++h) {
    fsum += sol.hand_force[h];
    tau += cross2(rotate(pb.hands[h].point - obj.pivot(), pb.rotation), sol.hand_force[h]);
  }
  fsum -= pb.mass * a_com;
  tau -= i_pivot * pb.alpha;
  sol.residual = std::max(fsum.cwiseAbs().maxCoeff(), std::abs(tau));
  return sol;
}

}  // namespace exemplar

namespace exemplar {

double planar_inertia(const Object& o, double mass) {
  // Second moments of the polygon about its COM (shoelace sums), scaled to the mass.
  double area = 0, j = 0;
  const size_t n = o.vertices.size();
  for (size_t i = 0; i < n; ++i) {
    const Vec2 p = o.vertices[i] - o.com, q = o.vertices[(i + 1) % n] - o.com;
    const double c = cross2(p, q);
    area += 0.5 * c;
    j += c * (p.squaredNorm() + p.dot(q) + q.squaredNorm()) / 12.0;
  }
  return mass * j / area;
}

}  // namespace exemplar

namespace exemplar {

double max_preload_scale(const ForceProblem& pb) {
  // Cone-edge form: lambda >= 0 per edge (two per active hand, two for the
  // ground), each hand edge carrying a unit normal force. Maximise f subject
  // to sum lambda_e w_e = e (equilibrium, physical units) and each hand's
  // normal force - f * its least normal force = slack >= 0. Every vertex of
  // that polyhedron is a basic solution; at most 9 variables and 5 rows, so
  // all bases are enumerated (exact to rounding, no solver tolerance).
  const Object& obj = *pb.object;
  const double W = pb.mass * pb.gravity;
  std::vector<Eigen::Vector3d> cols;
  std::vector<int> hand_of;  // per edge column: active-hand index, -1 ground
  std::vector<double> least;
  int hands = 0;
  for (const HandContact& hc : pb.hands) {
    if (!hc.active) continue;
    const Vec2 N = rotate(hc.normal, pb.rotation), T(-N.y(), N.x());
    const Vec2 r = rotate(hc.point - obj.pivot(), pb.rotation);
    for (double sg : {1.0, -1.0}) {
      const Vec2 f = N + sg * pb.mu_hand * T;
      cols.emplace_back(f.x(), f.y(), cross2(r, f));
      hand_of.push_back(hands);
    }
    least.push_back(hc.min_normal >= 0 ? hc.min_normal : pb.min_normal);
    ++hands;
  }
  for (double sg : {1.0, -1.0}) {
    const Vec2 f = Vec2(0, 1) + sg * pb.mu_ground * Vec2(-1, 0);
    cols.emplace_back(f.x(), f.y(), 0.0);
    hand_of.push_back(-1);
  }
  const Vec2 rc = rotate(obj.com - obj.pivot(), pb.rotation);
  const Vec2 a_com = pb.alpha * Vec2(-rc.y(), rc.x()) - pb.omega * pb.omega * rc;
  const double i_pivot = pb.inertia + pb.mass * rc.squaredNorm();
  const Eigen::Vector3d e(pb.mass * a_com.x(), W + pb.mass * a_com.y(), i_pivot * pb.alpha - cross2(rc, Vec2(0, -W)));
  // Variables: edges, then f, then one slack per hand. Rows: 3 equilibrium + hands.
  const int ne = static_cast<int>(cols.size()), nv = ne + 1 + hands, rows = 3 + hands;
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(rows, nv);
  Eigen::VectorXd b = Eigen::VectorXd::Zero(rows);
  for (int j = 0; j < ne; ++j) {
    A.block<3, 1>(0, j) = cols[static_cast<size_t>(j)];
    if (hand_of[static_cast<size_t>(j)] >= 0) A(3 + hand_of[static_cast<size_t>(j)], j) = 1;
  }
  b.head<3>() = e;
  for (int h = 0; h < hands; ++h) {
    A(3 + h, ne) = -least[static_cast<size_t>(h)];
    A(3 + h, ne + 1 + h) = -1;
  }
  double best = -1;
  std::vector<int> pick(static_cast<size_t>(rows));
  // Enumerate the rows-subsets of the nv columns.
  std::vector<bool> mask(static_cast<size_t>(nv), false);
  std::fill(mask.begin(), mask.begin() + rows, true);
  do {
    Eigen::MatrixXd B(rows, rows);
    std::vector<int> idx;
    for (int j = 0; j < nv; ++j)
      if (mask[static_cast<size_t>(j)]) idx.push_back(j);
    for (int k = 0; k < rows; ++k) B.col(k) = A.col(idx[static_cast<size_t>(k)]);
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(B);
    if (lu.rank() < rows) continue;
    const Eigen::VectorXd x = lu.solve(b);
    if ((B * x - b).norm() > 1e-9 * std::max(1.0, b.norm()) || x.minCoeff() < -1e-12) continue;
    double f = 0;
    for (int k = 0; k < rows; ++k)
      if (idx[static_cast<size_t>(k)] == ne) f = x(k);
    best = std::max(best, f);
  } while (std::prev_permutation(mask.begin(), mask.end()));
  return best;
}

}  // namespace exemplar

