#include "validation/runner.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>

#include "controller/gain_design.hpp"
#include "controller/output_feedback.hpp"
#include "controller/sampled.hpp"
#include "dae/dae_plant.hpp"
#include "model/errors.hpp"
#include "ode/ode_plant.hpp"

namespace fivebar::validation {
namespace {

Row to_row(const dae::DaeSample& s) {
  return {s.t, s.q, s.dq, s.u, s.lambda, s.phi, s.dphi, s.energy, s.work, s.margin, s.controller_state};
}
Row to_row(const ode::OdeSample& s) {
  Row r;
  r.t = s.t, r.q = s.q, r.dq = s.dq, r.u = s.u, r.energy = s.energy, r.work = s.work, r.margin = s.margin;
  r.xi = s.controller_state;
  return r;
}

/// One plant with its loop: continuous controllers are integrated by the
/// plant; a SampledController is sampled at every k Ts, the plant stopped
/// exactly there and restarted with the new held torque.
template <typename Plant>
class PlantLoop {
 public:
  PlantLoop(Plant* plant, PlantRun* run) : plant_(plant), run_(run) {
    sampler_ = dynamic_cast<controller::SampledController*>(&plant_->controller());
  }

  /// Starts at (q0, dq0); false if the start failed (recorded in run).
  bool start(const Vec2& q0, const Vec2& dq0) {
    return guarded([&] {
      plant_->reset(q0, dq0);
      if (sampler_) {
        sampler_->sample(0.0, measure());
        plant_->restart();
      }
      record();
    });
  }

  /// Advances to t and records a row; false once the plant has stopped.
  bool advance_to(double t) {
    if (stopped_) return false;
    return guarded([&] {
      if (sampler_) {
        const double ts = sampler_->options().period;
        while (true) {
          const double t_sample = static_cast<double>(next_sample_) * ts;
          if (t_sample > t + 1e-12 * std::max(1.0, t)) break;
          const bool at_output = std::abs(t_sample - t) <= 1e-12 * std::max(1.0, t);
          if (!step_to(at_output ? t : t_sample, true)) return;
          sampler_->sample(plant_->time(), measure());
          plant_->restart();
          ++next_sample_;
          if (at_output) {
            record();
            return;
          }
        }
      }
      if (step_to(t, false)) record();
    });
  }

  bool stopped() const { return stopped_; }

 private:
  controller::Measurement measure() const {
    const auto s = plant_->sample();
    controller::Measurement m;
    m.q = s.q.template head<2>();
    m.dq = s.dq.template head<2>();
    return m;
  }

  bool step_to(double t, bool exactly) {
    if (plant_->advance_to(t, exactly) == plant::Status::ok) return true;
    run_->status = "singular";
    run_->reason = plant_->stop_reason();
    record();  // the state where it stopped
    stopped_ = true;
    return false;
  }

  void record() {
    Row r = to_row(plant_->sample());
    if (sampler_) r.xi = sampler_->inner_state();
    run_->t_reached = r.t;
    run_->rows.push_back(std::move(r));
  }

  template <typename F>
  bool guarded(F&& f) {
    try {
      f();
    } catch (const plant::SolverError& e) {
      run_->status = "solver_failure";
      run_->reason = e.what();
      stopped_ = true;
    } catch (const model::AssemblyError& e) {
      run_->status = "model_error";
      run_->reason = e.what();
      stopped_ = true;
    } catch (const model::SingularityError& e) {
      run_->status = "model_error";
      run_->reason = e.what();
      stopped_ = true;
    }
    run_->stats = plant_->stats();
    run_->step_peaks = plant_->step_peaks();
    return !stopped_;
  }

  Plant* plant_;
  PlantRun* run_;
  controller::SampledController* sampler_ = nullptr;
  long next_sample_ = 1;
  bool stopped_ = false;
};

/// The DAE run's torque history as an open-loop input: linear between the
/// output samples, or held (zero-order) for a sampled controller.
class TorqueReplay final : public controller::Controller {
 public:
  TorqueReplay(const std::vector<Row>* rows, bool hold) : rows_(rows), hold_(hold) {}
  std::string name() const override { return "replay"; }
  Vec2 torque(double t, std::span<const double> /*xi*/, const controller::Measurement& /*y*/) const override {
    const std::vector<Row>& r = *rows_;
    auto it = std::upper_bound(r.begin(), r.end(), t, [](double x, const Row& row) { return x < row.t; });
    if (it == r.begin()) return r.front().u;
    if (it == r.end()) return r.back().u;
    const Row& b = *it;
    const Row& a = *(it - 1);
    if (hold_) return a.u;
    const double w = (t - a.t) / (b.t - a.t);
    return (1.0 - w) * a.u + w * b.u;
  }
  std::unique_ptr<controller::Controller> clone() const override { return std::make_unique<TorqueReplay>(*this); }

