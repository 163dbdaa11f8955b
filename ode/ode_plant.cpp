#include "ode/ode_plant.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <utility>

#include "model/errors.hpp"
#include "model/serial_dynamics.hpp"
#include "ode/stepper_choice.hpp"

namespace fivebar::ode {
namespace {

/// A step shorter than this, relative to max(1, |t|), makes no progress.
constexpr double kStalledStep = 1e-12;

DenseStepperKind kind_of(Stepper s) {
  return s == Stepper::dopri5 ? DenseStepperKind::dopri5 : DenseStepperKind::rosenbrock4;
}

}  // namespace

OdePlant::OdePlant(const model::Parameters& p, const OdeOptions& options, std::unique_ptr<controller::Controller> c)
    : controller_(std::move(c)),
      options_(options),
      system_(p, *(controller_ ? controller_ : throw std::invalid_argument("OdePlant: no controller")), kRhsSingularityThreshold,
              options.jacobian),
      x_(static_cast<std::size_t>(system_.layout().size)),
      scratch_(x_.size()),
      requested_stepper_(options.stepper) {
  options_.validate();
}

OdePlant::~OdePlant() = default;

void OdePlant::reset(const Vec2& q, const Vec2& dq, double t0) {
  if (!q.allFinite() || !dq.allFinite() || !std::isfinite(t0)) {
    throw std::invalid_argument("OdePlant::reset: q, dq and t0 must be finite");
  }
  system_.initial_state(q, dq, x_.data());
  system_.forget_last_rhs();
  if (requested_stepper_ == Stepper::automatic) {
    const StepperChoice c = choose_stepper({fastest_pole(system_, t0, x_.data())});
    options_.stepper = c.stepper;
    stepper_choice_ = "auto: at the start, " + c.reason;
    window_steps_ = 0;
    switch_pending_ = false;
  }
  stepper_ = DenseStepper::make(kind_of(options_.stepper), options_.atol, options_.rtol, system_.layout().size, &system_);
  stepper_->initialize(x_.data(), t0, options_.initial_dt);
  system_.reset_counters();
  t_ = t0;
  initialised_ = true;
  stopped_ = PlantStatus::ok;
  stop_cause_ = plant::StopCause::none;
  stop_reason_.clear();
  steps_ = 0;
  wall_time_s_ = 0.0;
  peaks_ = {};
  add_peak(x_.data());
}

PlantStatus OdePlant::advance_to(double t, bool stop_exactly) {
  if (!initialised_) throw std::logic_error("OdePlant::advance_to before reset");
  if (stopped_ != PlantStatus::ok) return stopped_;
  if (!(t >= t_)) throw std::invalid_argument("OdePlant::advance_to: t must not be before time()");
  const double threshold = system_.parameters().singularity_threshold;
  const auto start = std::chrono::steady_clock::now();
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(); };
  auto fail = [&](const std::string& flag, const std::string& why) {
    wall_time_s_ += elapsed();
    const double* last = stepper_->current_state();
    std::ostringstream os;
    os << "ODE plant (" << to_string(options_.stepper) << ", rtol " << options_.rtol << ") failed at t = "
       << stepper_->current_time() << " s on the way to " << t << " s: " << flag << " (" << why << ")";
    throw SolverError(os.str(), flag, stepper_->current_time(), std::vector<double>(last, last + x_.size()));
  };

