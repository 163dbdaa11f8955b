#include "validation/runner.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <sstream>
#include <type_traits>

#include "controller/gain_design.hpp"
#include "controller/output_feedback.hpp"
#include "controller/sampled.hpp"
#include "dae/dae_plant.hpp"
#include "model/constraint.hpp"
#include "model/errors.hpp"
#include "model/self_check.hpp"
#include "model/serial_dynamics.hpp"
#include "ode/ode_plant.hpp"
#include "validation/metrics.hpp"
#include "validation/output_grid.hpp"
#include "validation/replay.hpp"

namespace fivebar::validation {
namespace {

/// One plant's run into its PlantRun: every row goes to `emit` once it is
/// known to be finite; a non-finite one stops the plant as `diverged`
/// instead. (A SampledController is sampled by the plant itself:
/// plant::Driver's discrete update.)
template <typename Plant>
class PlantLoop {
 public:
  PlantLoop(Plant* plant, PlantRun* run, std::function<void(const Row&)> emit, bool stop_at_rows = false)
      : plant_(plant), run_(run), emit_(std::move(emit)), stop_at_rows_(stop_at_rows) {
    sampler_ = dynamic_cast<controller::SampledController*>(&plant_->controller());
  }

  /// Starts at (q0, dq0); false if the start failed (recorded in run).
  bool start(const Vec2& q0, const Vec2& dq0) {
    return guarded([&] {
      plant_->reset(q0, dq0);
      record();
    });
  }

  /// Advances to t and records a row; false once the plant has stopped.
  bool advance_to(double t) {
    if (stopped_) return false;
    return guarded([&] {
      if (step_to(t, stop_at_rows_)) record();
    });
  }

  /// Ends the run here, at the last row written, for a reason found
  /// outside the plant's steps (an interrupt between two output times).
  void stop(const std::string& status, const std::string& reason) {
    if (stopped_) return;
    run_->status = status;
    run_->reason = reason;
    stopped_ = true;
  }

  bool stopped() const { return stopped_; }

  /// The plant's counters, step peaks and (auto) stepper into the run, once
  /// at its end (they were read after every row: a tenth of a row's cost).
  void finish() {
    run_->stats = plant_->stats();
    run_->step_peaks = plant_->step_peaks();
    if constexpr (std::is_same_v<Plant, ode::OdePlant>) {
      if (!plant_->stepper_choice().empty()) {  // auto: the stepper running at the end, and why
        run_->method = ode::to_string(plant_->options().stepper);
        run_->method_choice = plant_->stepper_choice();
      }
    }
  }

 private:
  bool step_to(double t, bool exactly) {
    const plant::Status status = plant_->advance_to(t, exactly);
    if (status == plant::Status::ok) return true;
    run_->reason = plant_->stop_reason();
    switch (status) {
      case plant::Status::singular: run_->status = "singular"; break;
      case plant::Status::diverged: run_->status = "diverged"; break;
      default: run_->status = plant::to_string(plant_->stop_cause()); break;
    }
    if (status != plant::Status::diverged) record();  // the state where it stopped
    stopped_ = true;
    return false;
  }

  void record() {
    Row r = plant_->sample();
    if (sampler_) r.xi = sampler_->inner_state();
    if (const std::string field = plant::nonfinite_field(r); !field.empty()) {
      run_->status = "diverged";
      run_->reason = field + " is not finite at t = " + std::to_string(r.t) + " s" +
                     (run_->row_count == 0 ? " (the start: a value of the scenario is too large for double arithmetic)" : "");
      stopped_ = true;
      return;
    }
    run_->t_reached = r.t;
    run_->last_q = r.q;
    ++run_->row_count;
    emit_(r);
  }

