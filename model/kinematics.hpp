#pragma once
/// Kinematics of the closed chain: the maps (6) q' = sigma(q) and
/// (7) dq' = rho(q) dq from the actuated angles q = (q1, q2) to all four
/// joint angles, the end-effector position, and the singularity margin.
///
/// Assembly mode (docs/model.md): the end effector P lies to the left of the
/// directed line E1 -> E2, i.e. z((E2 - E1) x (P - E1)) > 0. The relative
/// angles q3 and q4 are returned wrapped to [-pi, pi].

#include "model/parameters.hpp"
#include "model/trig.hpp"
#include "model/types.hpp"

namespace fivebar::model {

/// Why a configuration could not be assembled.
enum class AssemblyStatus {
  ok,         ///< the loop closes
  too_far,    ///< |E1 - E2| > a3 + a4: the distal links cannot reach each other
  too_close,  ///< |E1 - E2| < |a3 - a4| (or the elbows coincide): no unique closure
};

/// Result of try_assemble: never NaN; q_full and the effector are zero unless ok.
struct Assembly {
  /// whether the loop closes, and if not, why
  AssemblyStatus status = AssemblyStatus::ok;
  /// q' = sigma(q) in R^4 [rad]; zero unless status == ok
  Vec4 q_full = Vec4::Zero();
  /// P, the end effector in the world frame [m]; zero unless status == ok
  Vec2 p_world_effector = Vec2::Zero();
  /// |E1 - E2|, distance between the elbows [m]
  double elbow_distance = 0.0;
  /// cos/sin of the joint angles of q_full, taken from the geometry (no
  /// further trigonometric calls); identity angles unless status == ok
  JointTrig trig;
};

/// Whether a chain state needs the passive angles q3, q4 themselves, or
/// only their sines and cosines (all the dynamics read). The angles cost two
/// atan2 calls, about a tenth of a right-hand side of the reduced model.
enum class PassiveAngles { computed, skipped };

/// sigma(q) of (6) in closed form, without throwing (for callers inside
/// integrator callbacks). q = (q1, q2) [rad].
Assembly try_assemble(const Parameters& p, const Vec2& q, PassiveAngles angles = PassiveAngles::computed) noexcept;

/// q' = sigma(q) in R^4 [rad]. Throws AssemblyError naming the elbow distance
/// and the limit it violates when the loop cannot close.
Vec4 calc_sigma(const Parameters& p, const Vec2& q);

/// Which serial arm to follow to the end effector.
enum class Arm { a, b };

/// P in the world frame [m], reached along arm A (links 1, 3) or arm B
/// (links 2, 4); equal on the constraint manifold.
Vec2 calc_effector_position(const Parameters& p, const Vec4& q_full, Arm arm = Arm::a);

/// |sin(q1 + q3 - q2 - q4)| in [0, 1]: the singularity margin [-]. It is
/// det(d phi / d(q3, q4)) / (a3 a4) up to sign, zero when links 3 and 4 are
/// collinear (the parallel, type-2, singularity) and one when they are
/// perpendicular.
double calc_singularity_margin(const Parameters& p, const Vec4& q_full);

/// The same margin from precomputed trigonometry: abs(s13 c24 - c13 s24).
double calc_singularity_margin(const JointTrig& t);

/// Throws SingularityError when calc_singularity_margin < p.singularity_threshold.
void check_singularity(const Parameters& p, const Vec4& q_full);

/// rho(q') of (19) in R^{4x2}: dq' = rho dq. Its top rows are the identity and
/// Phi_q rho = 0. Throws SingularityError near the singularity.
Mat42 calc_rho(const Parameters& p, const Vec4& q_full);

/// rho-dot of (20) in R^{4x2} [1/s], the time derivative of rho along the
/// motion with actuated velocity dq [rad/s]. Throws SingularityError near the
/// singularity.
Mat42 calc_rho_dot(const Parameters& p, const Vec4& q_full, const Vec2& dq);

/// The kinematic state of the closed chain at one (q, dq): computed once,
/// read by the reduced model and the plants (the Data of a Model/Data pair).
struct ChainState {
  /// q' = sigma(q) [rad]
  Vec4 q_full = Vec4::Zero();
  /// cos/sin of the joint angles of q_full
  JointTrig trig;
  /// dq' = rho dq [rad/s]
  Vec4 dq_full = Vec4::Zero();
  /// Phi_q(q') [m/rad]
  Mat24 jacobian = Mat24::Zero();
  /// rho(q') [-]
  Mat42 rho = Mat42::Zero();
  /// rho-dot dq in R^4 [rad/s^2], the acceleration of q' at ddq = 0
  Vec4 rho_dot_dq = Vec4::Zero();
  /// |sin(q1 + q3 - q2 - q4)| [-]
  double margin = 0.0;
};

/// Fills *state from q [rad] and dq [rad/s]. Throws AssemblyError or
/// SingularityError; allocation-free otherwise. With PassiveAngles::skipped,
/// state->q_full holds q1, q2 and NaN for q3, q4 (the trig is complete).
void calc_chain_state(const Parameters& p, const Vec2& q, const Vec2& dq, ChainState* state,
                      PassiveAngles angles = PassiveAngles::computed);

}  // namespace fivebar::model
