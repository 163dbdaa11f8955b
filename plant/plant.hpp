#pragma once
/// What the DAE and the ODE plant have in common, so that the validation
/// runner treats both alike: how an advance ended, the solver counters, and
/// the error a solver failure raises. (dae/ and ode/ never include each
/// other; both include this.)

#include <atomic>
#include <chrono>
#include <optional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace fivebar::plant {

/// How a call to advance_to ended.
enum class Status {
  ok,        ///< the requested time was reached
  singular,  ///< the singularity margin fell to the threshold; the plant stopped there
  diverged,  ///< the state became NaN or infinite; the plant stopped at its last finite step
  stopped,   ///< the RunWatch said stop (interrupt, wall-clock timeout, step budget); stopped at the last step
};

/// Why a RunWatch stops a run.
enum class StopCause { none, interrupted, timeout, step_limit };

/// "interrupted", "timeout", "step_limit" (the run's status words), "none".
inline const char* to_string(StopCause c) {
  switch (c) {
    case StopCause::interrupted: return "interrupted";
    case StopCause::timeout: return "timeout";
    case StopCause::step_limit: return "step_limit";
    case StopCause::none: break;
  }
  return "none";
}

/// What every plant of one run consults after each accepted step: a step
/// budget for the whole run (per plant), a wall-clock deadline and an
/// interrupt flag (set from a signal handler: std::atomic<bool> is lock-free
/// and so async-signal-safe). Costs one relaxed load, one compare and, every
/// 64 steps, one clock read.
class RunWatch {
 public:
  RunWatch() = default;
  /// max_steps: accepted steps each plant may take in the whole run;
  /// timeout_s: wall-clock seconds from construction (none: no limit);
  /// interrupt: a flag that, once true, stops every plant (may be null).
  RunWatch(long max_steps, std::optional<double> timeout_s, const std::atomic<bool>* interrupt)
      : max_steps_(max_steps), interrupt_(interrupt) {
    if (timeout_s) deadline_ = std::chrono::steady_clock::now() + std::chrono::duration_cast<std::chrono::steady_clock::duration>(
                                                                       std::chrono::duration<double>(*timeout_s));
  }

  /// Called after a plant's accepted step, with that plant's steps so far.
  StopCause check(long plant_steps) const {
    if (interrupt_ && interrupt_->load(std::memory_order_relaxed)) return StopCause::interrupted;
    if (plant_steps > max_steps_) return StopCause::step_limit;
    if (deadline_ && (plant_steps % 64 == 0 || expired_) && std::chrono::steady_clock::now() >= *deadline_) {
      expired_ = true;
      return StopCause::timeout;
    }
    return StopCause::none;
  }
  /// The same check outside a step (between output times): any stop but the budget.
  StopCause check_now() const {
    if (interrupt_ && interrupt_->load(std::memory_order_relaxed)) return StopCause::interrupted;
    if (deadline_ && std::chrono::steady_clock::now() >= *deadline_) return StopCause::timeout;
    return StopCause::none;
  }
  long max_steps() const { return max_steps_; }

 private:
  long max_steps_ = 0x7fffffffffffffffL;
  std::optional<std::chrono::steady_clock::time_point> deadline_;
  const std::atomic<bool>* interrupt_ = nullptr;
  mutable bool expired_ = false;
};

/// The sentence for a stop by the watch, e.g. "interrupted at t = 0.25 s
/// (SIGINT or SIGTERM)".
inline std::string describe_stop(StopCause c, double t, long max_steps) {
  std::string s = std::string(to_string(c)) + " at t = " + std::to_string(t) + " s";
  if (c == StopCause::interrupted) s += " (SIGINT or SIGTERM)";
  if (c == StopCause::timeout) s += " (the wall-clock limit --timeout was reached)";
  if (c == StopCause::step_limit) {
    s += " (more than max_steps = " + std::to_string(max_steps) + " accepted steps in the run: a scenario's simulation.max_steps, --max-steps)";
  }
  return s;
}