 private:
  const std::vector<Row>* rows_;
  bool hold_;
};

double wrapped(double a) { return std::abs(std::remainder(a, 2.0 * M_PI)); }

std::optional<double> settling_time(const std::vector<Row>& rows, const Vec2& qd, double tol, bool complete) {
  if (!complete) return std::nullopt;
  std::optional<double> settled;
  for (const Row& r : rows) {
    if ((r.q.head<2>() - qd).cwiseAbs().maxCoeff() < tol) {
      if (!settled) settled = r.t;
    } else {
      settled.reset();
    }
  }
  return settled;
}

/// The premise checks of the paper's compensator.
void premise_checks(const Scenario& s, Metrics* m, const std::vector<Row>& rows) {
  if (s.controller.type != "output_feedback" || rows.empty()) return;
  const controller::GainDesign d = controller::design_gains(s.robot, s.controller.gains, {}, s.controller.velocity_bound);
  m->velocity_bound = d.velocity_bound ? *d.velocity_bound : d.gains.c1 / (6.0 * d.p_norm * d.k_phi);
  m->assumption1_holds = m->peak_velocity <= *m->velocity_bound;
  double worst = 0.0;
  auto v2 = [&](const Row& r) {
    if (r.xi.size() < 4) return 0.0;
    return controller::calc_lyapunov_v2(d.gains, d.p_matrix, r.q.head<2>() - s.target, r.dq.head<2>(),
                                        Vec2(r.xi[0], r.xi[1]), Vec2(r.xi[2], r.xi[3]));
  };
  const double floor = 1e-14 * std::max(v2(rows.front()), 1e-300);
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const double prev = v2(rows[k - 1]);
    if (prev < floor) break;
    worst = std::max(worst, (v2(rows[k]) - prev) / prev);
  }
  m->max_v2_increase = worst;
}

Metrics compute_metrics(const Scenario& s, const PlantRun& dae, const PlantRun& ode, bool complete) {
  Metrics m;
  const std::size_t n = std::min(dae.rows.size(), ode.rows.size());
  double de_dae = 0, de_ode = 0, w_max = 0;
  for (const Row& r : dae.rows) {
    m.max_constraint_drift_position = std::max(m.max_constraint_drift_position, r.phi.norm());
    m.max_constraint_drift_velocity = std::max(m.max_constraint_drift_velocity, r.dphi.norm());
    m.energy_balance_residual_dae = std::max(m.energy_balance_residual_dae, std::abs(r.energy - dae.rows.front().energy - r.work));
    de_dae = std::max(de_dae, std::abs(r.energy - dae.rows.front().energy));
    w_max = std::max(w_max, std::abs(r.work));
    m.peak_torque = std::max(m.peak_torque, r.u.cwiseAbs().maxCoeff());
    m.peak_velocity = std::max(m.peak_velocity, r.dq.head<2>().norm());
    m.min_singularity_margin = std::min(m.min_singularity_margin, r.margin);
  }
  for (const Row& r : ode.rows) {
    m.energy_balance_residual_ode = std::max(m.energy_balance_residual_ode, std::abs(r.energy - ode.rows.front().energy - r.work));
    de_ode = std::max(de_ode, std::abs(r.energy - ode.rows.front().energy));
    w_max = std::max(w_max, std::abs(r.work));
    m.min_singularity_margin = std::min(m.min_singularity_margin, r.margin);
  }
  m.energy_scale = std::max({1.0, de_dae, de_ode, w_max});
  // the output rows can miss a transient shorter than output_dt; the steps do not
  m.peak_velocity = std::max(m.peak_velocity, dae.step_peaks.velocity);
  for (std::size_t k = 0; k < n; ++k) {
    const Row& a = dae.rows[k];
    const Row& b = ode.rows[k];
    for (int i = 0; i < 4; ++i) m.max_model_disagreement_q = std::max(m.max_model_disagreement_q, wrapped(a.q(i) - b.q(i)));
    m.max_model_disagreement_dq = std::max(m.max_model_disagreement_dq, (a.dq - b.dq).cwiseAbs().maxCoeff());
    m.max_torque_disagreement = std::max(m.max_torque_disagreement, (a.u - b.u).cwiseAbs().maxCoeff());
  }
  m.settling_time_dae = settling_time(dae.rows, s.target, s.checks.settle_tolerance, complete);
  m.settling_time_ode = settling_time(ode.rows, s.target, s.checks.settle_tolerance, complete);
  premise_checks(s, &m, dae.rows);
  return m;
}

void judge(Result* r, Plants plants) {
  const Checks& c = r->scenario.checks;
  const Metrics& m = r->metrics;
  auto check = [r](const char* name, double value, double limit) {
    if (value <= limit) return;
    std::ostringstream os;
    os << name << " = " << value << " > " << limit;
    r->failed_checks.push_back(os.str());
  };
  if (plants != Plants::ode_only) {
    check("max_constraint_drift_position", m.max_constraint_drift_position, c.max_constraint_drift);
    check("max_constraint_drift_velocity", m.max_constraint_drift_velocity, c.max_velocity_drift);
    check("energy_balance_residual_dae / energy_scale", m.energy_balance_residual_dae / m.energy_scale, c.max_energy_balance);
  }
  if (plants == Plants::both) check("max_model_disagreement_q", m.max_model_disagreement_q, c.max_model_disagreement);
  if (plants != Plants::dae_only) {
    check("energy_balance_residual_ode / energy_scale", m.energy_balance_residual_ode / m.energy_scale, c.max_energy_balance);
  }
  if (!r->complete) {
    r->verdict = "aborted";
  } else {
    r->verdict = r->failed_checks.empty() ? "pass" : "fail";
  }
}

std::vector<std::string> state_names_of(const controller::Controller& c) {
  const auto* sampled = dynamic_cast<const controller::SampledController*>(&c);
  const controller::Controller& inner = sampled ? sampled->inner() : c;
  std::vector<std::string> names;
  for (int i = 0; i < inner.state_size(); ++i) names.push_back(inner.state_name(i));
  return names;
}

/// The replay comparison: the ODE plant driven open loop by the DAE's torques,
/// over the span the DAE covered.
void replay(const Scenario& s, const RunOptions& options, Result* r) {
  Scenario open_loop = s;
  open_loop.t_end = r->dae.rows.back().t;
  RunOptions o;
  o.plants = Plants::ode_only;
  o.ode_robot = options.ode_robot;
  o.replay = false;
  const TorqueReplay input(&r->dae.rows, s.controller.period.has_value());
  const Result rr = run_scenario(open_loop, input, o);
  double gap = 0.0;
  const std::size_t n = std::min(rr.ode.rows.size(), r->dae.rows.size());
  for (std::size_t k = 0; k < n; ++k) {
    for (int i = 0; i < 4; ++i) gap = std::max(gap, wrapped(rr.ode.rows[k].q(i) - r->dae.rows[k].q(i)));
  }
  r->metrics.replay_disagreement_q = gap;
  r->metrics.replay_status = rr.ode.status;
}

}  // namespace

