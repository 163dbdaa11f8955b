#pragma once
/// The DAE plant: the closed loop of DaeSystem integrated by SUNDIALS IDA
/// with a dense direct linear solver and the analytic Jacobian.
///
/// Interface shared with the ODE plant (docs/architecture.md): reset(q, dq) from the
/// independent coordinates, advance_to(t), sample(), stats().

#include <exception>
#include <memory>
#include <string>
#include <vector>

#include "controller/controller.hpp"
#include "controller/sampled.hpp"
#include "dae/options.hpp"
#include "dae/sundials.hpp"
#include "dae/system.hpp"
#include "model/parameters.hpp"
#include "model/types.hpp"
#include "plant/driver.hpp"
#include "plant/plant.hpp"
#include "plant/row.hpp"

namespace fivebar::dae {

using plant::SolverError;
using plant::SolverStats;
using PlantStatus = plant::Status;

/// index3's automatic first step is this many round-off floors
/// (DaeSystem::index3_step_floor): at the floor itself Newton's multiplier
/// corrections are at their tolerance. Measured on the paper's start
/// (docs/dae.md): 10 lets every L <= 36 run; 1 failed from L = 36, 1000 at
/// L = 36 as well.
inline constexpr double kIndex3StartLift = 10.0;
/// index3 refuses a start whose accurate first step is below this fraction
/// of the floor: measured on the paper's start, 0.16 (L = 36) ran and 0.11
/// (L = 42) and below failed at t = 0.
inline constexpr double kIndex3RefuseRatio = 0.15;

/// IDA is the plant's plant::Stepper (one IDA_ONE_STEP call per step, IDA's
/// interpolant as the dense output); the event logic is plant::Driver's.
class DaePlant final : private plant::Stepper, public plant::DrivenPlant {
 public:
  /// Owns its controller instance. Validates p and options.
  DaePlant(const model::Parameters& p, const DaeOptions& options, std::unique_ptr<controller::Controller> c);
  ~DaePlant();
  DaePlant(const DaePlant&) = delete;
  DaePlant& operator=(const DaePlant&) = delete;

  /// Starts at t0 from actuated angles q [rad] and velocities dq [rad/s],
  /// with consistent initial values (docs/dae.md). Throws AssemblyError or
  /// SingularityError for an impossible start.
  void reset(const Vec2& q, const Vec2& dq, double t0 = 0.0);

  /// Integrates to t (> time()). With stop_exactly, IDA does not step past t
  /// (for an input that changes there). Returns singular, at the time of the
  /// crossing, when the singularity margin falls to the threshold, or at the
  /// last good step when IDA fails inside the singular band (plant::kSingularBand);
  /// diverged when a step makes the state NaN or infinite (time() stays at
  /// the last output time; sample() is then not meaningful); stopped, at the step just taken, when the watch says so.
  /// After any of these the plant refuses to advance (returns the same
  /// status again). Throws SolverError when IDA fails elsewhere.
  PlantStatus advance_to(double t, bool stop_exactly = false);

  /// Restarts IDA at the current state after an input jump (a sampled
  /// controller's new held torque): lambda and y' are made consistent again
  /// for the torque in force, q', v', xi and W are kept.
  void restart();

  /// The controller instance this plant owns. A SampledController is
  /// sampled by the plant itself, at t0 + k Ts (the driver's discrete
  /// update: the plant stops exactly there, samples and restarts), and at
  /// reset().
  controller::Controller& controller() { return *controller_; }

  /// The current state as one output row.
  plant::Row sample() const;
  /// Integration counters so far.
  SolverStats stats() const;
  const DaeSystem& system() const { return system_; }
  const DaeOptions& options() const { return options_; }

  /// The run's watch, consulted after every accepted step (null: none).
  /// Borrowed: it must outlive the plant's use of it.
  void set_watch(const plant::RunWatch* watch) { driver_.set_watch(watch); }
  /// Last message IDA's error handler produced (empty if none).
  const std::string& last_solver_message() const { return last_message_; }

 private:
  friend struct IdaCallbacks;
  // plant::Stepper
  int size() const override { return system_.layout().size; }
  double stepper_time() const override { return ida_t_; }
  const double* stepper_state() const override { return N_VGetArrayPointer(ws_.y.get()); }
  void step(double t_goal, bool stop) override;
  void interpolate(double t, double* x) override;
  void restart(double t, const double* x) override;
  double margin(const double* x) const override { return system_.singularity_margin(x); }
  double speed(const double* x) const override;
  /// "q3", "dq1", "lambda2", "xi4", "work": the name of state component i
  std::string component_name(int i) const override;
  std::string describe() const override;

  /// The automatic first step (DaeOptions::initial_step = 0), from y and y' at IDA's time.
  double estimate_initial_step() const;
  /// IDA's counters of the integration since the last IDAInit / IDAReInit.
  SolverStats ida_counters() const;
  /// The first step of an integration from IDA's time: DaeOptions::initial_step or
  /// the automatic one. For index3 the automatic step is lifted to
  /// kIndex3StartLift times the round-off floor (DaeSystem::
  /// index3_step_floor), and with `refuse` a start whose accurate first step
  /// is below kIndex3RefuseRatio times the floor throws std::invalid_argument
  /// with the numbers (docs/dae.md).
  double first_step(bool refuse) const;

  std::unique_ptr<controller::Controller> controller_;
  DaeOptions options_;
  DaeSystem system_;
  IdaWorkspace ws_;
  VectorPtr dense_;  ///< IDA's interpolant at a time, before it is copied out
  double ida_t_ = 0.0;  ///< IDA's own time: the end of its last step
  bool initialised_ = false;
  /// the controller when it is a SampledController (else null)
  controller::SampledController* sampler_ = nullptr;
  /// the sample at t (from the output state there) and the restart with its torque
  void sample_input(double t);
  /// IDA's counters of the integrations restart() ended since reset(): IDA
  /// starts its own from zero at every IDAReInit
  SolverStats before_restart_;
  std::exception_ptr callback_error_;
  std::string last_message_;
};

}  // namespace fivebar::dae
