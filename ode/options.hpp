#pragma once
/// Options of the ODE plant: stepper, tolerances, limits.

#include <string>

namespace fivebar::ode {

/// Which Boost.Odeint stepper integrates the reduced model (docs/ode.md).
enum class Stepper {
  automatic,    ///< chosen per run from the linearised loop's fastest pole (ode/stepper_choice.hpp)
  rosenbrock4,  ///< 4th-order L-stable Rosenbrock with dense output: for stiff loops (high-gain controllers)
  dopri5,       ///< Dormand-Prince 5(4) with dense output: explicit, for non-stiff runs
};

/// How rosenbrock4's df/dx is computed (docs/ode.md).
enum class Jacobian {
  analytic,           ///< closed form of the model; the controller's part from its jacobian(), else by differences of the controller alone (default)
  finite_difference,  ///< forward differences of the whole right-hand side, one evaluation per state
};

/// "analytic", "finite_difference".
std::string to_string(Jacobian j);
/// Inverse of to_string; std::invalid_argument listing the valid names otherwise.
Jacobian parse_jacobian(const std::string& name);

/// "auto", "rosenbrock4", "dopri5".
std::string to_string(Stepper s);
/// Inverse of to_string; std::invalid_argument listing the valid names otherwise.
Stepper parse_stepper(const std::string& name);

struct OdeOptions {
  /// rosenbrock4 for a plant built in code: the paper's L = 800 loop is
  /// stiff, and on non-stiff runs it costs at most a few times dopri5
  /// (docs/benchmarks.md). `automatic` picks dopri5 on smooth loops, where
  /// it is the cheaper, and rosenbrock4 on stiff ones (docs/ode.md, "Which
  /// stepper"); it is a scenario's default (validation::Scenario::ode).
  Stepper stepper = Stepper::rosenbrock4;
  /// rosenbrock4's Jacobian; dopri5 needs none
  Jacobian jacobian = Jacobian::analytic;
  /// relative tolerance of odeint's error checker [-]; same default as the DAE plant
  double rtol = 1e-8;
  /// absolute tolerance [rad, rad/s, J, controller units]; same default as the DAE plant
  double atol = 1e-10;
  /// first trial step [s]; the controller adapts it at once
  double initial_dt = 1e-4;
  /// most steps (accepted or rejected) in one advance_to(); beyond it the run
  /// ends with a SolverError "ODE_TOO_MANY_STEPS" and the time, instead of
  /// an endless loop when the step size collapses
  long max_steps = 100000;

  /// Throws std::invalid_argument naming the field ("OdeOptions::rtol = 0: must be in (0, 1)").
  void validate() const;
};

}  // namespace fivebar::ode
