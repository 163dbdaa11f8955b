#pragma once
/// The loop-closure constraint (2): the far ends of links 3 and 4 coincide.
///
///     phi(q') = [ a1 cos q1 + a3 cos(q1+q3) - c - a2 cos q2 - a4 cos(q2+q4) ]
///               [ a1 sin q1 + a3 sin(q1+q3)     - a2 sin q2 - a4 sin(q2+q4) ]
///
/// Phi_q = d phi / d q' is the top two rows of psi_q' in (21), with the
/// psi(2,3) entry corrected to a3 cos(q1+q3) (docs/paper-erratum.md).

#include "model/parameters.hpp"
#include "model/trig.hpp"
#include "model/types.hpp"

namespace fivebar::model {

/// phi(q') in R^2, loop-closure residual: far end of link 3 minus far end of link 4 [m]
Vec2 calc_constraint(const Parameters& p, const Vec4& q_full);

/// Phi_q(q') in R^{2x4}, constraint Jacobian d phi / d q' [m/rad]
Mat24 calc_constraint_jacobian(const Parameters& p, const Vec4& q_full);

/// d/dt Phi_q(q', dq') in R^{2x4}, time derivative of the Jacobian along dq' [m/(rad s)]
Mat24 calc_constraint_jacobian_dot(const Parameters& p, const Vec4& q_full, const Vec4& dq_full);

/// gamma = (d/dt Phi_q) dq' in R^2, the velocity-quadratic part of d^2 phi / dt^2,
/// so that d^2 phi/dt^2 = Phi_q ddq' + gamma [m/s^2]
Vec2 calc_constraint_bias(const Parameters& p, const Vec4& q_full, const Vec4& dq_full);

/// sum_r w_r d^2 phi_r / dq'^2 in R^{4x4}, the constraint Hessian weighted by
/// w (a multiplier): d/dq' (Phi_q^T w) [m w / rad^2]
Mat4 calc_constraint_hessian(const Parameters& p, const JointTrig& t, const Vec2& w);

/// d/dq' (Phi_q(q') v) at fixed v in R^{2x4}; equals (d/dt Phi_q) along v [m/(rad s)]
Mat24 calc_constraint_jacobian_dot(const Parameters& p, const JointTrig& t, const Vec4& v);

/// d gamma / dq' at fixed dq' in R^{2x4} [m/(rad s^2)]
Mat24 calc_constraint_bias_jacobian_q(const Parameters& p, const JointTrig& t, const Vec4& dq_full);

/// The same terms from precomputed trigonometry (the integrators' fast path).
Vec2 calc_constraint(const Parameters& p, const JointTrig& t);
Mat24 calc_constraint_jacobian(const Parameters& p, const JointTrig& t);
Vec2 calc_constraint_bias(const Parameters& p, const JointTrig& t, const Vec4& dq_full);

}  // namespace fivebar::model
