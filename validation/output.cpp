#include "validation/output.hpp"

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

json scenario_echo(const Scenario& s) {
  json j;
  j["name"] = s.name;
  j["source"] = s.source;
  json links = json::array();
  for (const model::Link& l : s.robot.links) {
    links.push_back({{"mass", l.mass}, {"length", l.length}, {"com", l.com}, {"inertia", l.inertia}});
  }
  j["robot"] = {{"links", links},
                {"base_distance", s.robot.base_distance},
                {"gravity", s.robot.gravity},
                {"singularity_threshold", s.robot.singularity_threshold}};
  j["initial"] = {{"q_deg", vec(s.q0 * kRadToDeg)}, {"dq", vec(s.dq0)}};
  j["target"] = {{"q_deg", vec(s.target * kRadToDeg)}};
  const ControllerSpec& c = s.controller;
  json cj = {{"type", c.type}};
  if (c.type == "output_feedback") {
    cj["L"] = c.gains.L, cj["a"] = c.gains.a, cj["b"] = c.gains.b;
    if (c.velocity_bound) cj["velocity_bound"] = *c.velocity_bound;
    else cj["c1"] = c.gains.c1;
    cj["observer_input"] = c.observer_input == controller::ObserverInput::applied ? "applied" : "commanded";
    cj["law"] = c.law == controller::ControlLaw::first_line ? "first_line" : "printed_second_line";
  }
  if (c.type == "pd_gravity" || c.type == "pd_filtered") cj["kp"] = vec(c.pd.kp), cj["kd"] = vec(c.pd.kd);
  if (c.type == "pd_filtered") cj["filter_tau"] = c.filter_tau;
  if (c.type == "constant") cj["torque"] = vec(c.torque);
  if (c.torque_limit) cj["torque_limit"] = vec(*c.torque_limit);
  if (c.period) cj["period"] = *c.period, cj["noise_std"] = c.noise_std, cj["seed"] = c.seed;
  j["controller"] = cj;
  j["simulation"] = {{"t_end", s.t_end},
                     {"output_dt", s.output_dt},
                     {"dae", {{"formulation", dae::to_string(s.dae.formulation)}, {"rtol", s.dae.rtol}, {"atol", s.dae.atol},
                              {"baumgarte_alpha", s.dae.baumgarte_alpha}, {"baumgarte_beta", s.dae.baumgarte_beta}}},
                     {"ode", {{"stepper", ode::to_string(s.ode.stepper)}, {"rtol", s.ode.rtol}, {"atol", s.ode.atol}}}};
  j["checks"] = {{"max_constraint_drift", s.checks.max_constraint_drift},
                 {"max_velocity_drift", s.checks.max_velocity_drift},
                 {"max_model_disagreement", s.checks.max_model_disagreement},
                 {"max_energy_balance", s.checks.max_energy_balance},
                 {"settle_tolerance", s.checks.settle_tolerance}};
  return j;
}

/// A number for a CSV cell: shortest round-trip form. Every value is finite
/// by construction (the plants stop before NaN); a non-finite one would be
/// an internal error, reported rather than written.
void cell(std::ostringstream& os, double v) {
  if (!std::isfinite(v)) throw std::logic_error("non-finite value in an output row");
  os << ',' << v;
}

}  // namespace

json make_summary(const Result& r) {
  const Metrics& m = r.metrics;
  json j;
  j["scenario"] = scenario_echo(r.scenario);
  j["complete"] = r.complete;
  j["verdict"] = r.verdict;
  j["failed_checks"] = r.failed_checks;
  json mj;
  mj["max_constraint_drift_position"] = m.max_constraint_drift_position;
  mj["max_constraint_drift_velocity"] = m.max_constraint_drift_velocity;
  mj["max_model_disagreement_q"] = m.max_model_disagreement_q;
  mj["max_model_disagreement_dq"] = m.max_model_disagreement_dq;
  mj["max_torque_disagreement"] = m.max_torque_disagreement;
  mj["energy_balance_residual_dae"] = m.energy_balance_residual_dae;
  mj["energy_balance_residual_ode"] = m.energy_balance_residual_ode;
  mj["energy_scale"] = m.energy_scale;
  mj["settling_time_dae"] = optional_number(m.settling_time_dae);
  mj["settling_time_ode"] = optional_number(m.settling_time_ode);
  mj["peak_torque"] = m.peak_torque;
  mj["peak_velocity"] = m.peak_velocity;
  mj["min_singularity_margin"] = m.min_singularity_margin;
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

std::string make_csv(const PlantRun& run, const std::vector<std::string>& state_names) {
  const bool dae = run.plant == "dae";
  std::ostringstream os;
  os.precision(17);
  os << "t,q1,q2,q3,q4,dq1,dq2,dq3,dq4,u1,u2";
  if (dae) os << ",lambda1,lambda2,phi1,phi2,dphi1,dphi2";
  os << ",energy,work";
  for (const std::string& n : state_names) os << ',' << n;
  os << '\n';
  for (const Row& r : run.rows) {
    os << r.t;
    for (int i = 0; i < 4; ++i) cell(os, r.q(i));
    for (int i = 0; i < 4; ++i) cell(os, r.dq(i));
    cell(os, r.u(0)), cell(os, r.u(1));
    if (dae) {
      cell(os, r.lambda(0)), cell(os, r.lambda(1)), cell(os, r.phi(0)), cell(os, r.phi(1));
      cell(os, r.dphi(0)), cell(os, r.dphi(1));
    }
    cell(os, r.energy), cell(os, r.work);
    for (std::size_t i = 0; i < state_names.size(); ++i) cell(os, i < r.xi.size() ? r.xi[i] : 0.0);
    os << '\n';
  }
  return os.str();
}

void write_file_atomically(const std::filesystem::path& path, const std::string& text) {
  const std::filesystem::path tmp = path.string() + ".tmp";
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error("cannot write " + tmp.string());
    out << text;
    out.flush();
    if (!out) throw std::runtime_error("write failed for " + tmp.string());
  }
  std::filesystem::rename(tmp, path);
}

void write_outputs(const Result& r, const std::filesystem::path& dir, bool force) {
  const char* names[] = {"summary.json", "dae.csv", "ode.csv"};
  if (!force) {
    for (const char* n : names) {
      if (std::filesystem::exists(dir / n)) {
        throw OutputExistsError("output directory " + dir.string() + " already holds " + n +
                                " (use --force to overwrite, or --out for another directory)");
      }
    }
  }
  std::filesystem::create_directories(dir);
  // the CSVs first, the summary last: a summary present means the run's files are all there
  write_file_atomically(dir / "dae.csv", make_csv(r.dae, r.state_names));
  write_file_atomically(dir / "ode.csv", make_csv(r.ode, r.state_names));
  write_file_atomically(dir / "summary.json", make_summary(r).dump(2) + "\n");
}

}  // namespace fivebar::validation
