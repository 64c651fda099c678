// Parsing of demonstration and target files (docs/demonstration-format.md).
#include "exemplar/common/demonstration.hpp"

#include "exemplar/common/json_fields.hpp"

#include <cmath>

namespace exemplar {

namespace {

void check_format(const Json& doc, const char* format) {
  const Json& f = member(doc, "format", "");
  if (!f.is_string() || f.get<std::string>() != format)
    throw InputError("format", std::string("expected \"") + format + "\"");
  const Json& v = member(doc, "version", "");
  if (!v.is_number_integer() || v.get<int>() != 1)
    throw InputError("version", "unsupported version (this planner reads version 1)");
}

double positive(const Json& j, const std::string& path) {
  const double v = number(j, path);
  if (!(v > 0)) throw InputError(path, "must be > 0");
  return v;
}

Body parse_body(const Json& j, const std::string& path) {
  Body b;
  b.shape = parse_object(j, path, nullptr);
  b.mass = positive(member(j, "mass", path), join(path, "mass"));
  b.depth = positive(member(j, "depth", path), join(path, "depth"));
  return b;
}

std::vector<double> number_list(const Json& j, const std::string& path) {
  if (!j.is_array()) throw InputError(path, std::string("expected a list of numbers, got ") + type_name(j));
  std::vector<double> out;
  out.reserve(j.size());
  for (size_t i = 0; i < j.size(); ++i) out.push_back(number(j[i], path + "[" + std::to_string(i) + "]"));
  return out;
}

std::optional<double> friction(const Json& doc, const char* key) {
  if (!doc.contains(key)) return std::nullopt;
  const double v = number(doc[key], key);
  if (v < 0) throw InputError(key, "friction coefficient must be >= 0");
  return v;
}

}  // namespace

Demonstration parse_demonstration(const Json& doc) {
  require_object(doc, "");
  check_format(doc, "exemplar-demonstration");
  Demonstration d;
  d.object = parse_body(member(doc, "object", ""), "object");
  d.capture_rate = positive(member(doc, "capture_rate", ""), "capture_rate");

  const Json& tr = member(doc, "trajectory", "");
  require_object(tr, "trajectory");
  d.t = number_list(member(tr, "t", "trajectory"), "trajectory.t");
  d.theta = number_list(member(tr, "theta", "trajectory"), "trajectory.theta");
  if (d.t.size() < 4) throw InputError("trajectory.t", "needs at least 4 samples");
  if (d.theta.size() != d.t.size())
    throw InputError("trajectory.theta", "has " + std::to_string(d.theta.size()) + " samples, t has " +
                                             std::to_string(d.t.size()));
  for (size_t i = 1; i < d.t.size(); ++i)
    if (!(d.t[i] > d.t[i - 1])) throw InputError("trajectory.t[" + std::to_string(i) + "]", "times must increase");
  const double tumble = d.object.shape.tumble_angle;
  for (size_t i = 0; i < d.theta.size(); ++i)
    if (d.theta[i] < -1e-6 || d.theta[i] > tumble + 1e-6)
      throw InputError("trajectory.theta[" + std::to_string(i) + "]",
                       "rotation must stay within [0, tumble angle " + std::to_string(tumble) + "] rad");

  const Json& jc = member(doc, "contacts", "");
  if (!jc.is_array() || jc.empty()) throw InputError("contacts", "expected a non-empty list of hand contacts");
  for (size_t i = 0; i < jc.size(); ++i) {
    const std::string path = "contacts[" + std::to_string(i) + "]";
    const Json& c = jc[i];
    require_object(c, path);
    DemoContact dc;
    const Json& name = member(c, "name", path);
    if (!name.is_string()) throw InputError(path + ".name", "expected a string");
    dc.name = name.get<std::string>();
    for (const DemoContact& other : d.contacts)
      if (other.name == dc.name) throw InputError(path + ".name", "duplicate contact name '" + dc.name + "'");
    const Json& hand = member(c, "hand", path);
    if (!hand.is_string() || (hand.get<std::string>() != "right" && hand.get<std::string>() != "left"))
      throw InputError(path + ".hand", "expected \"right\" or \"left\"");
    dc.hand = hand.get<std::string>() == "right" ? 0 : 1;
    for (const DemoContact& other : d.contacts)
      if (other.hand == dc.hand) throw InputError(path + ".hand", "each hand makes one contact");
    const EdgePoint ep = parse_edge_point(c, d.object.shape, path);
    dc.edge = ep.edge;
    dc.u = ep.u;
    dc.lateral = c.contains("lateral") ? number(c["lateral"], path + ".lateral") : 0.0;
    if (std::abs(dc.lateral) > 0.5 * d.object.depth)
      throw InputError(path + ".lateral", "offset is outside the object's depth");
    const Json& act = member(c, "active", path);
    if (!act.is_array() || act.size() != 2) throw InputError(path + ".active", "expected [t_on, t_off]");
    dc.t_on = number(act[0], path + ".active[0]");
    dc.t_off = number(act[1], path + ".active[1]");
    if (!(dc.t_off > dc.t_on)) throw InputError(path + ".active", "t_off must be after t_on");
    d.contacts.push_back(dc);
  }

  d.mu_hand = friction(doc, "mu_hand").value_or(d.mu_hand);
  d.mu_ground = friction(doc, "mu_ground").value_or(d.mu_ground);

  if (doc.contains("joints") && !doc["joints"].is_null()) {
    const Json& j = doc["joints"];
    require_object(j, "joints");
    const Json& names = member(j, "names", "joints");
    if (!names.is_array()) throw InputError("joints.names", "expected a list of joint names");
    for (size_t i = 0; i < names.size(); ++i) {
      if (!names[i].is_string()) throw InputError("joints.names[" + std::to_string(i) + "]", "expected a string");
      d.joint_names.push_back(names[i].get<std::string>());
    }
    d.joint_rate = positive(member(j, "rate", "joints"), "joints.rate");
    const Json& q = member(j, "q", "joints");
    if (!q.is_array() || q.empty()) throw InputError("joints.q", "expected a list of joint vectors");
    for (size_t k = 0; k < q.size(); ++k) {
      const std::string path = "joints.q[" + std::to_string(k) + "]";
      d.joint_q.push_back(number_list(q[k], path));
      if (d.joint_q.back().size() != d.joint_names.size())
        throw InputError(path, "expected " + std::to_string(d.joint_names.size()) + " angles");
    }
  }
  return d;
}

Target parse_target(const Json& doc) {
  require_object(doc, "");
  check_format(doc, "exemplar-target");
  Target t;
  t.object = parse_body(member(doc, "object", ""), "object");
  t.mu_hand = friction(doc, "mu_hand");
  t.mu_ground = friction(doc, "mu_ground");
  return t;
}

}  // namespace exemplar
