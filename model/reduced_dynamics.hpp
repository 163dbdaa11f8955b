#pragma once
/// The reduced 2-DOF model (5)-(7) in the actuated coordinates q = (q1, q2):
///
///     D(q) ddq + C(q, dq) dq + g(q) = u,   q' = sigma(q),   dq' = rho(q) dq
///
/// with (16)-(18):  D = rho^T D' rho,  C = rho^T C' rho + rho^T D' rho_dot,
/// g = rho^T g'. This is the constrained model with the Lagrange multipliers
/// eliminated: rho spans the null space of Phi_q, so rho^T Phi_q^T lambda = 0.
/// Units: D [kg m^2], C [kg m^2/s], g, u and C dq [N m].

#include "model/kinematics.hpp"
#include "model/parameters.hpp"
#include "model/types.hpp"

namespace fivebar::model {

/// All terms of (5) at one (q, dq), computed together (one sigma, one rho).
struct ReducedTerms {
  /// kinematics of the closed chain at (q, dq)
  ChainState chain;
  /// D(q) in R^{2x2}, reduced inertia [kg m^2]
  Mat2 mass = Mat2::Zero();
  /// C(q, dq) dq in R^2, reduced Coriolis/centrifugal torque [N m]
  Vec2 coriolis_torque = Vec2::Zero();
  /// g(q) in R^2, reduced gravity torque [N m]
  Vec2 gravity = Vec2::Zero();
};

/// Fills *terms at q [rad], dq [rad/s]. Throws AssemblyError or SingularityError.
/// PassiveAngles::skipped leaves q3, q4 of terms->chain.q_full NaN (for
/// right-hand sides, which read only the trig).
void calc_reduced_terms(const Parameters& p, const Vec2& q, const Vec2& dq, ReducedTerms* terms,
                        PassiveAngles angles = PassiveAngles::computed);

/// D(q) = rho^T D' rho of (16) [kg m^2]
Mat2 calc_reduced_mass_matrix(const Parameters& p, const Vec2& q);

/// C(q, dq) of (17), the 2x2 matrix [kg m^2/s]
Mat2 calc_reduced_coriolis_matrix(const Parameters& p, const Vec2& q, const Vec2& dq);

/// g(q) = rho^T g' of (18) [N m]
Vec2 calc_reduced_gravity(const Parameters& p, const Vec2& q);

/// ddq = D^{-1} (u - C dq - g), the reduced acceleration from (5) [rad/s^2]
Vec2 calc_reduced_acceleration(const Parameters& p, const Vec2& q, const Vec2& dq, const Vec2& u);

/// Same, from terms already computed at (q, dq) [rad/s^2]
Vec2 calc_reduced_acceleration(const ReducedTerms& terms, const Vec2& u);

/// The derivatives of the reduced acceleration ddq(q, dq, u) of (5).
struct ReducedAccelerationJacobian {
  /// ddq = D^{-1} (u - C dq - g) [rad/s^2]
  Vec2 acceleration = Vec2::Zero();
  /// d ddq / dq at fixed dq and u [1/s^2]
  Mat2 d_q = Mat2::Zero();
  /// d ddq / d dq at fixed q and u [1/s]
  Mat2 d_dq = Mat2::Zero();
  /// d ddq / du = D^{-1} [1/(kg m^2)]
  Mat2 d_u = Mat2::Zero();
};

/// ddq and its derivatives at (q, dq, u), in closed form. Derived from the
/// constrained model rather than from D, C and g: with q' = sigma(q),
/// v' = rho dq and a = rho ddq + rho_dot dq, the pair (a, lambda) solves
///   D'(q') a + C'(q', v') v' + g'(q') - (u, 0, 0) - Phi_q^T lambda = 0,
///   Phi_q a + gamma(q', v') = 0,
/// whose derivatives the DAE's Jacobian already has; a perturbation
/// (r1, r2) of these residuals moves ddq by -D^{-1} rho^T (r1 + D' s) with
/// s = (0, 0, -Phi_d^{-1} r2), Phi_d the 2x2 block d phi / d(q3, q4) (the
/// null-space form of the KKT solve). A move of q_k moves q' by rho e_k and
/// v' by (d rho / d q_k) dq = (0, 0, -Phi_d^{-1} (d(Phi_q v')/dq') rho e_k).
/// Uses `p` as given (its singularity threshold included). docs/ode.md.
void calc_reduced_acceleration_jacobian(const Parameters& p, const Vec2& q, const Vec2& dq, const Vec2& u,
                                        ReducedAccelerationJacobian* out);
/// The same from the reduced terms at (q, dq) already computed with p (the
/// passive angles may be skipped). At dq = 0 exactly the velocity terms,
/// zero there, are not evaluated (d_dq = 0: C(q, dq) dq is quadratic in dq).
void calc_reduced_acceleration_jacobian(const Parameters& p, const ReducedTerms& terms, const Vec2& u,
                                        ReducedAccelerationJacobian* out);

/// `terms` as calc_reduced_terms gives them at the same q and dq = 0: the
/// velocity parts (dq', rho-dot dq, C dq) set to zero, the rest kept.
ReducedTerms at_rest(const ReducedTerms& terms);

/// Total mechanical energy of the closed chain, T(sigma(q), rho dq) + V(sigma(q)) [J]
double calc_reduced_energy(const Parameters& p, const Vec2& q, const Vec2& dq);

}  // namespace fivebar::model