  template <typename F>
  bool guarded(F&& f) {
    try {
      f();
    } catch (const plant::SolverError& e) {
      run_->status = "solver_failure";
      run_->reason = e.what();
      run_->flag = e.flag_name();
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
    return !stopped_;
  }

  Plant* plant_;
  PlantRun* run_;
  std::function<void(const Row&)> emit_;
  bool stop_at_rows_;
  controller::SampledController* sampler_ = nullptr;  ///< for the rows' xi: the inner controller's state
  bool stopped_ = false;
};

}  // namespace

std::vector<std::string> controller_state_names(const controller::Controller& c) {
  const auto* sampled = dynamic_cast<const controller::SampledController*>(&c);
  const controller::Controller& inner = sampled ? sampled->inner() : c;
  std::vector<std::string> names;
  for (int i = 0; i < inner.state_size(); ++i) names.push_back(inner.state_name(i));
  return names;
}

namespace {

/// The probe velocity of the model self-check [rad/s]: any velocity of
/// order one exercises the velocity terms; the start's own may be zero.
const Vec2 kSelfCheckProbe(1.0, -0.5);

/// The DAE's two routes at its start: (v'dot, lambda) solved from the KKT
/// system put into the residual F. Its force rows must vanish; returns
/// their largest value relative to the largest force in them [-].
double dae_start_residual(const dae::DaeSystem& sys, const Scenario& s) {
  const dae::Layout& l = sys.layout();
  const auto n = static_cast<std::size_t>(l.size);
  std::vector<double> y(n), yp(n), res(n);
  sys.consistent_initial_values(0.0, s.q0, s.dq0, y.data(), yp.data());
  sys.residual(0.0, y.data(), yp.data(), res.data());
  const Eigen::Map<const Vec4> q(y.data() + l.q), v(y.data() + l.v), vd(yp.data() + l.v), r_v(res.data() + l.v);
  const Eigen::Map<const Vec2> lambda(y.data() + l.lambda);
  const model::Parameters& p = sys.parameters();
  const double scale = std::max({(model::calc_serial_mass_matrix(p, q) * vd).cwiseAbs().maxCoeff(),
                                 model::calc_serial_gravity(p, q).cwiseAbs().maxCoeff(),
                                 model::calc_serial_coriolis_torque(p, q, v).cwiseAbs().maxCoeff(),
                                 (model::calc_constraint_jacobian(p, q).transpose() * lambda).cwiseAbs().maxCoeff(),
                                 sys.torque(0.0, y.data()).cwiseAbs().maxCoeff(), 1e-300});
  return r_v.cwiseAbs().maxCoeff() / scale;
}

/// The model self-check (at the start and the target) and the DAE's start residual into *m; left empty
/// where the start cannot be evaluated (the plants then say why).
void start_checks(const Scenario& s, const dae::DaePlant* dae_plant, Metrics* m) {
  // at the start and at the target: one configuration can hide a term (at
  // q1 = 90 deg every cos q1 term of g' vanishes)
  for (const Vec2& q : {s.q0, s.target}) {
    try {
      const model::SelfCheck c = model::calc_self_check(s.robot, q, kSelfCheckProbe);
      if (std::isfinite(c.worst().mismatch) && (!m->model_self_check || c.worst().mismatch > *m->model_self_check)) {
        m->model_self_check = c.worst().mismatch;
        m->model_self_check_term = c.worst().name;
      }
    } catch (const std::exception&) {
    }
  }
  if (!dae_plant) return;
  try {
    // a start too large for double arithmetic gives no number: the plants stop it as diverged
    if (const double r = dae_start_residual(dae_plant->system(), s); std::isfinite(r)) m->dae_start_residual = r;
  } catch (const std::exception&) {
  }
}

}  // namespace

void preflight(const Scenario& s) {
  std::unique_ptr<controller::Controller> c;
  try {
    c = make_controller(s);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(s.source + ": controller: " + e.what());
  }
  auto check = [&](const char* plant, auto& p) {
    try {
      p.reset(s.q0, s.dq0);
    } catch (const std::exception& e) {
      throw ScenarioError(s.source + ": initial: the " + plant + " plant cannot start: " + e.what());
    }
    const Row r = p.sample();
    if (const std::string field = plant::nonfinite_field(r); !field.empty()) {
      throw ScenarioError(s.source + ": the " + plant + " plant's " + field +
                          " is not finite at the start: a value of the scenario (a gain, a velocity) is too large for "
                          "double arithmetic");
    }
  };
  dae::DaePlant dae_plant(s.robot, s.dae, c->clone());
  check("DAE", dae_plant);
  ode::OdePlant ode_plant(s.robot, s.ode, c->clone());
  check("ODE", ode_plant);
}

namespace {
Result run_with(const Scenario& s, const controller::Controller& prototype, const RunOptions& options);
}  // namespace

Result run_scenario(const Scenario& s, const RunOptions& options) { return run_with(s, *make_controller(s), options); }

Result run_scenario(const Scenario& s, const controller::Controller& prototype, const RunOptions& options) {
  // the scenario's controller section does not apply: the result names the
  // user's controller, and the paper's premises are not judged on it
  Scenario own = s;
  own.controller = ControllerSpec{};
  own.controller.type = "user";
  own.controller.name = prototype.name();
  for (const auto& [key, value] : prototype.parameters()) own.controller.params[key] = value;
  return run_with(own, prototype, options);
}

namespace {

Result run_with(const Scenario& s, const controller::Controller& prototype, const RunOptions& options) {
  const Plants plants = options.plants;
  const Progress& progress = options.progress;
  Result r;
  r.scenario = s;
  r.state_names = controller_state_names(prototype);
  r.dae.plant = "dae";
  r.dae.method = dae::to_string(s.dae.formulation);
  r.ode.plant = "ode";
  r.ode.method = ode::to_string(s.ode.stepper);
  const plant::RunWatch watch(s.max_steps, options.timeout_s, options.interrupt);
  MetricsFold fold(s, plants);
  // the latest row of each plant, paired while both have given the same number
  Row last_dae, last_ode;
  auto emit = [&](PlantRun* run, Row* last, void (MetricsFold::*add)(const Row&)) {
    return [&, run, last, add](const Row& row) {
      (fold.*add)(row);
      if (options.on_row) options.on_row(*run, row);
      if (options.keep_rows) run->rows.push_back(row);
      *last = row;
    };
  };
  std::optional<dae::DaePlant> dae_plant;
  std::optional<ode::OdePlant> ode_plant;
  std::optional<PlantLoop<dae::DaePlant>> dae_loop;
  std::optional<PlantLoop<ode::OdePlant>> ode_loop;
  bool running = true;
  if (plants != Plants::ode_only) {
    dae_plant.emplace(s.robot, s.dae, prototype.clone());
    dae_plant->set_watch(&watch);
    dae_loop.emplace(&*dae_plant, &r.dae, emit(&r.dae, &last_dae, &MetricsFold::add_dae));
    running = dae_loop->start(s.q0, s.dq0) && running;
  } else {
    r.dae.status = "not_run";
  }
  if (plants != Plants::dae_only) {
    ode_plant.emplace(options.ode_robot.value_or(s.robot), s.ode, prototype.clone());
    ode_plant->set_watch(&watch);
    ode_loop.emplace(&*ode_plant, &r.ode, emit(&r.ode, &last_ode, &MetricsFold::add_ode));
    running = ode_loop->start(s.q0, s.dq0) && running;
  } else {
    r.ode.status = "not_run";
  }
  // The replay: a second ODE plant driven open loop by the DAE's torques,
  // one DAE row behind, stopped at every DAE row (the input has a kink there).
  const bool with_replay = plants == Plants::both && options.replay;
  std::vector<std::pair<double, Vec2>> history;  // the last two DAE rows' (t, u)
  PlantRun replay_run;
  replay_run.plant = "replay";
  std::optional<ode::OdePlant> replay_plant;
  std::optional<PlantLoop<ode::OdePlant>> replay_loop;
  Row last_replay;
  long replay_rows = 0;
  auto pair_rows = [&] {
    // the models are compared on the shared output grid only: a plant that
    // stops between output times gives a last row at its own time
    if (plants == Plants::both && r.dae.row_count == r.ode.row_count && r.dae.row_count > 0 &&
        std::abs(last_dae.t - last_ode.t) <= 1e-12 * std::max(1.0, std::abs(last_dae.t))) {
      fold.add_pair(last_dae, last_ode);
    }
    if (!with_replay || r.dae.row_count == 0 || r.dae.row_count == replay_rows) return;
    history.emplace_back(last_dae.t, last_dae.u);
    if (history.size() > 2) history.erase(history.begin());
    const auto keep = [&](const Row& row) {
      last_replay = row;
      ++replay_rows;
    };
    if (!replay_plant) {
      // The replay is an open-loop motion that amplifies integration error:
      // with `auto` it runs rosenbrock4, whose error there is the smaller
      // (sampled-1khz at rtol 1e-8: 4.2e-5 rad against dopri5's 1.0e-3)
      ode::OdeOptions replay_ode = s.ode;
      if (replay_ode.stepper == ode::Stepper::automatic) replay_ode.stepper = ode::Stepper::rosenbrock4;
      replay_plant.emplace(options.ode_robot.value_or(s.robot), replay_ode,
                           std::make_unique<TorqueReplay>(&history, s.controller.period.has_value()));
      replay_plant->set_watch(&watch);
      replay_loop.emplace(&*replay_plant, &replay_run, keep, true);
      replay_loop->start(s.q0, s.dq0);
    } else if (!replay_loop->stopped()) {
      replay_loop->advance_to(last_dae.t);
    }
    if (replay_rows == r.dae.row_count) fold.add_replay(last_dae, last_replay);
  };
  pair_rows();
  const auto steps = static_cast<long>(std::ceil(s.t_end / s.output_dt - 1e-9));
  for (long k = 1; k <= steps && running; ++k) {
    const double t = std::min(output_time(k, s.output_dt), s.t_end);
    // lockstep: the comparison ends where either plant stops
    if (dae_loop) running = dae_loop->advance_to(t) && running;
    if (ode_loop) running = ode_loop->advance_to(t) && running;
    pair_rows();
    if (progress) progress(t, s.t_end);
    // an interrupt or a timeout also between steps (a plant may take none),
    // and for the partner of a plant the watch stopped inside a step: the
    // cause is the run's, not the partner's (stop() keeps a stopped loop's)
    if (const plant::StopCause c = watch.check_now(); c != plant::StopCause::none && k < steps) {
      const std::string why = plant::describe_stop(c, t, s.max_steps);
      if (dae_loop) dae_loop->stop(plant::to_string(c), why);
      if (ode_loop) ode_loop->stop(plant::to_string(c), why);
      running = false;
    }
  }
  if (dae_loop) dae_loop->finish();
  if (ode_loop) ode_loop->finish();
  if (replay_loop) replay_loop->finish();
  // lockstep: a plant still running where the other stopped did not complete
  for (auto [run, other] : {std::pair{&r.dae, &r.ode}, std::pair{&r.ode, &r.dae}}) {
    if (run->status == "complete" && other->status != "complete" && other->status != "not_run") {
      run->status = "partner_stopped";
      run->reason = "the " + other->plant + " plant stopped (" + other->status + ") at t = " + std::to_string(other->t_reached) +
                    " s; the runs go in lockstep";
    }
  }
  auto done = [](const PlantRun& p) { return p.status == "complete" || p.status == "not_run"; };
  r.complete = done(r.dae) && done(r.ode);
  r.metrics = fold.finish(r.dae, r.ode, r.complete);
  // the start checks read the model and the DAE system only, not the run's state
  start_checks(s, dae_plant ? &*dae_plant : nullptr, &r.metrics);
  if (with_replay && replay_plant) r.metrics.replay_status = replay_run.status;
  if (!with_replay || r.dae.row_count < 2) r.metrics.replay_disagreement_q.reset(), r.metrics.replay_status.clear();
  judge(&r, plants);
  return r;
}

}  // namespace

}  // namespace fivebar::validation
