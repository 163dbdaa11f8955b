#pragma once
/// The 4-DOF model (1) of the two open serial arms, before closure:
///
///     D'(q') ddq' + C'(q', dq') dq' + g'(q') = u'
///
/// with q' = (q1, q2, q3, q4) as in docs/model.md. Arm A is links 1 and 3, with
/// coordinates (q1, q3); arm B is links 2 and 4, with (q2, q4). The arms do
/// not interact until the closure constraint joins them, so D', C' and g'
/// couple q1 only with q3 and q2 only with q4.
///
/// For one arm with proximal link p and distal link d, coordinates
/// (theta, alpha) = (absolute proximal angle, distal angle relative to it):
///
///     M11 = m_p l_p^2 + I_p + m_d (a_p^2 + l_d^2 + 2 a_p l_d cos alpha) + I_d
///     M12 = m_d (l_d^2 + a_p l_d cos alpha) + I_d,   M22 = m_d l_d^2 + I_d
///     h   = -m_d a_p l_d sin alpha
///     C   = [[h dalpha, h (dtheta + dalpha)], [-h dtheta, 0]]   (Christoffel form)
///     g   = g0 [(m_p l_p + m_d a_p) cos theta + m_d l_d cos(theta + alpha),
///               m_d l_d cos(theta + alpha)]
///
/// Units: D' [kg m^2], C' [kg m^2/s], C' dq' and g' [N m].

#include "model/parameters.hpp"
#include "model/trig.hpp"
#include "model/types.hpp"

namespace fivebar::model {

/// D'(q') in R^{4x4}, symmetric positive definite serial inertia matrix [kg m^2]
Mat4 calc_serial_mass_matrix(const Parameters& p, const Vec4& q_full);

/// C'(q', dq') in R^{4x4}, Coriolis/centrifugal matrix in Christoffel form, so
/// that dD'/dt - 2 C' is skew-symmetric [kg m^2/s]
Mat4 calc_serial_coriolis_matrix(const Parameters& p, const Vec4& q_full, const Vec4& dq_full);

/// C'(q', dq') dq' in R^4, Coriolis/centrifugal torques [N m]
Vec4 calc_serial_coriolis_torque(const Parameters& p, const Vec4& q_full, const Vec4& dq_full);

/// g'(q') in R^4, gravity torques, the gradient of the potential energy [N m]
Vec4 calc_serial_gravity(const Parameters& p, const Vec4& q_full);

/// The same three terms from precomputed trigonometry (the allocation-free
/// fast path the integrators use): D', C' dq' and g' at q' with JointTrig t.
Mat4 calc_serial_mass_matrix(const Parameters& p, const JointTrig& t);
Vec4 calc_serial_coriolis_torque(const Parameters& p, const JointTrig& t, const Vec4& dq_full);
Vec4 calc_serial_gravity(const Parameters& p, const JointTrig& t);

/// d/dq' [D'(q') a + C'(q', v) v + g'(q')] in R^{4x4} at fixed a and v: the
/// position Jacobian of the serial dynamics, used by the DAE's analytic
/// Jacobian. a [rad/s^2], v [rad/s]; result [N m/rad].
Mat4 calc_serial_dynamics_jacobian_q(const Parameters& p, const JointTrig& t, const Vec4& v, const Vec4& a);

/// d/dv [C'(q', v) v] in R^{4x4}, the velocity Jacobian of the Coriolis torque [N m s/rad]
Mat4 calc_serial_coriolis_jacobian_v(const Parameters& p, const JointTrig& t, const Vec4& v);

/// T = 1/2 dq'^T D'(q') dq', kinetic energy of the four links [J]
double calc_kinetic_energy(const Parameters& p, const Vec4& q_full, const Vec4& dq_full);

/// V = g0 * sum_i m_i y_com,i, potential energy relative to the base line y = 0 [J]
double calc_potential_energy(const Parameters& p, const Vec4& q_full);

/// T + V [J]
double calc_total_energy(const Parameters& p, const Vec4& q_full, const Vec4& dq_full);

/// The same three from t = calc_joint_trig(q_full), for a caller that needs
/// the trig for other terms too (the same numbers, bit for bit)
double calc_kinetic_energy(const Parameters& p, const JointTrig& t, const Vec4& dq_full);
double calc_potential_energy(const Parameters& p, const JointTrig& t);
double calc_total_energy(const Parameters& p, const JointTrig& t, const Vec4& dq_full);

}  // namespace fivebar::model
