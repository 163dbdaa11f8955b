#pragma once
/// What the DAE and the ODE plant have in common, so that the validation
/// runner treats both alike: how an advance ended, the solver counters, and
/// the error a solver failure raises. (dae/ and ode/ never include each
/// other; both include this.)

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace fivebar::plant {

/// How a call to advance_to ended.
enum class Status {
  ok,        ///< the requested time was reached
  singular,  ///< the singularity margin fell to the threshold; the plant stopped there
};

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
