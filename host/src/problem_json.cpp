// PROBLEM.json parsing with one precise error per bad value, and the output
// documents of `regions` and `beta`.
#include "exemplar/problem_json.hpp"

#include "geometry.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace exemplar {

namespace {

const char* type_name(const Json& j) { return j.type_name(); }

double number(const Json& j, const std::string& path) {
  if (!j.is_number()) throw InputError(path, std::string("expected a number, got ") + type_name(j));
  const double v = j.get<double>();
  if (!std::isfinite(v)) throw InputError(path, "not finite");
  return v;
}

const Json& member(const Json& obj, const char* key, const std::string& path) {
  auto it = obj.find(key);
  if (it == obj.end()) throw InputError(path.empty() ? key : path + "." + key, "missing");
  return *it;
}

std::string join(const std::string& path, const char* key) { return path.empty() ? key : path + "." + key; }

void require_object(const Json& j, const std::string& path) {
  if (!j.is_object())
    throw InputError(path.empty() ? "json" : path, std::string("expected an object, got ") + type_name(j));
}

void warn_unknown(const Json& obj, const std::string& path, std::initializer_list<const char*> known,
                  std::vector<std::string>* warnings) {
  if (!warnings) return;
  const std::set<std::string> ok(known.begin(), known.end());
  for (auto it = obj.begin(); it != obj.end(); ++it)
    if (!ok.count(it.key())) warnings->push_back("unknown key " + join(path, it.key().c_str()) + " ignored");
}

Vec2 point2(const Json& j, const std::string& path) {
  if (!j.is_array() || j.size() != 2) throw InputError(path, "expected [x, y]");
  return Vec2(number(j[0], path + "[0]"), number(j[1], path + "[1]"));
}

Object parse_object(const Json& j, const std::string& path, std::vector<std::string>* warnings) {
  require_object(j, path);
  warn_unknown(j, path, {"vertices", "com", "name", "mass", "depth"}, warnings);
  const std::string vpath = join(path, "vertices");
  const Json& jv = member(j, "vertices", path);
  if (!jv.is_array()) throw InputError(vpath, std::string("expected a list of [x, y], got ") + type_name(jv));
  std::vector<Vec2> verts;
  for (size_t i = 0; i < jv.size(); ++i) verts.push_back(point2(jv[i], vpath + "[" + std::to_string(i) + "]"));
  std::optional<Vec2> com;
  if (j.contains("com") && !j["com"].is_null()) com = point2(j["com"], join(path, "com"));
  try {
    return make_object(std::move(verts), com);
  } catch (const InputError& e) {
    const std::string what = std::string(e.what()).substr(e.field().size() + 2);
    throw InputError(join(path, e.field().c_str()), what);
  }
}

// A point given by coordinates: the nearest edge, if within 1 mm.
EdgePoint project_point(const Object& obj, const Vec2& p, const std::string& path) {
  double best = INFINITY;
  EdgePoint out{0, 0};
  for (int e = 0; e < static_cast<int>(obj.edge_count()); ++e) {
    const Vec2 a = obj.edge_start(e), ab = obj.edge_vector(e);
    const double t = std::clamp((p - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0);
    const double d = (a + t * ab - p).norm();
    if (d < best) { best = d; out = {e, t}; }
  }
  if (best > 1e-3) {
    std::ostringstream s;
    s << "point (" << p.x() << ", " << p.y() << ") is " << best * 1e3 << " mm from the surface (at most 1 mm)";
    throw InputError(path, s.str());
  }
  return out;
}

int edge_index(const Json& j, const Object& obj, const std::string& path) {
  if (!j.is_number_integer() && !(j.is_number() && std::floor(j.get<double>()) == j.get<double>()))
    throw InputError(path, std::string("expected an integer edge index, got ") + type_name(j));
  const double e = j.get<double>();
  if (e < 0 || e >= static_cast<double>(obj.edge_count()))
    throw InputError(path, "edge " + std::to_string(static_cast<long long>(e)) + " out of range 0.." +
                               std::to_string(obj.edge_count() - 1));
  return static_cast<int>(e);
}

double edge_u(const Json& j, const std::string& path) {
  const double u = number(j, path);
  if (u < 0 || u > 1) throw InputError(path, "u must be in [0, 1]");
  return u;
}

EdgePoint parse_edge_point(const Json& c, const Object& obj, const std::string& path) {
  if (c.contains("point")) return project_point(obj, point2(c["point"], path + ".point"), path + ".point");
  const int e = edge_index(member(c, "edge", path), obj, path + ".edge");
  return {e, edge_u(member(c, "u", path), path + ".u")};
}

double nonnegative(const Json& doc, const char* key, double fallback) {
  if (!doc.contains(key)) return fallback;
  const double v = number(doc[key], key);
  if (v < 0) throw InputError(key, "friction coefficient must be >= 0");
  return v;
}

}  // namespace

Json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open file");
  try {
    return Json::parse(in);
  } catch (const Json::parse_error& e) {
    std::string what = e.what();
    const auto pos = what.find("parse error");
    throw InputError(path, "not valid JSON: " + (pos == std::string::npos ? what : what.substr(pos)));
  }
}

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
    double length = 0;
    for (const Interval& iv : c.intervals) {
      ivs.push_back({{"edge", iv.edge}, {"u0", iv.u0}, {"u1", iv.u1}});
      length += (iv.u1 - iv.u0) * pb.target.edge_vector(iv.edge).norm();
    }
    jc["intervals"] = ivs;
    jc["chosen"] = c.chosen ? Json{{"edge", c.chosen->edge}, {"u", c.chosen->u}, {"point", vec(c.chosen->point)}}
                            : Json(nullptr);
    jc["mapped_example"] = vec(c.mapped_example);
    jc["length"] = length;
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

}  // namespace exemplar
