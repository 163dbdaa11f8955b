#pragma once
/// The closed-loop DAE F(t, y, y') = 0 of one formulation: the 4-DOF serial
/// model (1), the closure (2) through Lagrange multipliers, the controller's
/// state and the actuator work, in one system for IDA.
///
/// State layout (n = controller state size):
///
///   ggl     y = [ q'(4) | v'(4) | lambda(2) | mu(2) | xi(n) | W ]   index 2
///             q'dot = v' - Phi_q^T mu
///             D'(q') v'dot + C'(q', v') v' + g'(q') = u' + Phi_q^T lambda
///             phi(q') = 0,  Phi_q(q') v' = 0
///   index1  y = [ q'(4) | v'(4) | lambda(2) | xi(n) | W ]           index 1
///             q'dot = v',  same dynamics,
///             Phi_q v'dot + gamma + 2 alpha Phi_q v' + beta^2 phi = 0
///   index3  y = [ q'(4) | v'(4) | lambda(2) | xi(n) | W ]           index 3
///             q'dot = v',  same dynamics,  phi(q') = 0
///
///   all     xi dot = f(t, xi, y_meas),  W dot = u . (v'1, v'2)
///
/// with u' = (u1, u2, 0, 0) and u = torque(t, xi, y_meas), y_meas = (q'1, q'2)
/// and, for a controller that reads velocities, (v'1, v'2).
///
/// lambda and mu are algebraic (IDASetId 0): they have no derivative in F,
/// and for ggl and index3 they are index-2/3 variables whose local error
/// estimate is meaningless, so they are excluded from the error test
/// (IDASetSuppressAlg). In ggl, mu is zero on the exact solution; it is
/// the correction that holds q' on phi = 0 while v' satisfies Phi_q v' = 0.

#include <memory>
#include <span>
#include <vector>

#include <Eigen/Core>

#include "controller/controller.hpp"
#include "controller/sensitivities.hpp"
#include "dae/options.hpp"
#include "model/parameters.hpp"
#include "model/types.hpp"

namespace fivebar::dae {

/// Offsets of each block of y (-1: the block is absent).
struct Layout {
  Layout(Formulation f, int controller_states);
  Formulation formulation;
  int q = 0;       ///< q' (4) [rad]
  int v = 4;       ///< v' (4) [rad/s]
  int lambda = 8;  ///< lambda (2) [N]-like multiplier of phi
  int mu = -1;     ///< mu (2), ggl only
  int xi = 0;      ///< controller state (n)
  int work = 0;    ///< W [J]
  int n_xi = 0;    ///< controller state size
  int size = 0;    ///< total unknowns
};

using ConstVecMap = Eigen::Map<const Eigen::VectorXd>;
using MatMap = Eigen::Map<Eigen::MatrixXd>;

class DaeSystem {
 public:
  /// The controller is borrowed and must outlive the system.
  DaeSystem(const model::Parameters& p, const DaeOptions& options, const controller::Controller& c);

  const Layout& layout() const { return layout_; }
  const model::Parameters& parameters() const { return params_; }
  const controller::Controller& controller() const { return controller_; }

  /// What the controller measures in state y.
  controller::Measurement measure(const double* y) const;
  /// u at (t, y) [N m].
  Vec2 torque(double t, const double* y) const;

  /// F(t, y, yp) into r (all of size layout().size). Allocation-free.
  void residual(double t, const double* y, const double* yp, double* r) const;

  /// dF/dy + cj dF/dyp into jac (size x size, column-major, overwritten).
  /// The plant part is analytic; the controller's part (its torque and
  /// derivative with respect to the measured signals and its own state) is
  /// a forward difference of the controller alone.
  void jacobian(double t, double cj, const double* y, const double* yp, MatMap jac) const;

  /// Consistent (y, yp) at t0 from actuated (q, dq): q' = sigma(q), v' = rho dq,
  /// xi from the controller, and (v'dot, lambda) from the KKT system
  ///   [D' -Phi_q^T; Phi_q 0] [v'dot; lambda] = [u' - C' v' - g'; -gamma].
  /// Throws AssemblyError / SingularityError for an impossible start.
  void consistent_initial_values(double t0, const Vec2& q, const Vec2& dq, double* y, double* yp) const;

  /// Completes a state whose q', v', xi and W are set: lambda (mu = 0) in y
  /// and all of yp from the same KKT system, at the torque in force at t.
  /// Used after an input jump (a new held torque).
  void complete_consistent_values(double t, double* y, double* yp) const;

  /// index3 only: the smallest BDF step whose Newton iteration can converge
  /// at y [s]. In index-3 Newton the multiplier correction is
  ///   dlambda = S^-1 (-r_phi / h^2 + ...),  S = Phi_q D'^-1 Phi_q^T,
  /// so the closure residual's rounding, eps * (a1 + a2 + a3 + a4), reaches
  /// lambda amplified by 1/h^2. The floor is the h at which that equals
  /// lambda's Newton tolerance rtol |lambda| + algebraic_atol:
  ///   h3 = sqrt(||S^-1|| eps (a1 + .. + a4) / tol_lambda)   (docs/dae.md).
  double index3_step_floor(const double* y) const;

  /// Singularity margin |sin(q1 + q3 - q2 - q4)| at y.
  double singularity_margin(const double* y) const;

 private:
  model::Parameters params_;
  DaeOptions options_;
  const controller::Controller& controller_;
  Layout layout_;
  /// the controller's part of the Jacobian, sized once here so that the
  /// Jacobian callback never allocates
  mutable controller::Sensitivities sensitivities_;
};

}  // namespace fivebar::dae
