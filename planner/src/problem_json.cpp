// PROBLEM.json parsing with one precise error per bad value, and the output
// documents of `regions` and `beta`.
#include "exemplar/planner/problem_json.hpp"

#include "exemplar/common/json_fields.hpp"

#include <cmath>
#include <set>
#include <sstream>

namespace exemplar {

namespace {

double nonnegative(const Json& doc, const char* key, double fallback) {
  if (!doc.contains(key)) return fallback;
  const double v = number(doc[key], key);
  if (v < 0) throw InputError(key, "friction coefficient must be >= 0");
  return v;
}

}  // namespace

Problem parse_problem(const Json& doc, std::vector<std::string>* warnings) {
  require_object(doc, "");
  warn_unknown(doc, "", {"example", "target", "mu_hand", "mu_ground", "beta", "ground", "name", "description"},
               warnings);
  Problem pb;
  const Json& ex = member(doc, "example", "");
  require_object(ex, "example");
  warn_unknown(ex, "example", {"object", "contacts"}, warnings);
  pb.example = parse_object(member(ex, "object", "example"), "example.object", warnings);
  pb.target = parse_object(member(doc, "target", ""), "target", warnings);

  const Json& jc = member(ex, "contacts", "example");
  if (!jc.is_array()) throw InputError("example.contacts", std::string("expected a list, got ") + type_name(jc));
  if (jc.empty()) throw InputError("example.contacts", "at least one hand contact is needed");
  std::set<std::string> names;
  for (size_t i = 0; i < jc.size(); ++i) {
    const std::string path = "example.contacts[" + std::to_string(i) + "]";
    const Json& c = jc[i];
    require_object(c, path);
    warn_unknown(c, path, {"name", "edge", "u", "point"}, warnings);
    ContactSpec spec;
    if (c.contains("name")) {
      if (!c["name"].is_string()) throw InputError(path + ".name", "expected a string");
      spec.name = c["name"].get<std::string>();
    } else {
      spec.name = "contact" + std::to_string(i);
    }
    if (!names.insert(spec.name).second) throw InputError(path + ".name", "duplicate contact name '" + spec.name + "'");
    const EdgePoint ep = parse_edge_point(c, pb.example, path);
    spec.edge = ep.edge;
    spec.u = ep.u;
    pb.contacts.push_back(spec);
  }

  pb.mu_hand = nonnegative(doc, "mu_hand", pb.mu_hand);
  pb.mu_ground = nonnegative(doc, "mu_ground", pb.mu_ground);
  if (doc.contains("beta")) {
    pb.beta = number(doc["beta"], "beta");
    if (!(pb.beta > 0 && pb.beta <= 1)) throw InputError("beta", "quality parameter must be in (0, 1]");
  }
  if (doc.contains("ground")) {
    if (!doc["ground"].is_boolean()) throw InputError("ground", std::string("expected true or false, got ") + type_name(doc["ground"]));
    pb.ground = doc["ground"].get<bool>();
  }
  return pb;
}

std::vector<EdgePoint> parse_points(const Json& doc, const Object& target) {
  if (!doc.is_array()) throw InputError("points", std::string("expected a list of {\"edge\", \"u\"}, got ") + type_name(doc));
  std::vector<EdgePoint> out;
  for (size_t i = 0; i < doc.size(); ++i) {
    const std::string path = "points[" + std::to_string(i) + "]";
    require_object(doc[i], path);
    out.push_back(parse_edge_point(doc[i], target, path));
  }
  return out;
}

Json beta_json(double beta) {
  if (std::isinf(beta)) return beta > 0 ? "+inf" : "-inf";
  return beta;
}

Json beta_json(const std::optional<double>& beta) { return beta ? beta_json(*beta) : Json(nullptr); }

namespace {

Json vec(const Vec2& v) { return Json::array({v.x(), v.y()}); }

}  // namespace

Json object_json(const Object& obj) {
  Json verts = Json::array();
  for (const Vec2& v : obj.vertices) verts.push_back(vec(v));
  return {{"vertices", verts},       {"com", vec(obj.com)},
          {"pivot", vec(obj.pivot())}, {"pivot_index", obj.pivot_index},
          {"tumble_angle", obj.tumble_angle}, {"ell", obj.ell}};
}

Json regions_json(const Problem& pb, const RegionResult& r, Select select) {
  Json out;
  out["feasible"] = r.feasible;
  Json fmax;
  for (const ExampleGrasp& g : r.grasps) fmax[g.name] = g.fmax;
  out["fmax"] = fmax;
  out["ground_beta"] = beta_json(r.ground_beta);

  Json contacts = Json::array();
  for (const ContactRegion& c : r.contacts) {
    Json jc;
    jc["name"] = c.name;
    Json ivs = Json::array();
    for (const Interval& iv : c.intervals) ivs.push_back({{"edge", iv.edge}, {"u0", iv.u0}, {"u1", iv.u1}});
    jc["intervals"] = ivs;
    jc["chosen"] = c.chosen ? Json{{"edge", c.chosen->edge}, {"u", c.chosen->u}, {"point", vec(c.chosen->point)}}
                            : Json(nullptr);
    jc["mapped_example"] = vec(c.mapped_example);
    jc["length"] = region_length(pb.target, c.intervals);
    contacts.push_back(jc);
  }
  out["contacts"] = contacts;

  out["quality"] = {{"beta", pb.beta},
                    {"mu_hand", pb.mu_hand},
                    {"mu_ground", pb.mu_ground},
                    {"ground", pb.ground},
                    {"select", select == Select::Center ? "center" : "nearest"}};
  out["target"] = object_json(pb.target);
  Json ex = object_json(pb.example);
  Json exc = Json::array();
  for (const ContactSpec& c : pb.contacts)
    exc.push_back({{"name", c.name}, {"edge", c.edge}, {"u", c.u}, {"point", vec(pb.example.point_on_edge(c.edge, c.u))}});
  ex["contacts"] = exc;
  out["example"] = ex;

  Json grasps = Json::array();
  for (const ExampleGrasp& g : r.grasps) {
    Json facets = Json::array();
    for (const Facet& f : g.facets)
      facets.push_back({{"n", {f.n.x(), f.n.y(), f.n.z()}}, {"d", f.d}, {"dprime", f.dprime}});
    grasps.push_back({{"name", g.name}, {"theta", g.theta}, {"fmax", g.fmax}, {"facets", facets}, {"rho", g.rho}});
  }
  out["grasps"] = grasps;
  return out;
}

Problem region_problem(const Demonstration& demo, const Target& target, double beta) {
  Problem pb;
  pb.example = demo.object.shape;
  pb.target = target.object.shape;
  for (const DemoContact& c : demo.contacts) pb.contacts.push_back({c.name, c.edge, c.u});
  pb.mu_hand = target.mu_hand.value_or(demo.mu_hand);
  pb.mu_ground = target.mu_ground.value_or(demo.mu_ground);
  pb.beta = beta;
  pb.ground = true;
  return pb;
}

}  // namespace exemplar
