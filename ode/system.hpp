#pragma once
/// The closed-loop reduced model as a first-order ODE x' = f(t, x):
///
///   x = [ q(2) | dq(2) | xi(n) | W ]
///   q' = dq,  dq' = D(q)^{-1} (u - C(q, dq) dq - g(q))   (5), with q' = sigma(q), dq' = rho dq
///   xi' = controller derivative,  W' = u . dq
///
/// Every evaluation recomputes sigma and rho from q (6)-(7). The Jacobian
/// df/dx is analytic (the model's part in closed form, the controller's from
/// its jacobian() or by differences of the controller alone) or a forward
/// difference of f (OdeOptions::jacobian; docs/ode.md).

#include <span>
#include <vector>

#include "controller/controller.hpp"
#include "controller/sensitivities.hpp"
#include "model/kinematics.hpp"
#include "model/parameters.hpp"
#include "model/reduced_dynamics.hpp"
#include "model/types.hpp"
#include "ode/dense_stepper.hpp"
#include "ode/last_rhs.hpp"
#include "ode/options.hpp"

namespace fivebar::ode {

/// Offsets of each block of x.
struct Layout {
  explicit Layout(int controller_states);
  int q = 0;     ///< q (2) [rad]
  int dq = 2;    ///< dq (2) [rad/s]
  int xi = 4;    ///< controller state (n)
  int work = 4;  ///< W [J]
  int n_xi = 0;  ///< controller state size
  int size = 5;  ///< total
};

/// The singularity threshold the right-hand side evaluates the model with
/// (below any scenario's, which the plant watches at every step).
inline constexpr double kRhsSingularityThreshold = model::kRelaxedSingularityThreshold;

class OdeSystem final : public OdeFunctions {
 public:
  /// The controller is borrowed and must outlive the system. The right-hand
  /// side evaluates the model with `rhs_singularity_threshold` instead of
  /// p.singularity_threshold, so that trial stages just past the guard band
  /// do not throw; the plant watches the real threshold at every step.
  OdeSystem(const model::Parameters& p, const controller::Controller& c, double rhs_singularity_threshold = kRhsSingularityThreshold,
            Jacobian jacobian = Jacobian::analytic);

  const Layout& layout() const { return layout_; }
  const model::Parameters& parameters() const { return params_; }
  const controller::Controller& controller() const { return controller_; }

  /// What the controller measures in state x; with `terms` (the reduced
  /// terms at x, computed with the rhs parameters) attached for a
  /// controller with the same model (controller::Measurement::plant_terms).
  controller::Measurement measure(const double* x, const model::ReducedTerms* terms = nullptr) const;
  /// u at (t, x) [N m].
  Vec2 torque(double t, const double* x) const;
  /// The same with the plant's reduced terms at x (from reduced_terms())
  /// handed to the controller (controller::Measurement::plant_terms).
  Vec2 torque(double t, const double* x, const model::ReducedTerms& terms) const;

  /// f(t, x) into dxdt (size layout().size). Throws AssemblyError /
  /// SingularityError where the chain cannot be evaluated. Allocation-free.
  void rhs(double t, const double* x, double* dxdt) const override;

  /// df/dx (size x size, row-major into jac[i * size + j]) and df/dt, by
  /// the route chosen at construction.
  void jacobian(double t, const double* x, double* jac, double* dfdt) const override;
  /// The analytic route: model::calc_reduced_acceleration_jacobian for the
  /// plant, controller::Sensitivities for the controller.
  void analytic_jacobian(double t, const double* x, double* jac, double* dfdt) const;
  /// The forward-difference route: one rhs per state column (W's column is
  /// zero without evaluation) with step sqrt(eps) max(1, |x_j|), reusing the
  /// stepper's f at (t, x), and one more in t unless time_invariant().
  void difference_jacobian(double t, const double* x, double* jac, double* dfdt) const;

  /// x(0) from actuated (q, dq) [rad, rad/s] and the controller's initial state.
  /// Throws AssemblyError / SingularityError for an impossible start.
  void initial_state(const Vec2& q, const Vec2& dq, double* x) const;

  /// Singularity margin |sin(q1 + q3 - q2 - q4)| at x; 0 if x cannot be assembled.
  double singularity_margin(const double* x) const;

  /// The reduced terms at x, the passive angles included (terms->chain: the
  /// chain's kinematics), with the relaxed threshold of the rhs (a state
  /// stopped exactly at the guard band can still be reported).
  void reduced_terms(const double* x, model::ReducedTerms* terms) const;

  /// Number of rhs evaluations so far (including the Jacobian's).
  long rhs_evals() const { return rhs_evals_; }
  /// Number of Jacobian evaluations so far.
  long jacobian_evals() const { return jacobian_evals_; }
  /// Sets both counters to zero (a new run).
  void reset_counters() const { rhs_evals_ = jacobian_evals_ = 0; }
  /// Drops the remembered last rhs (jacobian() reuses f at the point the
  /// stepper evaluated just before): call when the controller's held input
  /// may have changed at an unchanged (t, x), i.e. at a restart.
  void forget_last_rhs() const { last_rhs_.forget(); }

 private:
  model::Parameters params_;      ///< as given: energy, sampling
  model::Parameters rhs_params_;  ///< the same robot with the relaxed threshold
  const controller::Controller& controller_;
  Layout layout_;
  Jacobian jacobian_kind_;
  mutable controller::Sensitivities sensitivities_;
  mutable Eigen::MatrixXd du_dz_scratch_, dacc_dz_scratch_, dw_dz_scratch_;  ///< analytic Jacobian's, 2 / 2 / 1 x (4 + n)
  mutable long rhs_evals_ = 0;
  mutable long jacobian_evals_ = 0;
  mutable std::vector<double> x_scratch_;
  mutable std::vector<double> f0_scratch_;
  mutable std::vector<double> f1_scratch_;
  mutable LastRhs last_rhs_;
};

}  // namespace fivebar::ode
