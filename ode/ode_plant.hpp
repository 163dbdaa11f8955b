#pragma once
/// The ODE plant: the reduced closed loop of OdeSystem integrated by a
/// Boost.Odeint dense-output stepper (rosenbrock4 or dopri5).
///
/// Same interface as the DAE plant (docs/architecture.md): reset(q, dq),
/// advance_to(t), sample(), stats(). The odeint types stay in the .cpp.

#include <memory>
#include <string>
#include <vector>

#include "controller/controller.hpp"
#include "controller/sampled.hpp"
#include "model/parameters.hpp"
#include "model/types.hpp"
#include "ode/dense_stepper.hpp"
#include "ode/options.hpp"
#include "ode/system.hpp"
#include "plant/driver.hpp"
#include "plant/plant.hpp"
#include "plant/row.hpp"

namespace fivebar::ode {

using plant::SolverError;
using plant::SolverStats;
using PlantStatus = plant::Status;

/// The odeint stepper is the plant's plant::Stepper; the event logic is
/// plant::Driver's.
class OdePlant final : private plant::Stepper, public plant::DrivenPlant {
 public:
  /// Owns its controller instance. Validates p and options.
  OdePlant(const model::Parameters& p, const OdeOptions& options, std::unique_ptr<controller::Controller> c);
  ~OdePlant();
  OdePlant(const OdePlant&) = delete;
  OdePlant& operator=(const OdePlant&) = delete;

  /// Starts at t0 from q [rad], dq [rad/s]. Throws AssemblyError or
  /// SingularityError for an impossible start.
  void reset(const Vec2& q, const Vec2& dq, double t0 = 0.0);

  /// Integrates to t (>= time()), the output by dense-output interpolation.
  /// With stop_exactly the stepper restarts at t (for an input that jumps
  /// there). Returns singular, at the crossing time found by bisection on the
  /// dense output, when the margin falls to the threshold at the end of a
  /// step, or at the last accepted step when stepping fails inside the
  /// singular band (plant::kSingularBand); the plant then refuses to advance.
  /// A step whose evaluation leaves the workspace is retried from the last
  /// accepted state with a 10x smaller step, up to 10 times in a row
  /// without progress. Returns diverged when a step makes the state NaN or
  /// infinite (time() stays at the last output time), stopped at the step
  /// just taken when the watch says so; after a stop the plant refuses to
  /// advance. Throws SolverError on a failure outside the singular band
  /// (more than max_steps steps in one call is one; inside the band it is a
  /// singular stop, plant::Driver).
  PlantStatus advance_to(double t, bool stop_exactly = false);

  /// Restarts the stepper at the current state after an input jump.
  void restart();

  /// The controller instance this plant owns. A SampledController is
  /// sampled by the plant itself, at t0 + k Ts (the driver's discrete
  /// update: the plant stops exactly there, samples and restarts), and at
  /// reset().
  controller::Controller& controller() { return *controller_; }

  /// The current state as one output row.
  plant::Row sample() const;
  /// Why the plant stopped (empty while it runs).
  /// The run's watch, consulted after every accepted step (null: none).
  void set_watch(const plant::RunWatch* watch) { driver_.set_watch(watch); }
  /// Integration counters so far (rejected steps are not counted by odeint:
  /// error_test_failures stays 0).
  SolverStats stats() const;
  /// Peaks over the accepted steps since reset (plant::StepPeaks).
  const OdeSystem& system() const { return system_; }
  /// The options in force: with stepper automatic, the stepper running now
  /// (chosen at reset() from the start's linearisation, possibly switched
  /// to rosenbrock4 since; ode/stepper_choice.hpp).
  const OdeOptions& options() const { return options_; }
  /// How an automatic stepper was chosen, and when it switched ("auto: at
  /// the start, fastest linearised pole ... : dopri5; switched to
  /// rosenbrock4 at t = ..."); empty for a stepper given by name.
  const std::string& stepper_choice() const { return stepper_choice_; }

 private:
  // plant::Stepper
  int size() const override { return system_.layout().size; }
  double stepper_time() const override { return stepper_->current_time(); }
  const double* stepper_state() const override { return stepper_->current_state(); }
  /// One accepted odeint step (it steps past t_goal; the driver restarts at
  /// an exact stop). A step whose evaluation leaves the workspace is retried
  /// from the last accepted state with a 10x smaller step, up to 10 times in
  /// a row without progress.
  void step(double t_goal, bool stop) override;
  void interpolate(double t, double* x) override { stepper_->calc_state(t, x); }
  void restart(double t, const double* x) override { stepper_->initialize(x, t, stepper_->current_time_step()); }
  double margin(const double* x) const override { return system_.singularity_margin(x); }
  double speed(const double* x) const override;
  /// "q1", "dq2", "xi3", "work": the name of state component i
  std::string component_name(int i) const override;
  std::string describe() const override;
  void accepted() override;

  std::unique_ptr<controller::Controller> controller_;
  OdeOptions options_;
  OdeSystem system_;
  std::unique_ptr<DenseStepper> stepper_;
  std::vector<double> scratch_;  ///< a state, sized once
  /// as given; options_.stepper holds the one in force after reset()
  ode::Stepper requested_stepper_;
  // the automatic stepper's stiffness watch while it runs dopri5: every
  // kStiffnessWindow accepted steps, the fastest pole at the current state
  // against the step dopri5 proposes
  int window_steps_ = 0;
  bool switch_pending_ = false;
  std::string stepper_choice_;
  /// counts a dopri5 step; at the window's end, asks for a switch when
  /// the steps are limited by stability (ode/stepper_choice.hpp)
  void watch_stiffness();
  /// replaces dopri5 by rosenbrock4 at the current state and step size
  void switch_to_rosenbrock4();
  bool initialised_ = false;
  /// the controller when it is a SampledController (else null)
  controller::SampledController* sampler_ = nullptr;
  /// the sample at t (from the output state there) and the restart with its torque
  void sample_input(double t);
  int retries_ = 0;  ///< failed evaluations in a row (step())
};

}  // namespace fivebar::ode
