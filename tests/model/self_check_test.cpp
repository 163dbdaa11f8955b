/// The model's self-check on the correct model: every term agrees with its
/// independent route to the finite-difference accuracy (step 1e-5), below
/// the limit the runner's check applies, at 2000 random admissible states
/// (singularity margin down to the default 1e-2). That each term is seen
/// when wrong is the fault suite's job (tests/faults/).

#include "model/self_check.hpp"

#include <algorithm>
#include <cstdio>
#include <random>

#include <gtest/gtest.h>

#include "model/errors.hpp"

namespace fivebar::model {
namespace {

TEST(SelfCheck, ACorrectModelAgreesWithItsIndependentRoutes) {
  const Parameters p;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(0.8, 2.8), rate(-3.0, 3.0);
  int checked = 0;
  double worst = 0.0;
  for (int n = 0; n < 20000 && checked < 2000; ++n) {
    const Vec2 q(angle(rng), angle(rng) + 0.2), dq(rate(rng), rate(rng));
    SelfCheck c;
    try {
      c = calc_self_check(p, q, dq);
    } catch (const AssemblyError&) {
      continue;
    } catch (const SingularityError&) {
      continue;
    }
    ++checked;
    for (const SelfCheckTerm& t : c.terms) {
      EXPECT_LT(t.mismatch, kSelfCheckLimit) << t.name << " at q = (" << q.transpose() << "), dq = (" << dq.transpose() << ")";
      worst = std::max(worst, t.mismatch);
    }
  }
  EXPECT_GE(checked, 2000);
  std::printf("model self-check over %d random states: worst mismatch %.2e (limit %.0e)\n", checked, worst, kSelfCheckLimit);
}

}  // namespace
}  // namespace fivebar::model
