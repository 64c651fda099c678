// The role-preserving region planner: example grasps (Eqs 6-8), the task fit
// (Eqs 3-4), beta of candidates (Eqs 9-12) and the exact regions on the target.
#include "exemplar/planner/regions.hpp"
#include "wrench.hpp"
#include "hull.hpp"
#include "role_lp.hpp"
#include "task.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace exemplar {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Eq 8's tolerance.
bool on_facet(const Vec3& g, const Facet& f) {
  return std::abs(g.dot(f.n) - f.d) <= 1e-7 * std::max(1.0, g.cwiseAbs().maxCoeff());
}

ExampleGrasp build_grasp(const Problem& pb, const std::string& name, std::optional<double> ground_theta) {
  const Object& ex = pb.example;
  std::vector<PointContact> contacts;
  for (const ContactSpec& c : pb.contacts)
    contacts.push_back({ex.point_on_edge(c.edge, c.u), ex.inward_normal(c.edge), pb.mu_hand});
  if (ground_theta) contacts.push_back(ground_contact(ex, *ground_theta, pb.mu_ground));

  std::vector<std::vector<Vec3>> edges;
  size_t count = 0;
  for (const PointContact& c : contacts) {
    edges.push_back(pyramid_wrenches(ex, c));
    count += edges.back().size();
  }
  Eigen::MatrixXd pts(3, static_cast<Eigen::Index>(count));
  Eigen::Index col = 0;
  for (const auto& e : edges)
    for (const Vec3& g : e) pts.col(col++) = g;

  ExampleGrasp grasp;
  grasp.name = name;
  grasp.theta = ground_theta.value_or(0.0);
  for (const Hyperplane& h : convex_hull_facets(pts)) {
    const Vec3 n = h.n;
    grasp.facets.push_back({n, h.d, task_support(n.x(), n.y(), 0.0, pb.target.tumble_angle)});
  }

  const std::optional<double> fmax = fmax_of(grasp.facets);
  if (!fmax)
    throw InputError("example", "the " + name +
                                    " grasp cannot resist the task (a hull facet through the origin "
                                    "faces the task wrenches): the demonstration must be split into subtasks");
  if (!(*fmax > 0)) throw InputError("example", "the " + name + " grasp resists no task wrench");
  grasp.fmax = *fmax;

  for (const auto& e : edges) {
    std::vector<std::vector<int>> per_edge;
    for (const Vec3& g : e) {
      std::vector<int> rho;
      for (size_t j = 0; j < grasp.facets.size(); ++j)
        if (on_facet(g, grasp.facets[j])) rho.push_back(static_cast<int>(j));
      per_edge.push_back(std::move(rho));
    }
    grasp.rho.push_back(std::move(per_edge));
  }
  return grasp;
}

double segment_beta(const ExampleGrasp& g, size_t role, const Vec3& a, const Vec3& s, double hi) {
  double beta = kInf;
  for (const std::vector<int>& rho : g.rho[role])
    beta = std::min(beta, role_beta(a, s, -hi, hi, g.facets, rho, g.fmax));
  return beta;
}

}  // namespace

RegionPlanner::RegionPlanner(Problem problem) : problem_(std::move(problem)) {
  if (problem_.ground) {
    grasps_.push_back(build_grasp(problem_, "start", 0.0));
    grasps_.push_back(build_grasp(problem_, "end", problem_.example.tumble_angle));
  } else {
    grasps_.push_back(build_grasp(problem_, "grasp", std::nullopt));
  }
}

double RegionPlanner::hand_beta(size_t contact, int edge, double u) const {
  const EdgeWrench w = edge_wrench(problem_.target, edge, problem_.mu_hand);
  const double hi = problem_.mu_hand > 0 ? 1.0 : 0.0;
  double beta = kInf;
  for (const ExampleGrasp& g : grasps_) beta = std::min(beta, segment_beta(g, contact, w.at(u, 0), w.s, hi));
  return beta;
}

std::optional<double> RegionPlanner::ground_beta() const {
  if (!problem_.ground) return std::nullopt;
  const Object& t = problem_.target;
  const size_t role = problem_.contacts.size();
  const double hi = problem_.mu_ground > 0 ? 1.0 : 0.0;
  double beta = kInf;
  const double thetas[2] = {0.0, t.tumble_angle};  // start grasp, end grasp
  for (size_t k = 0; k < 2; ++k) {
    const Vec2 n = up(thetas[k]);
    const Vec2 tan(-n.y(), n.x());
    const Vec3 a = wrench(t, t.pivot(), n);
    const Vec3 s = problem_.mu_ground * wrench(t, t.pivot(), tan);
    beta = std::min(beta, segment_beta(grasps_[k], role, a, s, hi));
  }
  return beta;
}

