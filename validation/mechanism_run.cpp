#include "validation/mechanism_run.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <tuple>
#include <type_traits>
#include <utility>
#include <vector>

#include "controller/mechanism_compensator.hpp"
#include "dae/mechanism_dae.hpp"
#include "ode/mechanism_ode.hpp"
#include "validation/output_grid.hpp"

namespace fivebar::validation {
namespace {

using model::VecX;

/// u = kp (target - q_a) - kd v_a, plus the static load with gravity; with
/// a model of its own (`own_model`: not the plant's mechanism), the load at
/// q' assembled on it from the measured independent coordinates.
class PdLaw final : public model::MechanismLaw {
 public:
  PdLaw(const model::Mechanism& m, MechanismPd pd, bool own_model)
      : m_(&m), pd_(std::move(pd)), actuated_(m.independent().begin(), m.independent().begin() + m.nu()), d_(m.make_data()),
        own_model_(own_model) {}
  PdLaw(const PdLaw& o)
      : model::MechanismLaw(o), m_(o.m_), pd_(o.pd_), actuated_(o.actuated_), d_(o.m_->make_data()), own_model_(o.own_model_) {}
  PdLaw& operator=(const PdLaw&) = delete;

  void input(double /*t*/, const VecX& /*xi*/, const VecX& q, const VecX& v, VecX* u) override {
    for (std::size_t k = 0; k < actuated_.size(); ++k) {
      const int j = actuated_[k];
      (*u)(static_cast<Eigen::Index>(k)) = pd_.kp[k] * (pd_.target[k] - q(j)) - pd_.kd[k] * v(j);
    }
    if (!pd_.gravity) return;
    const model::VecX* at = &q;
    if (own_model_) {
      assembled_ = q;  // the plant's dependent coordinates only pick the branch
      if (m_->assemble(&assembled_, *d_).outcome != model::AssemblyOutcome::ok) {
        throw std::runtime_error("the controller's model cannot be assembled at the measured coordinates");
      }
      at = &assembled_;
    }
    // a plant evaluates the input at its trial states; at a singular one the
    // reduced model has no load to give, and the plant's own step fails there
    if (!model::calc_static_load(*m_, *at, *d_, &terms_, &load_)) {
      throw std::runtime_error("the static load is undefined at a singular configuration");
    }
    *u += load_;
  }
  std::unique_ptr<model::MechanismLaw> clone() const override { return std::make_unique<PdLaw>(*this); }
  bool time_invariant() const override { return true; }

