#pragma once
/// The automatic stepper (OdeOptions::stepper = automatic): a documented
/// rule that picks dopri5 or rosenbrock4 from the linearised closed loop
/// (docs/ode.md, "Which stepper").
///
/// dopri5's stability interval on the negative real axis ends near
/// -3.3 / h, so on a loop whose fastest pole is p [1/s] it needs at least
/// p / 3.3 steps per simulated second, whatever the tolerance; rosenbrock4
/// is L-stable and its steps follow accuracy only (700 to 900 per second
/// on the paper's runs at rtol 1e-8), each about twice a dopri5 step's
/// cost. dopri5 is chosen while p <= kExplicitPoleLimit.
///
/// The start alone can mislead (a saturated start has no feedback, and its
/// loop is stiff only once the torque leaves the limit), so while an
/// automatic plant runs dopri5 it looks again every kStiffnessWindow
/// accepted steps: when the pole at the current state exceeds the limit
/// and the step dopri5 proposes next times the pole is at least
/// kStabilityLimitedStep (its steps are set by stability, not accuracy),
/// it switches to rosenbrock4 for the rest of the run. It never switches
/// back.

#include <string>
#include <vector>

#include "ode/options.hpp"
#include "ode/system.hpp"

namespace fivebar::ode {

/// The fastest pole dopri5 is chosen for [1/s]: p / 3.3 ~ 900 steps per
/// second, about rosenbrock4's step count on the paper's loops, so that
/// with dopri5's cheaper steps the choice is never far from the better one.
inline constexpr double kExplicitPoleLimit = 3000.0;

/// Accepted dopri5 steps between two looks at the pole: one eigenvalue
/// solve per window, a few per cent of the window's cost.
inline constexpr int kStiffnessWindow = 200;

/// h |p| from which dopri5's steps count as limited by stability: its
/// interval ends near 3.3; accuracy-limited steps on a stiff loop sit far
/// below it, stability-limited ones just under it.
inline constexpr double kStabilityLimitedStep = 1.5;

/// max |eigenvalue| of df/dx at (t, x) [1/s]: the fastest pole of the
/// closed loop linearised there (analytic Jacobian).
double fastest_pole(const OdeSystem& system, double t, const double* x);

struct StepperChoice {
  Stepper stepper = Stepper::rosenbrock4;
  /// the fastest pole the choice was made from [1/s]
  double pole = 0.0;
  /// "fastest linearised pole 6.8e+05 1/s > 3000 1/s: rosenbrock4"
  std::string reason;
};

/// The rule applied to the fastest of `poles` [1/s].
StepperChoice choose_stepper(const std::vector<double>& poles);

}  // namespace fivebar::ode
