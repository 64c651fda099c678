// Report documents of a plan: the summary (contacts, Eq 13 factors, peaks,
// table size, quantisation, stage times) and the inputs of the Fig 3 and joint plots.
#include "exemplar/planner/plan_report.hpp"

#include "exemplar/planner/problem_json.hpp"

#include <algorithm>
#include <cmath>

namespace exemplar {

namespace {

Json vec2(const Vec2& v) { return Json::array({v.x(), v.y()}); }

Json track_json(const ForceTrack& tr, const std::string& label, const std::vector<std::string>& names) {
  Json j = object_json(*tr.object);
  j["label"] = label;
  j["mass"] = tr.mass;
  j["t"] = tr.t;
  j["theta"] = tr.theta;
  j["t_critical"] = tr.t_critical;
  // What the forces were solved with: friction, and the box's motion and
  // inertia where the plan includes its dynamics (empty rates: quasistatic).
  j["mu_hand"] = tr.mu_hand;
  j["mu_ground"] = tr.mu_ground;
  j["theta_dot"] = tr.theta_dot;
  j["theta_ddot"] = tr.theta_ddot;
  j["inertia"] = tr.inertia;
  Json contacts = Json::array();
  for (size_t c = 0; c < tr.points.size(); ++c) {
    Json force = Json::array(), fn = Json::array(), ft = Json::array(), active = Json::array(), least = Json::array();
    for (size_t k = 0; k < tr.t.size(); ++k) {
      force.push_back(vec2(tr.forces[k].hand_force[c]));
      fn.push_back(tr.forces[k].normal[c]);
      ft.push_back(tr.forces[k].tangential[c]);
      active.push_back(static_cast<bool>(tr.active[k][c]));
      least.push_back(k < tr.min_normal.size() ? tr.min_normal[k][c] : 0.0);
    }
    contacts.push_back({{"name", names[c]}, {"point", vec2(tr.points[c])}, {"normal", vec2(tr.normals[c])},
                        {"active", active}, {"force", force}, {"normal_force", fn}, {"tangential_force", ft},
                        {"min_normal", least}});
  }
  j["contacts"] = contacts;
  Json ground = Json::array(), torque = Json::array(), residual = Json::array();
  for (const ForceSolution& f : tr.forces) {
    ground.push_back(vec2(f.ground_force));
    torque.push_back(f.hand_torque);
    residual.push_back(f.residual);
  }
  j["ground_force"] = ground;
  j["hand_torque"] = torque;
  j["residual"] = residual;
  return j;
}

std::string dims(const Object& o) {
  Vec2 lo = o.vertices[0], hi = o.vertices[0];
  for (const Vec2& v : o.vertices) { lo = lo.cwiseMin(v); hi = hi.cwiseMax(v); }
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.2f x %.2f m", hi.x() - lo.x(), hi.y() - lo.y());
  return buf;
}

Json matrix_rows(const Eigen::MatrixXd& m) {
  Json rows = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c) row.push_back(m(r, c));
    rows.push_back(row);
  }
  return rows;
}

}  // namespace

Json plan_forces_json(const Plan& plan, const Demonstration& demo, const Target& target, double gravity) {
  std::vector<std::string> names;
  for (const DemoContact& c : demo.contacts) names.push_back(c.name);
  Json ex = track_json(plan.example, "demonstration " + dims(demo.object.shape), names);
  Json tg = track_json(plan.target, "plan " + dims(target.object.shape), names);
  Json ratio = Json::array();
  for (size_t k = 0; k < plan.target.t.size(); ++k) ratio.push_back({plan.ratio[0][k], plan.ratio[1][k]});
  tg["ratio"] = ratio;
  return {{"gravity", gravity}, {"example", ex}, {"target", tg}};
}

Json plan_joints_json(const Plan& plan, const RobotModel& robot) {
  Json names = Json::array(), lower = Json::array(), upper = Json::array(), vel = Json::array(), eff = Json::array();
  for (const JointInfo& j : robot.joints()) {
    names.push_back(j.name);
    lower.push_back(j.lower);
    upper.push_back(j.upper);
    vel.push_back(j.velocity);
    eff.push_back(j.effort);
  }
  return {{"t", plan.target.t},
          {"names", names},
          {"q", matrix_rows(plan.q)},
          {"qd", matrix_rows(plan.qd)},
          {"tau", matrix_rows(plan.tau_id + plan.tau_contact)},
          {"tau_id", matrix_rows(plan.tau_id)},
          {"tau_contact", matrix_rows(plan.tau_contact)},
          {"lower", lower},
          {"upper", upper},
          {"velocity", vel},
          {"effort", eff}};
}

