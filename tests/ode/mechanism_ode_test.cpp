// The general reduced-ODE plant of a mechanism (coordinate partitioning)
// against the published reference of Andrews' squeezing mechanism.

#include <gtest/gtest.h>

#include "model/planar_linkage.hpp"
#include "ode/mechanism_ode.hpp"
#include "support/andrews.hpp"

namespace fivebar::ode {
namespace {

namespace a = testing::andrews;

void expect_reference(DenseStepperKind kind) {
  const model::PlanarLinkage linkage(a::linkage());
  MechanismOdeOptions options;
  options.stepper = kind;
  options.rtol = 1e-10;
  options.atol = 1e-10;
  MechanismOde plant(linkage, options);
  const model::VecX q0 = Eigen::Map<const model::VecX>(a::q0.data(), 7);
  plant.reset(0.0, q0, model::VecX::Zero(7));
  plant.advance_to(0.03);
  // targets as for the DAE plant (tests/dae/mechanism_dae_test.cpp)
  const a::ReferenceGap gap = a::reference_gap(linkage, plant.q(), plant.v());
  EXPECT_LE(gap.angles, 1e-8);
  EXPECT_LE(gap.rates, 1e-6);
  EXPECT_NEAR(gap.energy, 0.0, 1e-7 * a::energy);
  ::testing::Test::RecordProperty("angles_relative", a::format(gap.angles));
  ::testing::Test::RecordProperty("rates_relative", a::format(gap.rates));
  ::testing::Test::RecordProperty("energy_error", a::format(gap.energy));
  ::testing::Test::RecordProperty("steps", std::to_string(plant.stats().steps));
}

TEST(MechanismOde, AndrewsReachesThePublishedReferenceWithDopri5) { expect_reference(DenseStepperKind::dopri5); }

TEST(MechanismOde, AndrewsReachesThePublishedReferenceWithRosenbrock4) { expect_reference(DenseStepperKind::rosenbrock4); }

}  // namespace
}  // namespace fivebar::ode