  std::vector<double>& x = scratch_;
  long steps_here = 0;
  int retries = 0;
  // Stops singular at the last accepted step (kSingularBand), else fails.
  auto stop_or_fail = [&](const std::string& flag, const std::string& why) {
    const double margin = system_.singularity_margin(stepper_->current_state());
    if (margin >= plant::kSingularBand * threshold) fail(flag, why);
    std::ostringstream os;
    os << flag << " at t = " << stepper_->current_time() << " s with singularity margin " << margin << " (threshold "
       << threshold << "): the run reached the singular band; " << why;
    stop_reason_ = os.str();
    std::copy(stepper_->current_state(), stepper_->current_state() + x_.size(), x_.begin());
    t_ = stepper_->current_time();
    stopped_ = PlantStatus::singular;
    wall_time_s_ += elapsed();
    return PlantStatus::singular;
  };
  while (stepper_->current_time() < t) {
    if (switch_pending_) switch_to_rosenbrock4();  // between steps: no dense output is still needed
    if (++steps_here > options_.max_steps) fail("ODE_TOO_MANY_STEPS", "more than OdeOptions::max_steps steps");
    const double t_before = stepper_->current_time();
    std::string failure;
    try {
      stepper_->do_step();
    } catch (const model::AssemblyError& e) {
      failure = e.what();  // a trial stage left the workspace: only next to the singularity
    } catch (const model::SingularityError& e) {
      failure = e.what();
    } catch (const plant::NonFiniteError& e) {
      stop_reason_ = e.what();
      stopped_ = PlantStatus::diverged;
      wall_time_s_ += elapsed();
      return stopped_;
    } catch (const controller::ControllerError&) {
      wall_time_s_ += elapsed();
      throw;  // the controller's own failure: not a step to retry
    } catch (const std::runtime_error& e) {  // odeint's step_adjustment_error after repeated rejections
      return stop_or_fail("ODE_STEP_ADJUSTMENT", e.what());
    }
    if (!failure.empty()) {
      // odeint cannot reject a step whose evaluation throws: emulate the
      // rejection by restarting from the last accepted state with a step ten
      // times smaller, a bounded number of times.
      if (++retries > 10) return stop_or_fail("ODE_LEFT_WORKSPACE", failure);
      std::copy(stepper_->current_state(), stepper_->current_state() + x_.size(), x.begin());
      stepper_->initialize(x.data(), t_before, 0.1 * stepper_->current_time_step());
      continue;
    }
    // a success at a collapsed step (at the threshold, where the controller's
    // own model refuses the stages beyond) does not end the failure streak
    if (stepper_->current_time() - t_before > kStalledStep * std::max(1.0, std::abs(t_before))) retries = 0;
    ++steps_;
    if (const int bad = plant::first_nonfinite(stepper_->current_state(), system_.layout().size); bad >= 0) {
      // the last output row given is the last finite one (x_ is untouched)
      stop_reason_ = "the state component " + component_name(bad) + " became non-finite in the step from t = " +
                     std::to_string(t_before) + " s";
      stopped_ = PlantStatus::diverged;
      wall_time_s_ += elapsed();
      return stopped_;
    }
    if (watch_) {
      if (const plant::StopCause c = watch_->check(steps_); c != plant::StopCause::none) {
        stop_cause_ = c;
        stop_reason_ = plant::describe_stop(c, stepper_->current_time(), watch_->max_steps());
        std::copy(stepper_->current_state(), stepper_->current_state() + x_.size(), x_.begin());
        t_ = stepper_->current_time();
        stopped_ = PlantStatus::stopped;
        wall_time_s_ += elapsed();
        return stopped_;
      }
    }
    if (system_.singularity_margin(stepper_->current_state()) >= threshold) {
      add_peak(stepper_->current_state());
      if (requested_stepper_ == Stepper::automatic && options_.stepper == Stepper::dopri5) watch_stiffness();
      continue;
    }
    // The margin crossed the threshold inside [t_before, t_after]: bisect on
    // the dense output (its error is the step's local error).
    double lo = t_before, hi = stepper_->current_time();
    for (int i = 0; i < 60 && hi - lo > 1e-14 * std::max(1.0, std::abs(hi)); ++i) {
      const double mid = 0.5 * (lo + hi);
      stepper_->calc_state(mid, x.data());
      (system_.singularity_margin(x.data()) >= threshold ? lo : hi) = mid;
    }
    if (hi > t) break;  // the crossing lies beyond t: deliver t, stop next time
    stepper_->calc_state(hi, x_.data());
    t_ = hi;
    stopped_ = PlantStatus::singular;
    stop_reason_ = "singularity margin fell to the threshold";
    wall_time_s_ += elapsed();
    return PlantStatus::singular;
  }
  stepper_->calc_state(t, x_.data());
  t_ = t;
  if (stop_exactly && stepper_->current_time() > t) stepper_->initialize(x_.data(), t, stepper_->current_time_step());
  wall_time_s_ += elapsed();
  return PlantStatus::ok;
}

