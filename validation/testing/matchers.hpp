#pragma once
/// GoogleTest matchers over a validation::Result, for users' own controller
/// tests:
///
///   const fivebar::validation::Result r = fivebar::validation::run_scenario(s, my_controller);
///   EXPECT_THAT(r, fivebar::validation::testing::Passes());
///   EXPECT_THAT(r, fivebar::validation::testing::ModelsAgreeWithin(1e-6));
///   EXPECT_THAT(r, fivebar::validation::testing::ConstraintDriftBelow(1e-8));
///   EXPECT_THAT(r, fivebar::validation::testing::SettlesWithin(0.5));
///
/// Header only; link GoogleMock. Each matcher explains a mismatch with the
/// measured value.

#include <gmock/gmock.h>

#include "validation/runner.hpp"

namespace fivebar::validation {

/// How GoogleTest prints a Result in a failed expectation: one line with
/// the scenario, the verdicts and the rows, not the object's bytes.
inline void PrintTo(const Result& r, std::ostream* os) {
  *os << "Result of scenario '" << r.scenario.name << "': verdict " << r.verdict << " (simulation " << r.simulation_verdict
      << ", controller " << r.controller_verdict << "), " << r.dae.row_count << " DAE rows (" << r.dae.status << "), "
      << r.ode.row_count << " ODE rows (" << r.ode.status << ")";
}

/// A check as "name = value > limit unit (plant)", e.g. in a failed_checks list.
inline void PrintTo(const Check& c, std::ostream* os) {
  *os << c.name << " = " << c.value << (c.at_most ? " > " : " < ") << c.limit << (c.unit.empty() ? "" : " " + c.unit)
      << " (" << c.plant << ", " << c.status << ")";
}

}  // namespace fivebar::validation

namespace fivebar::validation::testing {

/// Verdict pass: complete, and every check inside its threshold.
MATCHER(Passes, "passes its checks") {
  if (arg.verdict == "pass") return true;
  *result_listener << "verdict " << arg.verdict;
  for (const Check& f : arg.failed_checks) *result_listener << "; " << ::testing::PrintToString(f);
  if (!arg.dae.reason.empty()) *result_listener << "; dae: " << arg.dae.reason;
  if (!arg.ode.reason.empty()) *result_listener << "; ode: " << arg.ode.reason;
  return false;
}

/// max |q'_DAE - q'_ODE| <= tolerance [rad], on a complete run.
MATCHER_P(ModelsAgreeWithin, tolerance, "DAE and ODE agree within " + ::testing::PrintToString(tolerance) + " rad") {
  *result_listener << "max_model_disagreement_q = " << arg.metrics.max_model_disagreement_q
                   << (arg.complete ? "" : " (incomplete run)");
  return arg.complete && arg.metrics.max_model_disagreement_q <= tolerance;
}

/// DAE max |phi| <= tolerance [m].
MATCHER_P(ConstraintDriftBelow, tolerance, "constraint drift below " + ::testing::PrintToString(tolerance) + " m") {
  *result_listener << "max_constraint_drift_position = " << arg.metrics.max_constraint_drift_position;
  return arg.metrics.max_constraint_drift_position <= tolerance;
}

/// Both plants settle (scenario's settle_tolerance) by time t [s].
MATCHER_P(SettlesWithin, t, "settles on both plants within " + ::testing::PrintToString(t) + " s") {
  const auto& a = arg.metrics.settling_time_dae;
  const auto& b = arg.metrics.settling_time_ode;
  *result_listener << "settling time DAE " << (a ? std::to_string(*a) : "never") << ", ODE "
                   << (b ? std::to_string(*b) : "never");
  return a && b && *a <= t && *b <= t;
}

}  // namespace fivebar::validation::testing