 private:
  const model::Mechanism* m_;
  MechanismPd pd_;
  std::vector<int> actuated_;
  std::unique_ptr<model::MechanismData> d_;
  bool own_model_;
  model::ReducedMechanismTerms terms_;
  VecX load_, assembled_;
};

/// The set point the metrics measure against: the PD's or the compensator's.
std::optional<std::vector<double>> law_target(const MechanismRunOptions& o) {
  if (o.pd) return o.pd->target;
  if (o.compensator) return o.compensator->target;
  return std::nullopt;
}

/// A plant's row at its output time t: the state from the plant, the
/// derived fields evaluated at it (the input by the run's copy of the law,
/// at the plant's law state; u is the caller's workspace).
template <typename Plant>
void fill_row(const model::Mechanism& m, model::MechanismLaw* law, model::MechanismData& d, const Plant& plant, double t, VecX* u, Row* r) {
  const VecX& q = plant.q();
  const VecX& v = plant.v();
  const VecX& xi = plant.law_state();
  r->t = t;
  r->q = q;
  r->dq = v;
  r->work = plant.work();
  r->xi.assign(xi.data(), xi.data() + xi.size());
  if constexpr (std::is_same_v<Plant, dae::MechanismDae>) r->lambda = plant.lambda();
  *u = VecX::Zero(m.nu());
  if (law) law->input(t, xi, q, v, u);
  r->u = *u;
  r->kinetic = m.kinetic_energy(q, v, d);
  r->energy = r->kinetic + m.potential_energy(q, d);
  m.calc_constraint(q, d);
  r->phi = d.phi;
  r->dphi.noalias() = d.phi_q * v;
  r->margin = m.factor_dependent_block(d);  // from the phi_q just evaluated (1 for nc = 0)
}

/// Folds a plant's rows into its MechanismMetrics as they come.
class MetricsFold {
 public:
  MetricsFold(const model::Mechanism& m, std::optional<std::vector<double>> target) : target_(std::move(target)) {
    actuated_.assign(m.independent().begin(), m.independent().begin() + m.nu());
  }
  void add(const Row& row) {
    if (row.u.size() > 0) out_.peak_input = std::max(out_.peak_input, row.u.cwiseAbs().maxCoeff());
    double rates = 0.0;
    for (const int j : actuated_) rates += row.dq(j) * row.dq(j);
    out_.peak_velocity = std::max(out_.peak_velocity, std::sqrt(rates));
    out_.min_margin = std::min(out_.min_margin, row.margin);
    if (!target_) return;
    double error = 0.0;
    for (std::size_t k = 0; k < actuated_.size(); ++k) error = std::max(error, std::abs((*target_)[k] - row.q(actuated_[k])));
    out_.final_error = error;
    if (error > kMechanismSettleTolerance) {
      out_.settling_time.reset();
    } else if (!out_.settling_time) {
      out_.settling_time = row.t;
    }
  }
  const MechanismMetrics& result() const { return out_; }