void OdePlant::watch_stiffness() {
  if (++window_steps_ < kStiffnessWindow) return;
  const double now = stepper_->current_time();
  const double step = stepper_->current_time_step();  // the step dopri5 proposes next
  window_steps_ = 0;
  double pole = 0.0;
  try {
    pole = fastest_pole(system_, now, stepper_->current_state());
  } catch (const model::AssemblyError&) {
    return;  // at the edge of the workspace the controller cannot be linearised: look again next window
  } catch (const model::SingularityError&) {
    return;
  }
  if (pole <= kExplicitPoleLimit || step * pole < kStabilityLimitedStep) return;
  switch_pending_ = true;
  std::ostringstream os;
  os.precision(3);
  os << "; switched to rosenbrock4 at t = " << now << " s (pole " << pole << " 1/s, dopri5's step " << step
     << " s, h |pole| = " << step * pole << ": limited by stability, not accuracy)";
  stepper_choice_ += os.str();
}

void OdePlant::switch_to_rosenbrock4() {
  switch_pending_ = false;
  options_.stepper = Stepper::rosenbrock4;
  std::vector<double>& x = scratch_;
  std::copy(stepper_->current_state(), stepper_->current_state() + x_.size(), x.begin());
  const double now = stepper_->current_time(), dt = stepper_->current_time_step();
  system_.forget_last_rhs();
  stepper_ = DenseStepper::make(kind_of(options_.stepper), options_.atol, options_.rtol, system_.layout().size, &system_);
  stepper_->initialize(x.data(), now, dt);
}

void OdePlant::restart() {
  if (!initialised_) throw std::logic_error("OdePlant::restart before reset");
  system_.forget_last_rhs();
  stepper_->initialize(x_.data(), t_, std::min(options_.initial_dt, std::max(stepper_->current_time_step(), 1e-12)));
}

OdeSample OdePlant::sample() const {
  const Layout& l = system_.layout();
  // the reduced terms once: the chain for the row, D and g for the torque
  model::ReducedTerms terms;
  system_.reduced_terms(x_.data(), &terms);
  const model::ChainState& chain = terms.chain;
  OdeSample s;
  s.t = t_;
  s.q = chain.q_full;
  s.dq = chain.dq_full;
  s.u = system_.torque(t_, x_.data(), terms);
  s.energy = model::calc_total_energy(system_.parameters(), chain.q_full, chain.dq_full);
  s.work = x_[static_cast<std::size_t>(l.work)];
  s.margin = chain.margin;
  s.controller_state.assign(x_.begin() + l.xi, x_.begin() + l.xi + l.n_xi);
  return s;
}

std::string OdePlant::component_name(int i) const {
  const Layout& l = system_.layout();
  if (i >= l.q && i < l.q + 2) return plant::numbered_name("q", i - l.q + 1);
  if (i >= l.dq && i < l.dq + 2) return plant::numbered_name("dq", i - l.dq + 1);
  if (i >= l.xi && i < l.xi + l.n_xi) return plant::numbered_name("xi", i - l.xi + 1);
  return "work";
}

void OdePlant::add_peak(const double* x) {
  const Layout& l = system_.layout();
  peaks_.add(std::hypot(x[l.dq], x[l.dq + 1]));
}

SolverStats OdePlant::stats() const {
  SolverStats s;
  s.steps = steps_;
  s.rhs_evals = system_.rhs_evals();
  s.jacobian_evals = system_.jacobian_evals();
  s.wall_time_s = wall_time_s_;
  return s;
}

}  // namespace fivebar::ode