std::optional<Interval> RegionPlanner::hand_interval(size_t contact, int edge) const {
  const EdgeWrench w = edge_wrench(problem_.target, edge, problem_.mu_hand);
  const double hi = problem_.mu_hand > 0 ? 1.0 : 0.0;
  double u0 = kVertexMargin, u1 = 1.0 - kVertexMargin;
  for (const ExampleGrasp& g : grasps_)
    for (const std::vector<int>& rho : g.rho[contact]) {
      const auto r = role_interval(w, -hi, hi, g.facets, rho, g.fmax, problem_.beta, u0, u1);
      if (!r) return std::nullopt;
      u0 = r->first;
      u1 = r->second;
    }
  return Interval{edge, u0, u1};
}

namespace {

Vec2 bbox_size(const Object& o) {
  Vec2 lo = o.vertices[0], hi = o.vertices[0];
  for (const Vec2& v : o.vertices) { lo = lo.cwiseMin(v); hi = hi.cwiseMax(v); }
  return hi - lo;
}

}  // namespace

double interval_length(const Object& o, const Interval& iv) { return (iv.u1 - iv.u0) * o.edge_vector(iv.edge).norm(); }

double region_length(const Object& o, const std::vector<Interval>& intervals) {
  double len = 0;
  for (const Interval& iv : intervals) len += interval_length(o, iv);
  return len;
}

// Fraction of an interval's length at each end that Select::Nearest avoids.
constexpr double kInsideMargin = 0.25;

RegionResult RegionPlanner::regions(Select select) const {
  const Problem& pb = problem_;
  RegionResult out;
  out.grasps = grasps_;
  out.ground_beta = ground_beta();
  out.feasible = !out.ground_beta || *out.ground_beta >= pb.beta;

  const Vec2 scale = bbox_size(pb.target).cwiseQuotient(bbox_size(pb.example));
  for (size_t i = 0; i < pb.contacts.size(); ++i) {
    ContactRegion r;
    r.name = pb.contacts[i].name;
    const Vec2 p = pb.example.point_on_edge(pb.contacts[i].edge, pb.contacts[i].u);
    r.mapped_example = pb.target.pivot() + scale.cwiseProduct(p - pb.example.pivot());
    for (int e = 0; e < static_cast<int>(pb.target.edge_count()); ++e)
      if (auto iv = hand_interval(i, e)) r.intervals.push_back(*iv);

    if (select == Select::Center) {
      const Interval* best = nullptr;
      for (const Interval& iv : r.intervals)
        if (!best || interval_length(pb.target, iv) > interval_length(pb.target, *best)) best = &iv;
      if (best) {
        const double u = 0.5 * (best->u0 + best->u1);
        r.chosen = Chosen{best->edge, u, pb.target.point_on_edge(best->edge, u)};
      }
    } else {
      double best = kInf;
      for (const Interval& iv : r.intervals) {
        const Vec2 a = pb.target.point_on_edge(iv.edge, iv.u0), b = pb.target.point_on_edge(iv.edge, iv.u1);
        const Vec2 ab = b - a;
        // Kept out of the interval's outer quarters: an end of a region is
        // where beta is only the quality asked for (often a vertex of the
        // target, where a hand would roll off). Measured on prism-pentagon:
        // the unclamped nearest points were both at vertices (u = 1 and u = 0).
        const double t = ab.squaredNorm() > 0
                             ? std::clamp((r.mapped_example - a).dot(ab) / ab.squaredNorm(), kInsideMargin, 1.0 - kInsideMargin)
                             : 0.0;
        const Vec2 q = a + t * ab;
        const double dist = (q - r.mapped_example).norm();
        if (dist < best) {
          best = dist;
          const double u = iv.u0 + t * (iv.u1 - iv.u0);
          r.chosen = Chosen{iv.edge, u, pb.target.point_on_edge(iv.edge, u)};
        }
      }
    }
    if (r.intervals.empty()) out.feasible = false;
    out.contacts.push_back(std::move(r));
  }
  return out;
}

}  // namespace exemplar