 private:
  std::optional<std::vector<double>> target_;
  std::vector<int> actuated_;
  MechanismMetrics out_;
};

MechanismCheck check(const std::string& name, const std::string& label, double value, double limit) {
  MechanismCheck c;
  c.name = name;
  c.label = label;
  c.value = value;
  c.limit = limit;
  c.status = value <= limit ? "pass" : "fail";
  return c;
}

/// The requirements, on the DAE plant's metrics (the ODE's where the DAE did
/// not run), appended to r->checks, and the controller verdict. Settling
/// and the final error need the whole run: not checked when that plant
/// stopped early.
void judge_requirements(const MechanismRunOptions& o, MechanismRunResult* r) {
  const MechanismRequirements& q = o.requirements;
  if (!q.any()) return;
  const bool on_dae = o.plants != Plants::ode_only;
  const std::string plant = on_dae ? "DAE" : "ODE";
  const std::string& status = on_dae ? r->dae_status : r->ode_status;
  const bool whole = status == "complete";
  const std::string stopped = "the " + plant + " plant stopped (" + status + ") at t = " + std::to_string(on_dae ? r->dae_t : r->ode_t) + " s";
  constexpr double kNever = std::numeric_limits<double>::infinity();
  auto requirement = [&](const char* name, const std::string& label, double value, double limit, bool motion) {
    MechanismCheck c = check(name, label, value, limit);
    c.kind = "controller";
    if (!whole && motion) {
      c.status = "not_checked";
      c.note = stopped;
    } else if (!whole) {
      c.note = "on the rows before the stop";
    }
    r->checks.push_back(c);
  };
  const MechanismMetrics& m = on_dae ? r->dae_metrics : r->ode_metrics;
  std::ostringstream tolerance;
  tolerance << plant << " settling time (within " << kMechanismSettleTolerance << " of the target for good) [s]";
  if (q.settle_within) requirement("settle_within", tolerance.str(), m.settling_time.value_or(kNever), *q.settle_within, true);
  if (q.final_error) {
    requirement("final_error", plant + " final error max |target - q_a| [rad or m]", m.final_error.value_or(kNever), *q.final_error, true);
  }
  if (q.max_input) requirement("max_input", plant + " peak input max |u_k| [N m or N]", m.peak_input, *q.max_input, false);
  bool failed = false, unchecked = false;
  for (const MechanismCheck& c : r->checks) {
    if (c.kind != "controller") continue;
    failed = failed || c.status == "fail";
    unchecked = unchecked || c.status == "not_checked";
  }
  r->controller_verdict = failed ? "fail" : unchecked ? "not_checked" : "pass";
}

}  // namespace

ode::DenseStepperKind ode_stepper_of(const MechanismRunOptions& o) {
  if (o.ode_stepper) return *o.ode_stepper;
  return o.compensator ? ode::DenseStepperKind::rosenbrock4 : ode::DenseStepperKind::dopri5;
}

void validate_mechanism_run(const MechanismFile& file, const MechanismRunOptions& o) {
  if (!(std::isfinite(o.t_end) && o.t_end > 0.0)) throw std::invalid_argument("t_end (--t-end) must be a positive number of seconds");
  if (!(std::isfinite(o.output_dt) && o.output_dt > 0.0)) throw std::invalid_argument("output_dt (--dt) must be a positive number of seconds");
  if (o.t_end / o.output_dt > 1e7) throw std::invalid_argument("t_end / output_dt (--t-end / --dt) exceeds 1e7 rows");
  if (!(o.rtol >= 1e-13 && o.rtol <= 1e-3)) throw std::invalid_argument("rtol (--rtol) must be within [1e-13, 1e-3]");
  if (o.max_steps < 1) throw std::invalid_argument("max_steps (--max-steps) must be >= 1");
  if (o.timeout_s && !(std::isfinite(*o.timeout_s) && *o.timeout_s > 0.0)) {
    throw std::invalid_argument("timeout (--timeout) must be a positive number of seconds");
  }
  if ((o.pd ? 1 : 0) + (o.input ? 1 : 0) + (o.law ? 1 : 0) + (o.compensator ? 1 : 0) > 1) {
    throw std::invalid_argument("a run takes one input law: the PD, the compensator or a law of its own");
  }
  // a mechanism built in code, not read from a file (whose reader says where)
  for (const auto& [n, what] : {std::pair{file.mechanism->nq(), "coordinates"}, {file.mechanism->nc(), "closure constraints"},
                                {file.mechanism->nu(), "actuators"}}) {
    if (const std::string error = plant::row_capacity_error(n, what); !error.empty()) throw std::invalid_argument(file.source + ": " + error);
  }
  const auto nu = static_cast<std::size_t>(file.mechanism->nu());
  if (o.compensator) {
    const auto ni = file.mechanism->independent().size();
    if (nu != ni) {
      throw std::invalid_argument("compensator (--compensator): the paper's compensator needs a fully actuated mechanism; " +
                                  file.source + " has " + std::to_string(nu) + " actuators for " + std::to_string(ni) +
                                  " independent coordinates");
    }
    if (o.compensator->target.size() != ni) {
      throw std::invalid_argument("target (--target-deg) needs " + std::to_string(ni) +
                                  " values, one per actuated joint; got " + std::to_string(o.compensator->target.size()));
    }
    for (double x : o.compensator->target) {
      if (!std::isfinite(x)) throw std::invalid_argument("target (--target-deg): every value must be finite");
    }
    o.compensator->gains.validate();
  }
  const MechanismRequirements& q = o.requirements;
  for (const auto& [name, value] : {std::pair{"requirements.settle_within (--settle-within)", q.settle_within},
                                    {"requirements.final_error (--final-error)", q.final_error},
                                    {"requirements.max_input (--max-input)", q.max_input}}) {
    if (value && !(std::isfinite(*value) && *value >= 0.0)) throw std::invalid_argument(std::string(name) + " must be a finite number >= 0");
  }
  if ((q.settle_within || q.final_error) && !o.pd && !o.compensator) {
    throw std::invalid_argument(
        "requirements.settle_within and final_error (--settle-within, --final-error) need a target: the PD law or the compensator");
  }
  if (o.controller_model) {
    const model::PlanarLinkage& a = *file.mechanism;
    const model::PlanarLinkage& b = *o.controller_model;
    if (!o.compensator && !(o.pd && o.pd->gravity)) {
      throw std::invalid_argument("controller.model: only a model-based law (pd_gravity, the compensator) has a model of its own");
    }
    if (a.coordinate_names() != b.coordinate_names() || a.independent() != b.independent() || a.nc() != b.nc() || a.nu() != b.nu()) {
      throw std::invalid_argument("controller.model: the controller's model must have the robot's joints, closures and actuators "
                                  "(the same coordinates, independent ones and inputs); only its parameters may differ");
    }
  }
  if (!o.pd) return;
  if (nu == 0) throw std::invalid_argument("kp, kd, target (--kp/--kd/--target-deg): the mechanism has no actuated joint");
  const auto ni = file.mechanism->independent().size();
  if (o.pd->gravity && nu != ni) {
    throw std::invalid_argument("gravity (--gravity): the static load can be compensated only on a fully actuated mechanism; " +
                                file.source + " has " + std::to_string(nu) + " actuators for " +
                                std::to_string(ni) + " independent coordinates");
  }
  for (const auto& [name, list] : {std::pair{"kp (--kp)", &o.pd->kp}, {"kd (--kd)", &o.pd->kd}, {"target (--target-deg)", &o.pd->target}}) {
    if (list->size() != nu) {
      throw std::invalid_argument(std::string(name) + " needs " + std::to_string(nu) + " values, one per actuated joint; got " +
                                  std::to_string(list->size()));
    }
    for (double x : *list) {
      if (!std::isfinite(x)) throw std::invalid_argument(std::string(name) + ": every value must be finite");
    }
  }
}

std::unique_ptr<model::MechanismLaw> make_mechanism_law(const MechanismFile& file, const MechanismRunOptions& o) {
  validate_mechanism_run(file, o);
  const model::Mechanism& m = o.controller_model ? *o.controller_model : *file.mechanism;
  if (o.input) return model::make_law(o.input);
  if (o.law) return o.law->clone();
  if (o.pd) return std::make_unique<PdLaw>(m, *o.pd, o.controller_model != nullptr);
  if (o.compensator) {
    return std::make_unique<controller::MechanismCompensator>(
        m, Eigen::Map<const VecX>(o.compensator->target.data(), static_cast<Eigen::Index>(o.compensator->target.size())),
        o.compensator->gains);
  }
  return nullptr;
}

MechanismRunResult run_mechanism(const MechanismFile& file, const MechanismRunOptions& o,
                                 const std::function<void(const std::string&, const Row&)>& on_row) {
  const model::Mechanism& m = *file.mechanism;
  const std::unique_ptr<model::MechanismLaw> law = make_mechanism_law(file, o);
  // the rows' inputs from the plants' law states, by a copy of the law's own
  const std::unique_ptr<model::MechanismLaw> row_law = law ? law->clone() : nullptr;
  const VecX q0 = file.configuration;
  const VecX v0 = VecX::Zero(m.nq());
  dae::MechanismDae dae(m, {o.rtol, o.rtol / 100.0, o.max_steps, o.formulation}, law.get());
  ode::MechanismOdeOptions oo;
  oo.rtol = o.rtol;
  oo.atol = o.rtol / 100.0;
  oo.max_steps = o.max_steps;
  oo.singularity_threshold = file.singularity_threshold;
  oo.stepper = ode_stepper_of(o);
  ode::MechanismOde ode(m, oo, law.get());
  bool dae_on = o.plants != Plants::ode_only, ode_on = o.plants != Plants::dae_only;
  if (dae_on) dae.reset(0.0, q0, v0);
  if (ode_on) ode.reset(0.0, q0, v0);
  // the run's watch: each plant's budget, the deadline and the interrupt,
  // consulted after every accepted step (plant::Driver)
  const plant::RunWatch watch(o.max_steps, o.timeout_s, o.interrupt);
  dae.set_watch(&watch);
  ode.set_watch(&watch);
  auto data = m.make_data();
  VecX u;  // the rows' input
  MechanismRunResult r;
  if (!dae_on) r.dae_status = "not_run";
  if (!ode_on) r.ode_status = "not_run";
  const double e0 = m.kinetic_energy(q0, v0, *data) + m.potential_energy(q0, *data);
  double peak_kinetic = 0.0, peak_work = 0.0, drift = 0.0, velocity_drift = 0.0, gap = 0.0, energy_dae = 0.0, energy_ode = 0.0;
  double q_scale = 1.0;
  const long rows = static_cast<long>(std::floor(o.t_end / o.output_dt + 1e-9));
  MetricsFold dae_fold(m, law_target(o)), ode_fold(m, law_target(o));
  // the limits' scales come from the reference plant's rows while it runs:
  // the DAE's, the ODE's where the DAE does not run
  const bool scales_from_dae = o.plants != Plants::ode_only;
  for (long k = 0; k <= rows; ++k) {
    const double t = output_time(k, o.output_dt);
    Row a, b;
    // one plant to t: its row at t (true), or its stop (off, with the
    // status, the reason and the time it stopped: a singular crossing as
    // the driver located it). The rows stay on the output grid: at a
    // crossing of a threshold such as 1e-6 the dependent rates rho v_i
    // carry the dense output's error times 1 / measure (the free five-bar's
    // energy there is 16 % off), a row no check should read
    auto advance = [&](auto& plant, bool* on, Row* row, double* reached, std::string* status, std::string* reason) {
      if (!*on) return false;
      plant::Status s = plant::Status::ok;
      try {
        s = plant.advance_to(t);
      } catch (const model::InputError&) {
        throw;  // the input law gave up: not this plant's failure
      } catch (const plant::SolverError& e) {
        *on = false;
        // the ODE's Newton lost the branch; any other failure is the integrator's
        *status = e.flag_name() == "ODE_NEWTON_FAILED" ? "assembly_failure" : "solver_failure";
        *reason = e.what();
        return false;
      } catch (const std::exception& e) {  // anything else the plant met (a SUNDIALS call): its failure, named
        *on = false;
        *status = "solver_failure";
        *reason = e.what();
        return false;
      }
      if (s != plant::Status::ok) {
        *on = false;
        *status = s == plant::Status::singular ? "singular"
                  : s == plant::Status::diverged ? "diverged"
                                                 : plant::to_string(plant.stop_cause());
        *reason = plant.stop_reason();
        if (s != plant::Status::diverged) *reached = plant.time();
        return false;
      }
      fill_row(m, row_law.get(), *data, plant, t, &u, row);
      *reached = t;
      return true;
    };
    const bool dae_row = advance(dae, &dae_on, &a, &r.dae_t, &r.dae_status, &r.dae_reason);
    const bool ode_row = advance(ode, &ode_on, &b, &r.ode_t, &r.ode_status, &r.ode_reason);
    if (!dae_row && !ode_row) break;
    if (dae_row) {
      on_row("dae", a);
      dae_fold.add(a);
      drift = std::max(drift, a.closure());
      velocity_drift = std::max(velocity_drift, a.velocity_closure());
      energy_dae = std::max(energy_dae, std::abs(a.energy - e0 - a.work));
    }
    if (ode_row) {
      on_row("ode", b);
      ode_fold.add(b);
      energy_ode = std::max(energy_ode, std::abs(b.energy - e0 - b.work));
    }
    if (const bool on = scales_from_dae ? dae_row : ode_row; on) {
      const Row* s = scales_from_dae ? &a : &b;
      peak_kinetic = std::max(peak_kinetic, s->kinetic);
      peak_work = std::max(peak_work, std::abs(s->work));
      q_scale = std::max(q_scale, s->q.cwiseAbs().maxCoeff());
    }
    if (dae_on && ode_on) gap = std::max(gap, (a.q - b.q).cwiseAbs().maxCoeff());  // both at t
    ++r.rows;
    // an interrupt or a timeout also between rows (a plant may take no step
    // to the next one): both plants stop at this row
    if (const plant::StopCause c = watch.check_now(); c != plant::StopCause::none && k < rows) {
      for (auto [on, status, reason] : {std::tuple{&dae_on, &r.dae_status, &r.dae_reason}, std::tuple{&ode_on, &r.ode_status, &r.ode_reason}}) {
        if (!*on) continue;
        *on = false;
        *status = plant::to_string(c);
        *reason = plant::describe_stop(c, t, o.max_steps);
      }
      break;
    }
  }
  // Limits from the tolerance, each 10 to 100 times above the largest value
  // the shipped mechanisms measure at rtol 1e-8 and 1e-10 (docs/mechanisms.md):
  // the DAE holds phi to its Newton tolerance, Phi_q v to its error test,
  // and the plants' agreement and the energy to a global error of up to
  // some 100 rtol of their scale.
  const double size = file.mechanism->length_scale();
  r.checks.push_back(check("max_constraint_drift_position", "DAE closure max |phi|", drift, 10.0 * o.rtol * size));
  // a speed scale: the bodies' mean speed at the kinetic energy's peak, at least size / 1 s
  const double v_scale = std::max(std::sqrt(2.0 * peak_kinetic / file.mechanism->mass_scale()), size);
  r.checks.push_back(check("max_constraint_drift_velocity", "DAE velocity closure max |Phi_q v|", velocity_drift,
                           100.0 * o.rtol * v_scale));
  r.checks.push_back(check("max_model_disagreement_q", "DAE vs ODE coordinates", gap, 1e4 * o.rtol * q_scale));
  // the energy balance E(t) - E0 = W(t) (W: the inputs' work less the
  // dampers' dissipation, integrated by each plant), relative to the
  // largest of the peak kinetic energy, |W| and the mechanism's own scale
  // E_m (PlanarLinkage::energy_reference): an integration error in E goes
  // with m g dq, not with T, which is next to nothing in a short run from
  // rest (a passive four-bar's 2 ms failed the check against T alone)
  const double e_scale = std::max({peak_kinetic, peak_work, file.mechanism->energy_reference(), 1e-12});
  for (const auto& [name, value] : {std::pair{"energy_balance_dae", energy_dae}, {"energy_balance_ode", energy_ode}}) {
    r.checks.push_back(check(name, std::string(name == std::string("energy_balance_dae") ? "DAE" : "ODE") +
                                       " energy max |E - E0 - W| / max(T, |W|, E_m)", value / e_scale, 1e3 * o.rtol));
  }
  auto done = [](const std::string& status) { return status == "complete" || status == "not_run"; };
  const bool complete = done(r.dae_status) && done(r.ode_status);
  // a check of a plant that stopped read only the rows before its stop; one
  // of a plant that did not run is not checked
  const bool dae_stopped = r.dae_status != "complete", ode_stopped = r.ode_status != "complete";
  const bool dae_run = r.dae_status != "not_run", ode_run = r.ode_status != "not_run";
  for (MechanismCheck& c : r.checks) {
    const bool ode_check = c.name == "energy_balance_ode";
    const bool both = c.name == "max_model_disagreement_q";
    const bool run = both ? (dae_run && ode_run) : ode_check ? ode_run : dae_run;
    const bool stopped = both ? (dae_stopped || ode_stopped) : ode_check ? ode_stopped : dae_stopped;
    if (!run) {
      c.status = "not_checked";
      c.note = std::string("the ") + (!dae_run ? "DAE" : "ODE") + " plant did not run";
    } else if (stopped) {
      c.note = "on the rows before the stop";
    }
  }
  r.dae_metrics = dae_fold.result();
  r.ode_metrics = ode_fold.result();
  judge_requirements(o, &r);
  const bool failed = std::any_of(r.checks.begin(), r.checks.end(), [](const MechanismCheck& c) { return c.status == "fail"; });
  r.verdict = failed ? "fail" : complete ? "pass" : "aborted";
  return r;
}

}  // namespace fivebar::validation
