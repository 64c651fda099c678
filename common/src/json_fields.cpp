// Typed JSON field access with path-naming errors (see json_fields.hpp).
#include "exemplar/common/json_fields.hpp"


#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace exemplar {

Json read_json_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw InputError(path, "cannot open file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_json_text(text.str(), path);
}

Json parse_json_text(const std::string& text, const std::string& where) {
  try {
    return Json::parse(text);
  } catch (const Json::exception& e) {  // parse_error, and out_of_range for a number like 1e999 (found by fuzz/)
    std::string what = e.what();
    const auto pos = what.find("parse error");
    throw InputError(where, "not valid JSON: " + (pos == std::string::npos ? what : what.substr(pos)));
  }
}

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

void warn_unknown(const Json& obj, const std::string& path, const std::vector<std::string>& known,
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

Object parse_object(const Json& j, const std::string& path, std::vector<std::string>* warnings,
                    std::initializer_list<const char*> extra) {
  require_object(j, path);
  std::vector<std::string> known = {"vertices", "com"};
  known.insert(known.end(), extra.begin(), extra.end());
  warn_unknown(j, path, known, warnings);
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
    throw InputError(join(path, e.field().c_str()), e.message());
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

}  // namespace exemplar
