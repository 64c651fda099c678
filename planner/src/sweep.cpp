// Sweeps of the region planner over one parameter (Figs 8 and 9).
#include "exemplar/planner/sweep.hpp"

#include <cmath>

namespace exemplar {

SweepRange default_range(SweepVar var) {
  switch (var) {
    case SweepVar::Aspect: return {5.0, 85.0, 81};
    case SweepVar::Mu: return {0.0, 1.2, 25};
    case SweepVar::InvBeta: return {1.0, 4.0, 31};
  }
  return {0, 1, 2};
}

Object box_with_angle(double ell, double angle) {
  const double w = 2 * ell * std::cos(angle), h = 2 * ell * std::sin(angle);
  return make_object({{0, 0}, {w, 0}, {w, h}, {0, h}}, std::nullopt);
}

Json run_sweep(const Problem& base, SweepVar var, const SweepRange& range, Select select,
               const std::function<void(int, int)>& progress) {
  static const char* names[] = {"aspect", "mu", "beta"};
  static const char* labels[] = {"pivot-to-COM angle (deg)", "hand friction coefficient mu_hand",
                                 "force bound 1/beta (x example)"};
  Json doc;
  doc["vary"] = names[static_cast<int>(var)];
  doc["x_label"] = labels[static_cast<int>(var)];
  Json names_json = Json::array();
  for (const ContactSpec& c : base.contacts) names_json.push_back(c.name);
  doc["contacts"] = names_json;
  doc["quality"] = {{"beta", base.beta}, {"mu_hand", base.mu_hand}, {"mu_ground", base.mu_ground},
                    {"ground", base.ground}, {"select", select == Select::Center ? "center" : "nearest"}};

  Json points = Json::array();
  const int n = std::max(range.steps, 1);
  for (int k = 0; k < n; ++k) {
    const double x = n == 1 ? range.from : range.from + (range.to - range.from) * k / (n - 1);
    Problem pb = base;
    if (var == SweepVar::Aspect) pb.target = box_with_angle(base.target.ell, x * M_PI / 180.0);
    if (var == SweepVar::Mu) pb.mu_hand = x;
    if (var == SweepVar::InvBeta) pb.beta = 1.0 / x;

    Json p;
    p["x"] = x;
    try {
      const RegionPlanner planner(pb);
      const RegionResult r = planner.regions(select);
      double perimeter = 0;
      for (int e = 0; e < static_cast<int>(pb.target.edge_count()); ++e) perimeter += pb.target.edge_vector(e).norm();
      Json lengths = Json::array(), fractions = Json::array();
      for (const ContactRegion& c : r.contacts) {
        const double len = region_length(pb.target, c.intervals);
        lengths.push_back(len);
        fractions.push_back(len / perimeter);
      }
      p["feasible"] = r.feasible;
      p["ground_beta"] = beta_json(r.ground_beta);
      p["lengths"] = lengths;
      p["fractions"] = fractions;
    } catch (const InputError& e) {
      p["feasible"] = false;
      p["ground_beta"] = nullptr;
      p["lengths"] = Json::array();
      p["fractions"] = Json::array();
      p["error"] = e.what();
    }
    points.push_back(p);
    if (progress) progress(k + 1, n);
  }
  doc["points"] = points;
  return doc;
}

}  // namespace exemplar