Json plan_summary_json(const Plan& plan, const RobotModel& robot) {
  Json contacts = Json::array();
  for (size_t c = 0; c < plan.regions.contacts.size(); ++c) {
    const ContactRegion& r = plan.regions.contacts[c];
    double fmax = 0, nmax = 0;
    for (const ForceSolution& f : plan.target.forces) {
      fmax = std::max(fmax, f.hand_force[c].norm());
      nmax = std::max(nmax, f.normal[c]);
    }
    contacts.push_back({{"name", r.name},
                        {"hand", plan.hand_of[c] == 0 ? "right" : "left"},
                        {"edge", r.chosen->edge},
                        {"u", r.chosen->u},
                        {"point", vec2(r.chosen->point)},
                        {"peak_force", fmax},
                        {"peak_normal_force", nmax}});
  }
  auto peak_sum = [](const ForceTrack& tr) {
    double m = 0, res = 0;
    for (const ForceSolution& f : tr.forces) {
      m = std::max(m, f.objective);
      res = std::max(res, f.residual);
    }
    return std::make_pair(m, res);
  };
  const auto [ex_sum, ex_res] = peak_sum(plan.example);
  const auto [tg_sum, tg_res] = peak_sum(plan.target);

  Json joints = Json::array();
  const Eigen::MatrixXd tau = plan.tau_id + plan.tau_contact;
  for (size_t j = 0; j < robot.dof(); ++j) {
    const Eigen::Index c = static_cast<Eigen::Index>(j);
    const JointInfo& info = robot.joints()[j];
    joints.push_back({{"name", info.name},
                      {"peak_torque", tau.col(c).cwiseAbs().maxCoeff()},
                      {"effort", info.effort},
                      {"peak_velocity", plan.qd.col(c).cwiseAbs().maxCoeff()},
                      {"velocity", info.velocity}});
  }
  Json quant = Json::object();
  for (size_t c = 0; c < plan.table.channels.size(); ++c) {
    const std::string kind = channel_kind_name(plan.table.channels[c].kind);
    const double e = c < plan.quant_error.size() ? plan.quant_error[c] : 0.0;
    quant[kind] = std::max(quant.value(kind, 0.0), e);
  }
  Json stages = Json::object();
  double total = 0;
  for (const auto& [name, ms] : plan.stage_ms) {
    stages[name] = ms;
    total += ms;
  }
  stages["total"] = total;
  // Samples where the object could not take the whole preload (solve_track).
  size_t scaled = 0;
  double least_scale = 1.0;
  for (double f : plan.target.preload_scale) scaled += f < 1.0, least_scale = std::min(least_scale, f);
  const Json preload = {{"scaled_samples", scaled}, {"least_scale", least_scale},
                        {"why", scaled ? "the object cannot take the whole preload there (its torque about the pivot beats "
                                         "what gravity and the hands' friction balance): 0.8 of the most it takes"
                                       : "the object takes the whole preload at every sample"}};
  return {{"feasible", true},
          {"preload", preload},
          {"contacts", contacts},
          {"ground_beta", beta_json(plan.regions.ground_beta)},
          {"psi", plan.retiming.psi},
          {"phi", plan.retiming.phi},
          {"duration", plan.preroll_s + plan.retiming.duration * plan.time_scale + plan.postroll_s},  // s, the plan's length
          {"preroll_s", plan.preroll_s},  // s of the box at rest before the (slowed) demonstrated motion
          {"postroll_s", plan.postroll_s},  // s of the box at rest where it landed, after it
          {"lead_in_s", plan.lead_in_s},  // s of it in which the joints come from the start posture (--start-posture)
          {"lead_in_lift_m", plan.lead_in_lift_m},  // its via posture's hands this much higher (0: straight)
          {"lead_in_clearance_m", plan.lead_in_clearance_m},  // the arms' and hands' least gap from the box over it
          {"contact_shift_m", plan.contact_shift_m},
          {"contact_shift_reason", plan.contact_shift_m == 0.0 ? "the hands where the demonstration put them across the face"
                                                               : plan.contact_shift_reason},
          {"time_scale", plan.time_scale},
          {"time_scale_reason", plan.time_scale == 1.0 ? "every joint within its velocity limit at the demonstration's pace"
                                                       : plan.time_scale_reason},
          {"t_critical", {{"example", plan.example.t_critical}, {"target", plan.target.t_critical}}},
          {"peak_hand_normal_sum", {{"example", ex_sum}, {"target", tg_sum}}},
          {"max_equilibrium_residual", std::max(ex_res, tg_res)},
          {"joints", joints},
          {"table", {{"bytes", plan.bytes.size()},
                     {"samples", plan.table.samples.rows()},
                     {"channels", plan.table.channels.size()},
                     {"period_us", plan.table.period_us},
                     {"quantisation_error", quant}}},
          {"stage_ms", stages}};
}

}  // namespace exemplar