/// A model or controller evaluation gave NaN or infinity at a finite state
/// (a controller fault, or an overflow of huge values): the plant cannot go
/// on, and stops as Status::diverged with this message.
class NonFiniteError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The message of a NonFiniteError: the torque when it is the culprit, else
/// the equation's index.
inline std::string describe_nonfinite(double t, double u1, double u2, const char* what, int index) {
  const bool torque = !(u1 - u1 == 0.0) || !(u2 - u2 == 0.0);
  std::string s = torque ? "the controller's torque (" + std::to_string(u1) + ", " + std::to_string(u2) + ") N m is not finite"
                         : std::string("the ") + what + " " + std::to_string(index) + " is not finite";
  return s + " at t = " + std::to_string(t) + " s";
}

/// base followed by the number: ("q", 3) gives "q3". (Appending, not
/// operator+ on a literal: GCC 12 at -O3 warns falsely, -Wrestrict, there.)
inline std::string numbered_name(const char* base, int i) {
  std::string s(base);
  s += std::to_string(i);
  return s;
}

/// The first non-finite entry of x[0..n), or -1.
inline int first_nonfinite(const double* x, int n) {
  for (int i = 0; i < n; ++i) {
    if (!(x[i] - x[i] == 0.0)) return i;  // NaN and +-inf give NaN
  }
  return -1;
}

/// A solver failure at a state whose singularity margin is below
/// kSingularBand x Parameters::singularity_threshold is reported as
/// Status::singular, not as a SolverError: next to the parallel singularity
/// the margin falls like the square root of the time left, the passive joint
/// velocities grow like 1/margin, and a step that would cross the threshold
/// can fail before the crossing is seen (docs/dae.md, docs/ode.md).
inline constexpr double kSingularBand = 2.0;

/// Counters of one plant's integration so far.
struct SolverStats {
  long steps = 0;                ///< accepted steps
  long rhs_evals = 0;            ///< residual (DAE) or right-hand-side (ODE) evaluations, Jacobian ones included
  long jacobian_evals = 0;       ///< Jacobian evaluations
  long error_test_failures = 0;  ///< rejected steps
  long nonlinear_failures = 0;   ///< Newton convergence failures (DAE only)
  double wall_time_s = 0.0;      ///< wall time inside the integrator [s]

  /// Adds the counters of another integration (not the wall time).
  void add_counters(const SolverStats& o) {
    steps += o.steps;
    rhs_evals += o.rhs_evals;
    jacobian_evals += o.jacobian_evals;
    error_test_failures += o.error_test_failures;
    nonlinear_failures += o.nonlinear_failures;
  }
};

/// Largest values at the plant's own accepted steps, not only at the output
/// times: a transient shorter than the output step shows here (the paper's
/// L = 800 move peaks inside its first millisecond). Steps whose end lies
/// past a singularity crossing are left out; the last step of a run may end
/// past t_end by less than one step. The velocity only: it is in the state,
/// while the torque would cost a controller evaluation per step (7 % of the
/// PD move's integration time, measured).
struct StepPeaks {
  double velocity = 0.0;  ///< max ||(dq1, dq2)|| [rad/s]

  void add(double v) { velocity = v > velocity ? v : velocity; }
};

/// The integrator could not continue: carries the solver's own name for the
/// failure (IDA's flag name, or the ODE plant's reason), the time of the last
/// good step and the state there.
class SolverError : public std::runtime_error {
 public:
  SolverError(const std::string& what, std::string flag_name, double t, std::vector<double> last_state)
      : std::runtime_error(what), flag_name_(std::move(flag_name)), t_(t), last_state_(std::move(last_state)) {}
  /// e.g. "IDA_CONV_FAIL", "IDA_TOO_MUCH_WORK", "ODE_TOO_MANY_STEPS"
  const std::string& flag_name() const { return flag_name_; }
  /// time of the last successful step [s]
  double time() const { return t_; }
  /// the plant's state vector at that time
  const std::vector<double>& last_state() const { return last_state_; }

 private:
  std::string flag_name_;
  double t_;
  std::vector<double> last_state_;
};

}  // namespace fivebar::plant
