#pragma once
/// The DAE plant: the closed loop of DaeSystem integrated by SUNDIALS IDA
/// with a dense direct linear solver and the analytic Jacobian.
///
/// Interface shared with the ODE plant (DESIGN.md): reset(q, dq) from the
/// independent coordinates, advance_to(t), sample(), stats().

#include <exception>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "controller/controller.hpp"
#include "dae/options.hpp"
#include "dae/sundials.hpp"
#include "dae/system.hpp"
#include "model/parameters.hpp"
#include "model/types.hpp"

namespace fivebar::dae {

/// IDA could not continue (error-test or convergence failures, too many
/// steps, a fatal residual error): carries IDA's flag name, the time reached
/// and the last good state.
class SolverError : public std::runtime_error {
 public:
  SolverError(const std::string& what, std::string flag_name, double t, std::vector<double> last_state)
      : std::runtime_error(what), flag_name_(std::move(flag_name)), t_(t), last_state_(std::move(last_state)) {}
  /// IDAGetReturnFlagName of the failing IDASolve, e.g. "IDA_CONV_FAIL"
  const std::string& flag_name() const { return flag_name_; }
  /// time of the last successful step [s]
  double time() const { return t_; }
  /// y at that time (layout of DaeSystem)
  const std::vector<double>& last_state() const { return last_state_; }

 private:
  std::string flag_name_;
  double t_;
  std::vector<double> last_state_;
};

/// How a call to advance_to ended.
enum class PlantStatus {
  ok,        ///< the requested time was reached
  singular,  ///< the singularity margin fell to the threshold; the plant stopped there
};

/// One output row of the DAE plant.
struct DaeSample {
  double t = 0.0;                ///< time [s]
  Vec4 q = Vec4::Zero();         ///< q' [rad]
  Vec4 dq = Vec4::Zero();        ///< dq' = v' [rad/s]
  Vec2 u = Vec2::Zero();         ///< motor torques [N m]
  Vec2 lambda = Vec2::Zero();    ///< Lagrange multipliers of the closure [N]
  Vec2 phi = Vec2::Zero();       ///< phi(q'), position drift [m]
  Vec2 dphi = Vec2::Zero();      ///< Phi_q dq', velocity drift [m/s]
  double energy = 0.0;           ///< T + V [J]
  double work = 0.0;             ///< W = integral of u . dq dt [J]
  double margin = 0.0;           ///< singularity margin [-]
  std::vector<double> controller_state;  ///< xi
};

/// Counters of one plant's integration so far.
struct SolverStats {
  long steps = 0;                  ///< accepted steps
  long residual_evals = 0;         ///< F evaluations (including difference-quotient Jacobians)
  long jacobian_evals = 0;         ///< Jacobian evaluations
  long error_test_failures = 0;    ///< rejected steps
  long nonlinear_failures = 0;     ///< Newton convergence failures
  double wall_time_s = 0.0;        ///< wall time inside the integrator [s]
};

class DaePlant {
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
  /// crossing, when the singularity margin falls to the threshold; after
  /// that the plant refuses to advance. Throws SolverError when IDA fails.
  PlantStatus advance_to(double t, bool stop_exactly = false);

  /// The current state as one output row.
  DaeSample sample() const;
  /// Integration counters so far.
  SolverStats stats() const;
  /// Current time [s].
  double time() const { return t_; }
  const DaeSystem& system() const { return system_; }
  const DaeOptions& options() const { return options_; }

  /// Last message IDA's error handler produced (empty if none).
  const std::string& last_solver_message() const { return last_message_; }

 private:
  friend struct IdaCallbacks;

  std::unique_ptr<controller::Controller> controller_;
  DaeOptions options_;
  DaeSystem system_;
  IdaWorkspace ws_;
  double t_ = 0.0;
  bool initialised_ = false;
  bool stopped_singular_ = false;
  double wall_time_s_ = 0.0;
  std::exception_ptr callback_error_;
  std::string last_message_;
};

}  // namespace fivebar::dae
