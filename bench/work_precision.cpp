#include "bench/work_precision.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include "model/constraint.hpp"
#include "validation/runner.hpp"

namespace fivebar::bench {

std::vector<Config> all_configs() {
  using dae::Formulation;
  return {
      {"dae-ggl", true, Formulation::ggl, 0.0, {}},
      {"dae-index1", true, Formulation::index1, 0.0, {}},
      {"dae-index1-baumgarte", true, Formulation::index1, 20.0, {}},
      {"dae-index3", true, Formulation::index3, 0.0, {}},
      {"ode-rosenbrock4", false, {}, 0.0, ode::Stepper::rosenbrock4},
      {"ode-dopri5", false, {}, 0.0, ode::Stepper::dopri5},
      {"ode-auto", false, {}, 0.0, ode::Stepper::automatic},
      {"dae-ggl-sundials-kernels", true, Formulation::ggl, 0.0, {}, false},
      {"ode-rosenbrock4-fd-jacobian", false, {}, 0.0, ode::Stepper::rosenbrock4, true, ode::Jacobian::finite_difference},
  };
}

validation::Scenario study_scenario(const std::string& name, const std::filesystem::path& dir) {
  auto file = [&](const char* f) { return validation::parse_scenario_file((dir / f).string()); };
  validation::Scenario s;
  if (name == "free_fall") {
    s = file("free-fall.yaml");
  } else if (name == "pd_move") {
    s = file("pd-gravity.yaml");
  } else if (name == "paper_L20" || name == "paper_L800") {
    s = file("paper-fig3.yaml");
    s.controller.gains.L = name == "paper_L20" ? 20.0 : 800.0;
  } else {
    throw std::invalid_argument("unknown study scenario '" + name + "' (free_fall, pd_move, paper_L20, paper_L800)");
  }
  s.name = name;
  return s;
}

validation::Scenario configured(validation::Scenario s, const Config& c, double rtol) {
  if (c.dae) {
    s.dae.formulation = c.formulation;
    s.dae.baumgarte_alpha = s.dae.baumgarte_beta = c.baumgarte;
    s.dae.rtol = rtol;
    s.dae.atol = rtol * 1e-2;
    s.dae.fivebar_kernels = c.fivebar_kernels;
  } else {
    s.ode.stepper = c.stepper;
    s.ode.jacobian = c.jacobian;
    s.ode.rtol = rtol;
    s.ode.atol = rtol * 1e-2;
  }
  return s;
}

Measurement measure(const validation::Scenario& s, const Config& c, int repeats) {
  validation::RunOptions options;
  options.plants = c.dae ? validation::Plants::dae_only : validation::Plants::ode_only;
  options.replay = false;
  Measurement m;
  std::vector<double> walls;
  for (int k = 0; k < std::max(1, repeats); ++k) {
    validation::Result r;
    try {
      r = validation::run_scenario(s, options);
    } catch (const std::invalid_argument&) {
      // the plant refused the start before a step (index3 on the stiff start, docs/dae.md)
      m.status = "refused";
      return m;
    }
    const validation::PlantRun& p = c.dae ? r.dae : r.ode;
    walls.push_back(p.stats.wall_time_s);
    if (k > 0) continue;
    m.status = p.status;
    m.t_reached = p.t_reached;
    m.steps = p.stats.steps, m.rhs_evals = p.stats.rhs_evals, m.jacobian_evals = p.stats.jacobian_evals;
    for (const validation::Row& row : p.rows) {
      m.t.push_back(row.t);
      m.q.push_back(row.q);
      // recomputed from q', dq' for both plants alike (the ODE's closure is exact to round-off)
      m.peak_drift_position = std::max(m.peak_drift_position, model::calc_constraint(s.robot, row.q).norm());
      m.peak_drift_velocity = std::max(m.peak_drift_velocity, (model::calc_constraint_jacobian(s.robot, row.q) * row.dq).norm());
    }
  }
  std::sort(walls.begin(), walls.end());
  const std::size_t n = walls.size();
  m.wall_s = n % 2 ? walls[n / 2] : 0.5 * (walls[n / 2 - 1] + walls[n / 2]);
  m.repeats = static_cast<int>(n);
  return m;
}

std::optional<double> max_error(const Measurement& run, const Measurement& ref) {
  if (run.status != "complete" || ref.status != "complete") return std::nullopt;
  double worst = 0.0;
  const std::size_t n = std::min(run.t.size(), ref.t.size());
  for (std::size_t k = 0; k < n; ++k) {
    if (std::abs(run.t[k] - ref.t[k]) > 1e-9) return std::nullopt;  // not the same grid
    for (int i = 0; i < 4; ++i) worst = std::max(worst, std::abs(std::remainder(run.q[k](i) - ref.q[k](i), 2.0 * M_PI)));
  }
  return worst;
}

namespace {

Config config_named(const std::string& name) {
  for (const Config& c : all_configs()) {
    if (c.name == name) return c;
  }
  throw std::logic_error("no configuration " + name);
}

void log(const StudyOptions& o, const std::string& line) {
  if (o.verbose) std::cerr << "work-precision: " << line << "\n";
}

std::string cell(double v) {
  if (!std::isfinite(v)) throw std::logic_error("non-finite value in a study row");
  std::ostringstream os;
  os.precision(6);
  os << v;
  return os.str();
}

std::string cell(const std::optional<double>& v) { return v ? cell(*v) : std::string(); }

}  // namespace

Study run_study(const StudyOptions& o) {
  Study study;
  for (const std::string& name : o.scenarios) {
    const validation::Scenario base = study_scenario(name, o.scenario_dir);
    log(o, name + ": reference (ggl and rosenbrock4 at rtol " + cell(o.reference_rtol) + ")");
    const Measurement ref = measure(configured(base, config_named("dae-ggl"), o.reference_rtol), config_named("dae-ggl"), 1);
    const Measurement cross =
        measure(configured(base, config_named("ode-rosenbrock4"), o.reference_rtol), config_named("ode-rosenbrock4"), 1);
    study.references.push_back({name, ref.status, max_error(cross, ref)});
    for (const Config& c : o.configs) {
      for (double rtol : o.rtols) {
        log(o, name + " " + c.name + " rtol " + cell(rtol));
        StudyRow row{name, c, rtol, rtol * 1e-2, measure(configured(base, c, rtol), c, o.repeats), {}};
        row.error = max_error(row.m, ref);
        row.m.t.clear(), row.m.q.clear();  // the rows are needed for the error only
        study.rows.push_back(std::move(row));
      }
    }
  }
  return study;
}

const std::vector<std::string>& study_columns() {
  static const std::vector<std::string> columns = {
      "scenario",       "plant",          "config",        "rtol",          "atol",
      "status",         "t_reached",      "error_q_max",   "reference_accuracy", "wall_ms_per_sim_s",
      "repeats",        "steps",          "rhs_evals",     "jacobian_evals", "peak_drift_position",
      "peak_drift_velocity"};
  return columns;
}

std::string study_csv(const Study& s) {
  std::ostringstream os;
  for (std::size_t i = 0; i < study_columns().size(); ++i) os << (i ? "," : "") << study_columns()[i];
  os << "\n";
  for (const StudyRow& r : s.rows) {
    std::optional<double> accuracy;
    for (const ReferenceInfo& ref : s.references) {
      if (ref.scenario == r.scenario) accuracy = ref.cross_check;
    }
    const double per_second = r.m.t_reached > 0.0 ? r.m.wall_s / r.m.t_reached : 0.0;
    os << r.scenario << ',' << (r.config.dae ? "dae" : "ode") << ',' << r.config.name << ',' << cell(r.rtol) << ',' << cell(r.atol) << ','
       << r.m.status << ',' << cell(r.m.t_reached) << ',' << cell(r.error) << ',' << cell(accuracy) << ',' << cell(per_second * 1e3) << ','
       << r.m.repeats << ',' << r.m.steps << ',' << r.m.rhs_evals << ',' << r.m.jacobian_evals << ',' << cell(r.m.peak_drift_position)
       << ',' << cell(r.m.peak_drift_velocity) << "\n";
  }
  return os.str();
}

std::vector<GrowthRow> run_growth(const StudyOptions& o) {
  std::vector<GrowthRow> rows;
  const double rtol = 1e-8;
  for (double t_end : {1.0, 10.0, 100.0}) {
    for (const char* name : {"dae-ggl", "ode-rosenbrock4"}) {
      validation::Scenario s = study_scenario("pd_move", o.scenario_dir);
      s.t_end = t_end;
      const Config c = config_named(name);
      log(o, "growth: pd_move t_end " + cell(t_end) + " " + name);
      GrowthRow r{"t_end", "pd_move", name, t_end, 0.0, measure(configured(s, c, rtol), c, t_end > 10.0 ? 3 : o.repeats)};
      r.m.t.clear(), r.m.q.clear();
      rows.push_back(std::move(r));
    }
  }
  for (double gain : {20.0, 100.0, 800.0}) {
    for (const char* name : {"dae-ggl", "ode-rosenbrock4", "ode-dopri5"}) {
      validation::Scenario s = study_scenario("paper_L800", o.scenario_dir);
      s.controller.gains.L = gain;
      const Config c = config_named(name);
      log(o, "growth: paper L " + cell(gain) + " " + name);
      GrowthRow r{"L", "paper", name, s.t_end, gain, measure(configured(s, c, rtol), c, o.repeats)};
      r.m.t.clear(), r.m.q.clear();
      rows.push_back(std::move(r));
    }
  }
  return rows;
}

std::string growth_csv(const std::vector<GrowthRow>& rows) {
  std::ostringstream os;
  os << "study,scenario,config,t_end,L,status,wall_ms,wall_ms_per_sim_s,repeats,steps,rhs_evals,jacobian_evals\n";
  for (const GrowthRow& r : rows) {
    os << r.study << ',' << r.scenario << ',' << r.config << ',' << cell(r.t_end) << ',' << cell(r.gain_l) << ',' << r.m.status << ','
       << cell(r.m.wall_s * 1e3) << ',' << cell(r.m.t_reached > 0 ? r.m.wall_s * 1e3 / r.m.t_reached : 0.0) << ',' << r.m.repeats << ','
       << r.m.steps << ',' << r.m.rhs_evals << ',' << r.m.jacobian_evals << "\n";
  }
  return os.str();
}

}  // namespace fivebar::bench
