#pragma once
/// The model cross-check (docs/validation.md, "Model cross-check"): the
/// five-bar's reduced terms by three routes at one state of a run,
///
///   A  the five-bar described as a PlanarLinkage (body point Jacobians),
///      reduced by the general coordinate partitioning;
///   B  the closed-form serial terms D', C' dq' + g', Phi_q, gamma (what the
///      DAE plant integrates), reduced the same way;
///   C  the closed-form reduced terms D, C dq + g of (5) (what the ODE plant
///      integrates);
///
/// and the largest relative difference of B and C from A. A consistent
/// error in the closed forms (a term wrong the same way wherever it is
/// used, which both plants and the energy then agree on) shows here; the
/// start's self-check (self_check.hpp) compares each closed form with a
/// derivation of the same formulas, this compares them with another model.

#include <memory>
#include <optional>

#include "model/five_bar_mechanism.hpp"
#include "model/parameters.hpp"
#include "model/planar_linkage.hpp"
#include "model/types.hpp"

namespace fivebar::model {

/// The limit of the check: the three routes are the same sums in different
/// orders, so a correct model differs by rounding amplified by rho (up to
/// 1/margin, 100 at the default threshold): at most 2.8e-13 measured over
/// 2000 random states and 29 within twice the threshold
/// (tests/model/cross_check_test.cpp); the limit leaves more than three
/// orders above that and sits far below a wrong term (1e-3 and more).
inline constexpr double kModelCrossCheckLimit = 1e-9;

class ModelCrossCheck {
 public:
  explicit ModelCrossCheck(const Parameters& p);

  /// The mismatch at the actuated state (q, dq), assembled on the robot's
  /// branch: max over D and b of |B - A|_max and |C - A|_max, each over
  /// |A|_max (b over max(|b_A|_max, |D_A|_max x 1 rad/s^2)). Nothing where
  /// q cannot be assembled or lies within the robot's singularity threshold.
  std::optional<double> mismatch(const Vec2& q, const Vec2& dq);

 private:
  Parameters params_;
  FiveBarMechanism closed_;
  PlanarLinkage linkage_;
  std::unique_ptr<MechanismData> closed_data_, linkage_data_;
  ReducedMechanismTerms a_, b_;
};

}  // namespace fivebar::model
