#pragma once
/// The model checked against itself by independent routes at one state:
/// every analytic term is compared with what a second derivation gives
/// (docs/validation.md, "Model self-check"). The runner does it at each
/// run's start configuration, so a wrong term stops counting as "both
/// plants agree" before anything is integrated.
///
///     phi(sigma(q))            against 0 (closed-form assembly vs closure)
///     Phi_q                    against central differences of phi
///     gamma                    against d/ds [Phi_q(q' + s v') v']
///     g'                       against the gradient of V
///     1/2 v'^T D' v', T        against the links' kinetic energy summed from
///                              their centres' velocities and spin (an own
///                              derivation of the link geometry, ten probes)
///     C'(q', v') v'            against Lagrange: dD'/dt v' - d/dq' (1/2 v'^T D' v')
///     rho                      against central differences of sigma
///     rho-dot dq               against d/ds [rho(q + s dq) dq]
///     D, g, C dq of (5)        against T and V of the closed chain in q
///
/// Each mismatch is |analytic - independent|_inf relative to the larger of
/// the two (or to a natural scale where one is zero, or to the two parts of
/// Lagrange's difference): 1e-11 to 1e-6 for a correct model (central
/// differences, step 1e-5 shrinking near the singularity band, where the
/// reduced terms' derivatives grow), 0.1 to 10 for the faults of
/// tests/faults/.

#include <array>

#include "model/parameters.hpp"
#include "model/types.hpp"

namespace fivebar::model {

/// The mismatch above which a term counts as wrong: 11 times the largest
/// measured on the correct model over 2000 random admissible states (9.1e-7,
/// next to the singularity band; tests/model/self_check_test.cpp prints it),
/// and 1e4 below the smallest fault of the fault suite.
inline constexpr double kSelfCheckLimit = 1e-5;

struct SelfCheckTerm {
  const char* name = "";
  double mismatch = 0.0;  ///< relative, see above
};

struct SelfCheck {
  std::array<SelfCheckTerm, 12> terms;
  /// the term with the largest mismatch
  const SelfCheckTerm& worst() const;
};

/// Checks every term at q [rad] with the probe velocity dq [rad/s] (both
/// actuated). Throws AssemblyError or SingularityError where q cannot be
/// assembled.
SelfCheck calc_self_check(const Parameters& p, const Vec2& q, const Vec2& dq);

}  // namespace fivebar::model
