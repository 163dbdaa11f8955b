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
  return s == ode::Stepper::dopri5 ? DenseStepperKind::dopri5 : DenseStepperKind::rosenbrock4;
}

}  // namespace

OdePlant::OdePlant(const model::Parameters& p, const OdeOptions& options, std::unique_ptr<controller::Controller> c)
    : plant::DrivenPlant(*this, {p.singularity_threshold, options.max_steps, "ODE_TOO_MANY_STEPS"}),
      controller_(std::move(c)),
      options_(options),
      system_(p, *(controller_ ? controller_ : throw std::invalid_argument("OdePlant: no controller")), kRhsSingularityThreshold,
              options.jacobian),
      scratch_(static_cast<std::size_t>(system_.layout().size)),
      requested_stepper_(options.stepper) {
  options_.validate();
  sampler_ = dynamic_cast<controller::SampledController*>(controller_.get());
  if (sampler_) driver_.set_discrete_update(sampler_->options().period, [this](double t) { sample_input(t); });
}

void OdePlant::sample_input(double t) {
  const Layout& l = system_.layout();
  const double* x = driver_.state().data();
  controller::Measurement m;
  m.q = Eigen::Map<const Vec2>(x + l.q);
  m.dq = Eigen::Map<const Vec2>(x + l.dq);
  sampler_->sample(t, m);
  restart();
}

OdePlant::~OdePlant() = default;

void OdePlant::reset(const Vec2& q, const Vec2& dq, double t0) {
  if (!q.allFinite() || !dq.allFinite() || !std::isfinite(t0)) {
    throw std::invalid_argument("OdePlant::reset: q, dq and t0 must be finite");
  }
  system_.initial_state(q, dq, scratch_.data());
  system_.forget_last_rhs();
  if (requested_stepper_ == ode::Stepper::automatic) {
    const StepperChoice c = choose_stepper({fastest_pole(system_, t0, scratch_.data())});
    options_.stepper = c.stepper;
    stepper_choice_ = "auto: at the start, " + c.reason;
    window_steps_ = 0;
    switch_pending_ = false;
  }
  stepper_ = DenseStepper::make(kind_of(options_.stepper), options_.atol, options_.rtol, system_.layout().size, &system_);
  stepper_->initialize(scratch_.data(), t0, options_.initial_dt);
  system_.reset_counters();
  initialised_ = true;
  retries_ = 0;
  driver_.reset(t0);
  if (sampler_) sample_input(t0);
}

PlantStatus OdePlant::advance_to(double t, bool stop_exactly) {
  if (!initialised_) throw std::logic_error("OdePlant::advance_to before reset");
  return driver_.advance_to(t, stop_exactly);
}

void OdePlant::step(double /*t_goal*/, bool /*stop*/) {
  while (true) {
    if (switch_pending_) switch_to_rosenbrock4();  // between steps: no dense output is still needed
    const double t_before = stepper_->current_time();
    std::string failure;
    try {
      stepper_->do_step();
    } catch (const model::AssemblyError& e) {
      failure = e.what();  // a trial stage left the workspace: only next to the singularity
    } catch (const model::SingularityError& e) {
      failure = e.what();
    } catch (const plant::NonFiniteError&) {
      throw;  // the driver stops the plant as diverged
    } catch (const controller::ControllerError&) {
      throw;  // the controller's own failure: not a step to retry
    } catch (const std::runtime_error& e) {  // odeint's step_adjustment_error after repeated rejections
      throw plant::StepFailure("ODE_STEP_ADJUSTMENT", std::string(" (") + e.what() + ")", std::string("; ") + e.what());
    }
    if (failure.empty()) {
      // a success at a collapsed step (at the threshold, where the
      // controller's own model refuses the stages beyond) does not end the
      // failure streak
      if (stepper_->current_time() - t_before > kStalledStep * std::max(1.0, std::abs(t_before))) retries_ = 0;
      return;
    }
    // odeint cannot reject a step whose evaluation throws: emulate the
    // rejection by restarting from the last accepted state with a step ten
    // times smaller, a bounded number of times.
    if (++retries_ > 10) throw plant::StepFailure("ODE_LEFT_WORKSPACE", " (" + failure + ")", "; " + failure);
    std::copy(stepper_->current_state(), stepper_->current_state() + scratch_.size(), scratch_.begin());
    stepper_->initialize(scratch_.data(), t_before, 0.1 * stepper_->current_time_step());
  }
}

void OdePlant::accepted() {
  if (requested_stepper_ == ode::Stepper::automatic && options_.stepper == ode::Stepper::dopri5) watch_stiffness();
}

std::string OdePlant::describe() const {
  std::ostringstream os;
  os << "ODE plant (" << to_string(options_.stepper) << ", rtol " << options_.rtol << ")";
  return os.str();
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
  options_.stepper = ode::Stepper::rosenbrock4;
  std::vector<double>& x = scratch_;
  std::copy(stepper_->current_state(), stepper_->current_state() + scratch_.size(), x.begin());
  const double now = stepper_->current_time(), dt = stepper_->current_time_step();
  system_.forget_last_rhs();
  stepper_ = DenseStepper::make(kind_of(options_.stepper), options_.atol, options_.rtol, system_.layout().size, &system_);
  stepper_->initialize(x.data(), now, dt);
}

void OdePlant::restart() {
  if (!initialised_) throw std::logic_error("OdePlant::restart before reset");
  system_.forget_last_rhs();
  stepper_->initialize(driver_.state().data(), driver_.time(),
                       std::min(options_.initial_dt, std::max(stepper_->current_time_step(), 1e-12)));
  driver_.restarted();
}

plant::Row OdePlant::sample() const {
  if (!initialised_) throw std::logic_error("OdePlant::sample before reset");
  const Layout& l = system_.layout();
  // the reduced terms once: the chain for the row, D and g for the torque
  const double* x = driver_.state().data();
  const double t = driver_.time();
  model::ReducedTerms terms;
  system_.reduced_terms(x, &terms);
  const model::ChainState& chain = terms.chain;
  plant::Row s;
  s.t = t;
  s.q = chain.q_full;
  s.dq = chain.dq_full;
  s.u = system_.torque(t, x, terms);
  // calc_total_energy's sum, its terms kept apart
  const model::JointTrig trig = model::calc_joint_trig(chain.q_full);
  s.kinetic = model::calc_kinetic_energy(system_.parameters(), trig, chain.dq_full);
  s.energy = s.kinetic + model::calc_potential_energy(system_.parameters(), trig);
  s.work = x[l.work];
  s.margin = chain.margin;
  s.xi.assign(x + l.xi, x + l.xi + l.n_xi);
  return s;
}

std::string OdePlant::component_name(int i) const {
  const Layout& l = system_.layout();
  if (i >= l.q && i < l.q + 2) return plant::numbered_name("q", i - l.q + 1);
  if (i >= l.dq && i < l.dq + 2) return plant::numbered_name("dq", i - l.dq + 1);
  if (i >= l.xi && i < l.xi + l.n_xi) return plant::numbered_name("xi", i - l.xi + 1);
  return "work";
}

double OdePlant::speed(const double* x) const {
  const Layout& l = system_.layout();
  return std::hypot(x[l.dq], x[l.dq + 1]);
}

SolverStats OdePlant::stats() const {
  SolverStats s;
  s.steps = driver_.steps();
  s.rhs_evals = system_.rhs_evals();
  s.jacobian_evals = system_.jacobian_evals();
  s.wall_time_s = driver_.wall_time_s();
  return s;
}

}  // namespace fivebar::ode
