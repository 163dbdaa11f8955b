#pragma once
/// The derivatives of a controller's outputs with respect to its inputs,
/// which both plants' Jacobians need:
///
///   z = (q1, q2, dq1, dq2, xi),  du/dz (2 x (4 + n)),  dxi'/dz (n x (4 + n)),
///
/// and, for a controller that is not time_invariant(), du/dt and dxi'/dt.
/// From the controller's own Controller::jacobian() when it gives one (the
/// paper's compensator does); otherwise forward differences of the controller alone (a few torque and
/// derivative calls, no model evaluation of the plant's), step
/// sqrt(eps) max(1, |z_j|): relative error ~1e-8, well inside what the
/// Newton iterations of IDA and the linear solves of rosenbrock4 need. The
/// dq columns are zero, without evaluation, for a controller that does not
/// read velocities. Sized once; allocation-free afterwards.

#include <span>
#include <vector>

#include <Eigen/Core>

#include "controller/controller.hpp"

namespace fivebar::controller {

class Sensitivities {
 public:
  /// For a controller with n = state_size() states. With
  /// use_controller_jacobian false, always by differences (the DAE plant:
  /// IDA's Newton iteration needs only an approximate matrix, and its
  /// measured drift and energy margins, docs/validation.md, are those of
  /// the differences).
  explicit Sensitivities(int controller_states, bool use_controller_jacobian = true);

  /// Evaluates u, xi' and their z-derivatives at (t, xi, y); returns u.
  Vec2 evaluate(const Controller& c, double t, std::span<const double> xi, const Measurement& y);
  /// du/dt and dxi'/dt at (t, xi, y), by a forward difference in t, into
  /// du_dt() and df_dt(); call after evaluate() at the same point.
  void evaluate_time(const Controller& c, double t, std::span<const double> xi, const Measurement& y);

  /// Number of inputs, 4 + n.
  int inputs() const { return static_cast<int>(du_dz_.cols()); }
  const Eigen::MatrixXd& du_dz() const { return du_dz_; }
  const Eigen::MatrixXd& df_dz() const { return df_dz_; }
  const Vec2& du_dt() const { return du_dt_; }
  const std::vector<double>& df_dt() const { return df_dt_; }

 private:
  bool use_controller_jacobian_;
  std::vector<double> xi_, f0_, f1_, df_dt_;
  Vec2 u0_ = Vec2::Zero(), du_dt_ = Vec2::Zero();
  Eigen::MatrixXd du_dz_, df_dz_;
};

}  // namespace fivebar::controller
