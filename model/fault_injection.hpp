#pragma once
/// Test-only fault injection (tests/faults/, docs/validation.md "Fault
/// injection"). Each Fault is one realistic bug in one route of the code.
/// The sites read `fault::on(Fault::x)`: in the library as built and
/// installed it is the constant false, so every guarded line is dead code
/// the compiler drops (and still type-checks). Only the fault suite
/// compiles its own copy of the libraries with FIVEBAR_FAULT_INJECTION,
/// where the suite switches one fault on at a time.

namespace fivebar::fault {

enum class Fault {
  none,
  // serial model, shared by both plants and the controller's model
  gravity_lever_arm,         ///< g', link 1: m_1 a_1 in place of m_1 l_1 (length for the centre of mass)
  gravity_distal_angle,      ///< g', link 4: cos of the relative angle q4 in place of the absolute q2 + q4
  mass_coupling_factor,      ///< D'(2,2): the coupling term K cos q4 once instead of twice
  coriolis_sign,             ///< C' dq', joint 3: the centrifugal torque's sign flipped
  inertia_about_joint,       ///< D'(1,1): link 1's inertia taken about the joint (I_1 + m_1 l_1^2), then m_1 l_1^2 added again
  // energy, read by the checks only
  potential_com,             ///< V: link 3's centre of mass at its far end (a_3 in place of l_3)
  kinetic_inertia_dropped,   ///< T: link 3's rotational inertia I_3 left out
  // closure
  constraint_relative_angle, ///< phi, y row: sin q3 in place of sin(q1 + q3)
  jacobian_absolute_angle,   ///< Phi_q(2,3): a3 cos q1 in place of a3 cos(q1 + q3)
  bias_term_dropped,         ///< gamma, x row: link 3's centripetal term left out
  // reduced model (the ODE plant and the controller)
  rho_sign,                  ///< rho(4,1) = d dq4 / d dq1 with its sign lost
  rho_dot_sign,              ///< rho-dot dq: the sign of -Phi_d^-1 gamma lost
  reduced_gravity_top_rows,  ///< g = rho^T g' over the actuated rows only (the passive joints' gravity dropped)
  // plants
  dae_multiplier_rows,       ///< DAE residual: Phi_q^T lambda applied to the actuated joints only
  dae_work_integrand,        ///< DAE work rate: u2 dq1 in place of u2 dq2
  dae_jacobian_mass,         ///< DAE Newton matrix: the cj D' block 20 % off (Newton's matrix only, not the residual)
  ode_torque_swapped,        ///< ODE plant: u1 and u2 swapped on the way in
  // controller
  observer_innovation_sign,  ///< compensator: the observer's innovation q - qd - z1hat with its sign flipped
  observer_printed_line,     ///< compensator: the printed second line of (31)
  // metrics
  drift_metric_one_component,  ///< the drift metric reads |phi_1| in place of |phi|
};

#ifdef FIVEBAR_FAULT_INJECTION
/// The fault switched on (none by default); the suite sets it.
inline Fault& active() {
  static Fault f = Fault::none;
  return f;
}
inline bool on(Fault f) { return active() == f; }
#else
constexpr bool on(Fault /*f*/) { return false; }
#endif

}  // namespace fivebar::fault
