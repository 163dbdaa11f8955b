// The model cross-check on the correct model: its three routes agree to
// rounding at random admissible states, down to the singularity threshold,
// which is what kModelCrossCheckLimit is set from.

#include <cstdio>
#include <numbers>
#include <random>

#include <gtest/gtest.h>

#include "model/cross_check.hpp"
#include "model/kinematics.hpp"

namespace fivebar::model {
namespace {

TEST(ModelCrossCheck, TheThreeRoutesAgreeToRoundingAtRandomStates) {
  const Parameters p;
  ModelCrossCheck check(p);
  std::mt19937_64 rng(42);
  std::uniform_real_distribution<double> angle(0.0, std::numbers::pi);
  std::uniform_real_distribution<double> rate(-5.0, 5.0);
  double worst = 0.0, worst_margin = 1.0;
  int evaluated = 0;
  while (evaluated < 2000) {
    const Vec2 q(angle(rng), angle(rng) + 0.3);
    const Vec2 dq(rate(rng), rate(rng));
    const std::optional<double> m = check.mismatch(q, dq);
    if (!m) continue;
    ++evaluated;
    if (*m > worst) {
      worst = *m;
      worst_margin = calc_singularity_margin(p, calc_sigma(p, q));
    }
  }
  // and next to the threshold, where rho is largest: states found by a scan
  // of q2 at fixed q1 whose margin lies within twice the threshold
  int near = 0;
  for (double q1 = 0.2; q1 < 3.0; q1 += 0.1) {
    for (double q2 = 0.0; q2 < 2.0 * std::numbers::pi; q2 += 1e-3) {
      const Assembly a = try_assemble(p, Vec2(q1, q2));
      if (a.status != AssemblyStatus::ok) continue;
      const double margin = calc_singularity_margin(a.trig);
      if (margin < p.singularity_threshold || margin > 2.0 * p.singularity_threshold) continue;
      const std::optional<double> m = check.mismatch(Vec2(q1, q2), Vec2(rate(rng), rate(rng)));
      ASSERT_TRUE(m);
      ++near;
      if (*m > worst) worst = *m, worst_margin = margin;
    }
  }
  EXPECT_GT(near, 20);
  char text[64];
  std::snprintf(text, sizeof text, "%.3g at margin %.3g", worst, worst_margin);
  RecordProperty("worst_mismatch", text);
  EXPECT_LE(worst, 1e-3 * kModelCrossCheckLimit) << "at margin " << worst_margin;
}

TEST(ModelCrossCheck, SaysNothingWhereTheRobotCannotBeAssembledOrIsTooNearTheSingularity) {
  const Parameters p;
  ModelCrossCheck check(p);
  EXPECT_FALSE(check.mismatch(Vec2(std::numbers::pi, 0.0), Vec2::Zero()));  // elbows 1.34 m apart: too far
  EXPECT_TRUE(check.mismatch(Vec2(std::numbers::pi / 2, 100.0 * std::numbers::pi / 180.0), Vec2(1.0, -1.0)));
}

}  // namespace
}  // namespace fivebar::model
