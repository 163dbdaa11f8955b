#pragma once
/// Gain design of the paper's compensator (Section III and Remark 1): the
/// observer error matrix A of (29), the Lyapunov matrix P, an estimate of the
/// bound k_phi of (24), c1 and the threshold L* of the gain L.

#include <optional>

#include <Eigen/Core>

#include "controller/output_feedback.hpp"
#include "model/parameters.hpp"
#include "model/types.hpp"

namespace fivebar::controller {

/// The actuated-angle box over which k_phi is estimated, and how densely.
struct WorkspaceBox {
  /// lower corner (q1, q2) [rad]; default (80, 90) deg: 10 deg around the
  /// paper's straight path from q^i = (90, 100) to q^f = (150, 160) deg
  Vec2 q_min = Vec2(80.0, 90.0) * (3.14159265358979323846 / 180.0);
  /// upper corner [rad]; default (160, 170) deg
  Vec2 q_max = Vec2(160.0, 170.0) * (3.14159265358979323846 / 180.0);
  /// grid points per axis (>= 2)
  int grid = 41;
  /// velocity directions on the unit circle per grid point (>= 4)
  int directions = 72;
  /// Throws std::invalid_argument naming the field.
  void validate() const;
};

/// Everything `fivebar gains` reports.
struct GainDesign {
  OutputFeedbackGains gains;        ///< the gains in force (c1 from the velocity bound if one was given)
  Mat4 a_matrix = Mat4::Zero();     ///< A of (29), kron([[-a, 1], [-b, 0]], I2)
  Eigen::Vector4cd eigenvalues;     ///< eigenvalues of A
  bool hurwitz = false;             ///< all eigenvalues in the open left half-plane
  Mat4 p_matrix = Mat4::Zero();     ///< P with A^T P + P A = -I
  double lyapunov_residual = 0.0;   ///< max |A^T P + P A + I|
  bool p_positive_definite = false; ///< smallest eigenvalue of P > 0
  double p_norm = 0.0;              ///< ||P||, spectral norm
  double k_phi = 0.0;               ///< estimate of max ||D^{-1} C(q, dq) dq|| / ||dq||^2 over the box [1/rad]
  int k_phi_samples = 0;            ///< (q, direction) pairs evaluated
  int k_phi_skipped = 0;            ///< grid points outside the workspace or in the singular band
  std::optional<double> velocity_bound;  ///< k_v of Assumption 1 when c1 was derived from it [rad/s]
  double d1 = 0.0;                  ///< 2 + a^2/4
  double d2 = 0.0;                  ///< (b + a d1)^2 + d1 + 1/4
  double l_star = 0.0;              ///< L* = max{c1 d1^2, 3 c1 / 2}
  bool l_exceeds_l_star = false;    ///< L > L*
  WorkspaceBox box;                 ///< where k_phi was estimated
};

/// A of (29) for observer coefficients a, b.
Mat4 calc_observer_error_matrix(double a, double b);

/// P solving A^T P + P A = -I, by the Kronecker (vectorised) linear system.
/// Throws std::invalid_argument if A is not Hurwitz (no positive P exists).
Mat4 solve_lyapunov(const Mat4& a);

/// Estimate of k_phi: the largest ||D^{-1} C(q, e) e|| over the box grid and
/// unit directions e (C dq is quadratic in dq, so this is the ratio of (24)).
/// Reports samples and skipped grid points.
double estimate_k_phi(const model::Parameters& p, const WorkspaceBox& box, int* samples, int* skipped);

/// The design's steps that do not depend on the robot, from its k_phi: A,
/// its eigenvalues, P, ||P||, d1, d2, L* and, with velocity_bound, c1 =
/// 6 ||P|| k_v k_phi (Remark 1) in place of gains.c1. The sampling fields
/// (box, k_phi_samples, k_phi_skipped) are left to the caller.
GainDesign design_with_k_phi(const OutputFeedbackGains& gains, double k_phi, std::optional<double> velocity_bound);

/// The whole design. With velocity_bound, c1 = 6 ||P|| k_v k_phi (Remark 1)
/// replaces gains.c1.
GainDesign design_gains(const model::Parameters& p, const OutputFeedbackGains& gains, const WorkspaceBox& box = {},
                        std::optional<double> velocity_bound = std::nullopt);

/// V2 of the proof, 3 e^T P e + 1/2 |z1hat|^2 + 1/(2 L^2) |xi2|^2 with
/// e = (z1 - z1hat, (z2 - z2hat) / L) and xi2 = z2hat + L d1 z1hat.
double calc_lyapunov_v2(const OutputFeedbackGains& gains, const Mat4& p_matrix, const Vec2& z1, const Vec2& z2,
                        const Vec2& z1hat, const Vec2& z2hat);

}  // namespace fivebar::controller