Result run_scenario(const Scenario& s, const RunOptions& options) {
  return run_scenario(s, *make_controller(s), options);
}

Result run_scenario(const Scenario& s, const controller::Controller& prototype, const RunOptions& options) {
  const Plants plants = options.plants;
  const Progress& progress = options.progress;
  Result r;
  r.scenario = s;
  r.state_names = state_names_of(prototype);
  r.dae.plant = "dae";
  r.dae.method = dae::to_string(s.dae.formulation);
  r.ode.plant = "ode";
  r.ode.method = ode::to_string(s.ode.stepper);
  std::optional<dae::DaePlant> dae_plant;
  std::optional<ode::OdePlant> ode_plant;
  std::optional<PlantLoop<dae::DaePlant>> dae_loop;
  std::optional<PlantLoop<ode::OdePlant>> ode_loop;
  bool running = true;
  if (plants != Plants::ode_only) {
    dae_plant.emplace(s.robot, s.dae, prototype.clone());
    dae_loop.emplace(&*dae_plant, &r.dae);
    running = dae_loop->start(s.q0, s.dq0) && running;
  } else {
    r.dae.status = "not_run";
  }
  if (plants != Plants::dae_only) {
    ode_plant.emplace(options.ode_robot.value_or(s.robot), s.ode, prototype.clone());
    ode_loop.emplace(&*ode_plant, &r.ode);
    running = ode_loop->start(s.q0, s.dq0) && running;
  } else {
    r.ode.status = "not_run";
  }
  const auto steps = static_cast<long>(std::ceil(s.t_end / s.output_dt - 1e-9));
  for (long k = 1; k <= steps && running; ++k) {
    const double t = std::min(static_cast<double>(k) * s.output_dt, s.t_end);
    // lockstep: the comparison ends where either plant stops
    if (dae_loop) running = dae_loop->advance_to(t) && running;
    if (ode_loop) running = ode_loop->advance_to(t) && running;
    if (progress) progress(t, s.t_end);
  }
  auto done = [](const PlantRun& p) { return p.status == "complete" || p.status == "not_run"; };
  r.complete = done(r.dae) && done(r.ode);
  r.metrics = compute_metrics(s, r.dae, r.ode, r.complete);
  if (plants == Plants::both && options.replay && r.dae.rows.size() > 1) replay(s, options, &r);
  judge(&r, plants);
  return r;
}

}  // namespace fivebar::validation
