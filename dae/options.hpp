#pragma once
/// Options of the DAE plant: formulation, tolerances, limits.

#include <string>

namespace fivebar::dae {

/// How the closure constraint enters the DAE (docs/dae.md).
enum class Formulation {
  ggl,     ///< stabilised index 2 (Gear-Gupta-Leimkuhler): phi = 0 and Phi_q v = 0, multipliers lambda, mu
  index1,  ///< acceleration level: Phi_q dv + gamma = 0 (+ optional Baumgarte terms), multiplier lambda
  index3,  ///< position level: phi = 0 only, multiplier lambda
};

/// "ggl", "index1", "index3".
std::string to_string(Formulation f);
/// Inverse of to_string; std::invalid_argument listing the valid names otherwise.
Formulation parse_formulation(const std::string& name);

/// IDA's own Newton convergence coefficient (its default for IDASetNonlinConvCoef).
inline constexpr double kIdaNewtonCoefficient = 0.33;

/// The Newton coefficient the plant uses when DaeOptions::newton_coefficient
/// is 0: for ggl 1e-11 / rtol within [0.02, 0.33], for index1 and index3
/// IDA's 0.33. Measured, not derived: ggl takes 1.3x to 1.7x fewer steps
/// at rtol 1e-8 with it, errors no larger (likely less of Newton's
/// remainder in BDF's error estimate); index1 and index3 gained nothing on
/// average. The product with rtol is kept at 1e-11 or above: at rtol 1e-12
/// a coefficient of 0.2 fails on the paper's L = 800 start, 0.33 does not
/// (docs/dae.md).
double newton_coefficient_for(Formulation f, double rtol);

struct DaeOptions {
  /// Constraint formulation; ggl by default, the one that keeps both phi and
  /// Phi_q dq' on the manifold without tuning (docs/dae.md).
  Formulation formulation = Formulation::ggl;
  /// IDA relative tolerance [-]. 1e-8 keeps the trajectory error ~1e-7 rad,
  /// below the default model-agreement check of the validation runner.
  double rtol = 1e-8;
  /// IDA absolute tolerance, all differential components [rad, rad/s, J, controller units].
  /// 1e-10 is below rtol times the smallest non-zero state scale (~0.01 rad).
  double atol = 1e-10;
  /// Absolute tolerance, in IDA's Newton convergence test, of the components
  /// outside the local error test: lambda and mu (and v' in index3). Their
  /// Newton corrections carry round-off amplified like 1/h (index 2) or
  /// 1/h^2 (index 3); with a differential-size atol Newton fails at the first
  /// step (measured: ggl fails at rtol 1e-12 with 1, at 1e-10 with 1e-3).
  /// 1e3 leaves their convergence to that of q' and v'. See docs/dae.md.
  double algebraic_atol = 1e3;
  /// Baumgarte damping alpha [1/s] of index1: Phi_q dv + gamma + 2 alpha dphi + beta^2 phi = 0.
  /// 0 (off) by default, so the drift of the plain index-1 form stays visible.
  double baumgarte_alpha = 0.0;
  /// Baumgarte stiffness beta [1/s] of index1; 0 (off) by default.
  double baumgarte_beta = 0.0;
  /// Largest number of IDA steps in one advance_to(); a step-size collapse
  /// ends as a SolverError at that count instead of running on. 1e5 is two
  /// orders above what a second of the stiffest shipped scenario needs.
  long max_steps = 100000;
  /// First step size [s]; 0 (default) estimates it at reset from the
  /// second derivative of the consistent start: h0 = 0.5 min_i
  /// sqrt(2 (rtol |y_i| + atol) / |y_i''|) over the differential components,
  /// with y'' from a second KKT solve a short time ahead, clamped to
  /// [1e-14, 1e-3] s. IDA's own estimate, 0.5 / ||y'||_WRMS, is ~1e-18 s for
  /// the paper's L = 800 loop (initial accelerations ~1e9 rad/s^2), where
  /// Newton cannot converge; a fixed 1e-8 s fails the error test at rtol
  /// 1e-10 (the work W has W'' ~ 1e17 J/s^2 there). docs/dae.md.
  double initial_step = 0.0;
  /// IDA's Newton convergence coefficient (IDASetNonlinConvCoef): an
  /// iterate is accepted when its estimated distance to the solution is
  /// below this fraction of the local error tolerance. 0 (default):
  /// newton_coefficient_for(formulation, rtol), tighter than IDA's own
  /// 0.33 for ggl where double arithmetic allows it (docs/dae.md, "Newton's convergence test").
  double newton_coefficient = 0.0;
  /// Use the analytic Jacobian (true) or IDA's internal difference quotients.
  bool analytic_jacobian = true;
  /// Run IDA on fivebar's vector operations and dense LU (true), compiled
  /// with fivebar's flags, or on SUNDIALS' serial vector and dense solver as
  /// the installed library was built (false). Same algorithm either way;
  /// Debian's SUNDIALS is built without optimisation, which makes the
  /// second 2 to 3 times slower (dae/kernels.hpp, docs/benchmarks.md).
  bool fivebar_kernels = true;

  /// newton_coefficient, or newton_coefficient_for(formulation, rtol) where it is 0.
  double newton_coefficient_in_force() const {
    return newton_coefficient > 0.0 ? newton_coefficient : newton_coefficient_for(formulation, rtol);
  }

  /// Throws std::invalid_argument naming the field ("DaeOptions::rtol = -1: must be > 0").
  void validate() const;
};

}  // namespace fivebar::dae
