#include "validation/output.hpp"

#include "validation/controller_types.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <numbers>
#include <sstream>

namespace fivebar::validation {
namespace {

using nlohmann::json;
constexpr double kRadToDeg = 180.0 / std::numbers::pi;

json vec(const Vec2& v) { return json::array({v(0), v(1)}); }

json optional_number(const std::optional<double>& v) { return v ? json(*v) : json(nullptr); }

json stats_json(const PlantRun& p, bool dae) {
  json j;
  j["method"] = p.method;
  if (!p.method_choice.empty()) j["method_choice"] = p.method_choice;
  j["status"] = p.status;
  j["reason"] = p.reason;
  j["t_reached"] = p.t_reached;
  j["steps"] = p.stats.steps;
  j[dae ? "residual_evals" : "rhs_evals"] = p.stats.rhs_evals;
  j["jacobian_evals"] = p.stats.jacobian_evals;
  if (dae) {
    j["error_test_failures"] = p.stats.error_test_failures;
    j["nonlinear_failures"] = p.stats.nonlinear_failures;
  }
  j["wall_time_s"] = p.stats.wall_time_s;
  j["step_peak_velocity"] = p.step_peaks.velocity;
  return j;
}

json robot_echo(const model::Parameters& p) {
  json links = json::array();
  for (const model::Link& l : p.links) {
    links.push_back({{"mass", l.mass}, {"length", l.length}, {"com", l.com}, {"inertia", l.inertia}});
  }
  return {{"links", links},
          {"base_distance", p.base_distance},
          {"gravity", p.gravity},
          {"singularity_threshold", p.singularity_threshold}};
}

json scenario_echo(const Scenario& s) {
  json j;
  j["name"] = s.name;
  j["source"] = s.source;
  j["robot"] = robot_echo(s.robot);
  j["initial"] = {{"q_deg", vec(s.q0 * kRadToDeg)}, {"dq", vec(s.dq0)}};
  j["target"] = {{"q_deg", vec(s.target * kRadToDeg)}};
  const ControllerSpec& c = s.controller;
  json cj = {{"type", c.type}};
  if (!c.name.empty()) cj["name"] = c.name;
  // the type's own parameters, as the type echoes them; a user's controller
  // handed to run_scenario: those its parameters() reports
  if (const ControllerType* type = find_controller_type(c.type)) {
    cj.update(type->echo ? type->echo(c) : c.params);
  } else if (!c.params.empty()) {
    cj["parameters"] = c.params;
  }
  if (c.model) cj["model"] = robot_echo(*c.model);
  if (c.torque_limit) cj["torque_limit"] = vec(*c.torque_limit);
  if (c.period) cj["period"] = *c.period, cj["noise_std"] = c.noise_std, cj["seed"] = c.seed, cj["delay"] = c.delay;
  j["controller"] = cj;
  j["simulation"] = {{"t_end", s.t_end},
                     {"output_dt", s.output_dt},
                     {"max_steps", s.max_steps},
                     // every option in force, defaults included (initial_step 0: IDA's own choice)
                     {"dae", {{"formulation", dae::to_string(s.dae.formulation)}, {"rtol", s.dae.rtol}, {"atol", s.dae.atol},
                              {"algebraic_atol", s.dae.algebraic_atol}, {"baumgarte_alpha", s.dae.baumgarte_alpha},
                              {"baumgarte_beta", s.dae.baumgarte_beta}, {"initial_step", s.dae.initial_step},
                              {"max_steps", s.dae.max_steps},
                              {"newton_coefficient", s.dae.newton_coefficient_in_force()}}},
                     {"ode", {{"stepper", ode::to_string(s.ode.stepper)}, {"jacobian", ode::to_string(s.ode.jacobian)}, {"rtol", s.ode.rtol}, {"atol", s.ode.atol},
                              {"initial_dt", s.ode.initial_dt}, {"max_steps", s.ode.max_steps}}}};
  const Requirements& q = s.requirements;
  json req = json::object();
  if (q.settle_within) req["settle_within"] = *q.settle_within;
  if (q.final_error) req["final_error"] = *q.final_error;
  if (q.max_torque) req["max_torque"] = *q.max_torque;
  if (q.max_velocity) req["max_velocity"] = *q.max_velocity;
  if (q.min_singularity_margin) req["min_singularity_margin"] = *q.min_singularity_margin;
  if (!q.premises.empty()) {
    json premise = json::object();
    for (const std::string& k : q.premises) premise[k] = true;
    req["premise"] = premise;
  }
  j["requirements"] = req;
  // the limits in force, and where each comes from
  const Limits l = limits_in_force(s);
  const std::pair<const char*, double> limits[] = {{"max_constraint_drift", l.max_constraint_drift},
                                                   {"max_velocity_drift", l.max_velocity_drift},
                                                   {"max_model_disagreement", l.max_model_disagreement},
                                                   {"max_energy_balance_dae", l.max_energy_balance_dae},
                                                   {"max_energy_balance_ode", l.max_energy_balance_ode}};
  json checks = {{"settle_tolerance", s.checks.settle_tolerance}}, given = json::array(), origin = json::object();
  for (const auto& [name, value] : limits) {
    checks[name] = value;
    origin[name] = limit_origin(s, name);
    if (origin[name] == "scenario") given.push_back(name);
  }
  checks["given"] = given;
  checks["origin"] = origin;
  j["checks"] = checks;
  return j;
}

}  // namespace

json make_summary(const Result& r) {
  const Metrics& m = r.metrics;
  json j;
  j["scenario"] = scenario_echo(r.scenario);
  j["complete"] = r.complete;
  j["verdict"] = r.verdict;
  j["simulation_verdict"] = r.simulation_verdict;
  j["controller_verdict"] = r.controller_verdict;
  auto check_json = [](const Check& c) {
    json k = {{"name", c.name}, {"kind", c.kind}, {"label", c.label}, {"limit", c.limit}, {"unit", c.unit},
              {"bound", c.at_most ? "at_most" : "at_least"}, {"plant", c.plant}, {"status", c.status}};
    k["value"] = std::isfinite(c.value) ? json(c.value) : json(nullptr);  // null: never (a run that never settles)
    if (!c.note.empty()) k["note"] = c.note;
    return k;
  };
  json checks = json::array(), failed = json::array();
  for (const Check& c : r.checks) checks.push_back(check_json(c));
  for (const Check& c : r.failed_checks) failed.push_back(check_json(c));
  j["checks"] = checks;
  j["failed_checks"] = failed;
  if (r.stop) {
    const StopInfo& st = *r.stop;
    j["stop"] = {{"class", st.cls}, {"plant", st.plant}, {"t", st.t}, {"reason", st.reason}, {"q_deg", vec(st.q * kRadToDeg)}};
    if (!st.flag.empty()) j["stop"]["flag"] = st.flag;
  } else {
    j["stop"] = nullptr;
  }
  json mj;
  mj["max_constraint_drift_position"] = m.max_constraint_drift_position;
  mj["max_constraint_drift_velocity"] = m.max_constraint_drift_velocity;
  mj["max_model_disagreement_q"] = m.max_model_disagreement_q;
  mj["max_model_disagreement_dq"] = m.max_model_disagreement_dq;
  mj["max_torque_disagreement"] = m.max_torque_disagreement;
  mj["energy_balance_residual_dae"] = m.energy_balance_residual_dae;
  mj["energy_balance_residual_ode"] = m.energy_balance_residual_ode;
  mj["energy_balance_dae"] = m.energy_balance_dae;
  mj["energy_balance_ode"] = m.energy_balance_ode;
  mj["energy_reference"] = m.energy_reference;
  mj["model_self_check"] = optional_number(m.model_self_check);
  mj["model_self_check_term"] = m.model_self_check_term;
  mj["model_cross_check"] = optional_number(m.model_cross_check);
  mj["model_cross_check_rows"] = m.model_cross_check_rows;
  mj["dae_start_residual"] = optional_number(m.dae_start_residual);
  mj["settling_time_dae"] = optional_number(m.settling_time_dae);
  mj["settling_time_ode"] = optional_number(m.settling_time_ode);
  mj["peak_torque"] = m.peak_torque;
  mj["peak_velocity"] = m.peak_velocity;
  mj["min_singularity_margin"] = m.min_singularity_margin;
  mj["final_error"] = optional_number(m.final_error);
  if (m.velocity_bound) {
    mj["premise"] = {{"velocity_bound", *m.velocity_bound},
                     {"peak_velocity", m.peak_velocity},
                     {"assumption1_holds", *m.assumption1_holds},
                     {"max_v2_increase", *m.max_v2_increase}};
  }
  if (m.replay_disagreement_q) {
    mj["replay"] = {{"disagreement_q", *m.replay_disagreement_q}, {"status", m.replay_status}};
  }
  j["metrics"] = mj;
  j["solver"] = {{"dae", stats_json(r.dae, true)}, {"ode", stats_json(r.ode, false)}};
  return j;
}

std::string csv_header(const std::string& plant, const std::vector<std::string>& state_names) {
  std::string h = "t,q1,q2,q3,q4,dq1,dq2,dq3,dq4,u1,u2";
  if (plant == "dae") h += ",lambda1,lambda2,phi1,phi2,dphi1,dphi2";
  h += ",energy,work";
  for (const std::string& n : state_names) h += ',' + n;
  return h + '\n';
}

void append_csv_row(std::string* out, const Row& r, bool dae, std::size_t state_count) {
  char buf[32];
  auto put = [&](double v, bool first = false) {
    // every value is finite: the runner stops a plant before a non-finite row
    if (!std::isfinite(v)) throw std::logic_error("non-finite value in an output row");
    const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
    if (!first) out->push_back(',');
    out->append(buf, end);
  };
  put(r.t, true);
  for (int i = 0; i < 4; ++i) put(r.q(i));
  for (int i = 0; i < 4; ++i) put(r.dq(i));
  put(r.u(0)), put(r.u(1));
  if (dae) put(r.lambda(0)), put(r.lambda(1)), put(r.phi(0)), put(r.phi(1)), put(r.dphi(0)), put(r.dphi(1));
  put(r.energy), put(r.work);
  for (std::size_t i = 0; i < state_count; ++i) put(i < r.xi.size() ? r.xi[i] : 0.0);
  out->push_back('\n');
}

std::string make_csv(const PlantRun& run, const std::vector<std::string>& state_names) {
  std::string text = csv_header(run.plant, state_names);
  for (const Row& r : run.rows) append_csv_row(&text, r, run.plant == "dae", state_names.size());
  return text;
}

nlohmann::json run_record_json(const RunRecord& record) {
  json files = json::object();
  for (const RunRecord::File& f : record.files) files[f.name] = {{"rows", f.rows}, {"bytes", f.bytes}, {"fnv1a64", f.fnv1a64}};
  return {{"id", record.run_id}, {"files", files}};
}

void write_outputs(const Result& r, const std::filesystem::path& dir, bool force) {
  RunDirectory out(dir, force);
  RunRecord record{out.run_id(), {}};
  for (const PlantRun* p : {&r.dae, &r.ode}) {
    OutputFile f(out.staging() / (p->plant + ".csv"));
    f.write(make_csv(*p, r.state_names));
    f.close();
    record.files.push_back({p->plant + ".csv", static_cast<long>(p->rows.size()), f.bytes(), f.digest()});
  }
  json summary = make_summary(r);
  summary["run"] = run_record_json(record);
  OutputFile f(out.staging() / "summary.json");
  f.write(summary.dump(2, ' ', false, json::error_handler_t::replace) + "\n");
  f.close();
  out.commit();
}

}  // namespace fivebar::validation
