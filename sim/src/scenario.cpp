// Scenario parsing: strict (unknown keys are errors), every value checked.
#include "scenario.hpp"

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>
#include <stdexcept>

namespace exemplar::sim {
namespace {

using nlohmann::json;

struct Reader {
  std::string where;
  [[noreturn]] void bad(const std::string& field, const std::string& what) const {
    throw std::runtime_error(where + ": " + field + ": " + what);
  }
  void only(const json& j, const std::string& field, const std::set<std::string>& keys) const {
    if (!j.is_object()) bad(field.empty() ? "(document)" : field, "must be a JSON object");
    for (const auto& [k, v] : j.items())
      if (!keys.count(k)) bad(field.empty() ? k : field + "." + k, "unknown key");
  }
  double number(const json& j, const std::string& field) const {
    if (!j.is_number() || !std::isfinite(j.get<double>())) bad(field, "must be a finite number");
    return j.get<double>();
  }
  double at_least(const json& j, const std::string& field, double lo, bool strict) const {
    const double v = number(j, field);
    if (strict ? !(v > lo) : !(v >= lo)) bad(field, std::string("must be ") + (strict ? "> " : ">= ") + std::to_string(lo));
    return v;
  }
  template <int N>
  Eigen::Matrix<double, N, 1> vec(const json& j, const std::string& field) const {
    if (!j.is_array() || j.size() != N) bad(field, "must be an array of " + std::to_string(N) + " numbers");
    Eigen::Matrix<double, N, 1> v;
    for (int i = 0; i < N; ++i) v(i) = number(j[static_cast<size_t>(i)], field + "[" + std::to_string(i) + "]");
    return v;
  }
};

}  // namespace

Scenario parse_scenario(const json& doc, const std::string& where) {
  const Reader r{where};
  r.only(doc, "", {"format", "version", "description", "comment", "box", "friction", "vision", "encoders", "push", "contacts", "seed"});
  // (not doc.value("format", ""): a format that is not a string threw json's type_error, found by fuzz/)
  if (!doc.contains("format") || !doc["format"].is_string() || doc["format"].get<std::string>() != "exemplar-sim-scenario")
    r.bad("format", "must be \"exemplar-sim-scenario\"");
  if (!doc.contains("version") || !doc["version"].is_number_integer() || doc["version"].get<int>() != 1)
    r.bad("version", "must be 1");
  Scenario s;
  if (doc.contains("description")) {
    if (!doc["description"].is_string()) r.bad("description", "must be a string");
    s.description = doc["description"].get<std::string>();
  }
  if (doc.contains("box")) {
    const json& b = doc["box"];
    r.only(b, "box", {"offset_along", "offset_across", "yaw", "theta", "mass"});
    if (b.contains("offset_along")) s.box.along = r.number(b["offset_along"], "box.offset_along");
    if (b.contains("offset_across")) s.box.across = r.number(b["offset_across"], "box.offset_across");
    if (b.contains("yaw")) s.box.yaw = r.number(b["yaw"], "box.yaw");
    if (b.contains("theta")) s.box.theta = r.number(b["theta"], "box.theta");
    if (b.contains("mass")) s.box_mass = r.at_least(b["mass"], "box.mass", 0, true);
    if (std::abs(s.box.yaw) > 1.5) r.bad("box.yaw", "must be within +-1.5 rad");
    if (s.box.theta < 0 || s.box.theta > 3) r.bad("box.theta", "must be within [0, 3] rad (a tilt in the tumble direction)");
  }
  if (doc.contains("friction")) {
    const json& f = doc["friction"];
    r.only(f, "friction", {"hand_box", "box_table"});
    if (f.contains("hand_box")) s.mu_hand_box = r.at_least(f["hand_box"], "friction.hand_box", 0, false);
    if (f.contains("box_table")) s.mu_box_table = r.at_least(f["box_table"], "friction.box_table", 0, false);
  }
  if (doc.contains("vision")) {
    const json& v = doc["vision"];
    r.only(v, "vision", {"rate", "latency", "position_noise", "angle_noise"});
    if (v.contains("rate")) s.vision.rate = r.at_least(v["rate"], "vision.rate", 0, true);
    if (v.contains("latency")) s.vision.latency = r.at_least(v["latency"], "vision.latency", 0, false);
    if (v.contains("position_noise")) s.vision.position_noise = r.at_least(v["position_noise"], "vision.position_noise", 0, false);
    if (v.contains("angle_noise")) s.vision.angle_noise = r.at_least(v["angle_noise"], "vision.angle_noise", 0, false);
    if (s.vision.rate > 1000) r.bad("vision.rate", "must be at most the 1 kHz step rate");
  }
  if (doc.contains("encoders")) {
    const json& e = doc["encoders"];
    r.only(e, "encoders", {"position_resolution", "velocity_resolution"});
    if (e.contains("position_resolution"))
      s.encoders.position_resolution = r.at_least(e["position_resolution"], "encoders.position_resolution", 0, false);
    if (e.contains("velocity_resolution"))
      s.encoders.velocity_resolution = r.at_least(e["velocity_resolution"], "encoders.velocity_resolution", 0, false);
  }
  if (doc.contains("push")) {
    const json& p = doc["push"];
    r.only(p, "push", {"force", "point", "lateral", "time", "duration"});
    for (const char* k : {"force", "point", "time"})
      if (!p.contains(k)) r.bad(std::string("push.") + k, "missing (a push needs force, point and time)");
    s.push.enabled = true;
    s.push.force = r.vec<3>(p["force"], "push.force");
    s.push.point = r.vec<2>(p["point"], "push.point");
    if (p.contains("lateral")) s.push.lateral = r.number(p["lateral"], "push.lateral");
    s.push.time = r.at_least(p["time"], "push.time", 0, false);
    if (p.contains("duration")) s.push.duration = r.at_least(p["duration"], "push.duration", 0, true);
  }
  if (doc.contains("contacts")) {
    const json& c = doc["contacts"];
    r.only(c, "contacts", {"arms_with_box"});
    if (c.contains("arms_with_box")) {
      if (!c["arms_with_box"].is_boolean()) r.bad("contacts.arms_with_box", "must be true or false");
      s.arms_with_box = c["arms_with_box"].get<bool>();
    }
  }
  if (doc.contains("seed")) {
    const json& v = doc["seed"];
    if (!v.is_number_integer() || v.get<int64_t>() < 0) r.bad("seed", "must be a non-negative integer");
    s.seed = v.get<uint64_t>();
  }
  return s;
}

Scenario load_scenario(const std::string& path) {
  const std::string where = "scenario '" + path + "'";
  std::ifstream in(path);
  if (!in) throw std::runtime_error(where + ": cannot read the file");
  std::ostringstream text;
  text << in.rdbuf();
  return parse_scenario_text(text.str(), where);
}

Scenario parse_scenario_text(const std::string& text, const std::string& where) {
  json doc;
  try {
    doc = json::parse(text);
  } catch (const json::exception& e) {
    throw std::runtime_error(where + ": not valid JSON: " + e.what());
  }
  return parse_scenario(doc, where);
}

}  // namespace exemplar::sim
