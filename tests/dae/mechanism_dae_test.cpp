// The general DAE plant of a mechanism against the published reference of
// Andrews' squeezing mechanism (IVP test set, PSIDE at 1e-14) and its
// energy invariant.

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "dae/mechanism_dae.hpp"
#include "model/planar_linkage.hpp"
#include "support/andrews.hpp"

namespace fivebar::dae {
namespace {

namespace a = testing::andrews;

TEST(MechanismDae, AndrewsReachesThePublishedReferenceStateAtThreeHundredthsOfASecond) {
  const model::PlanarLinkage linkage(a::linkage());
  MechanismDaeOptions options;
  options.rtol = 1e-10;
  options.atol = 1e-10;
  MechanismDae plant(linkage, options);
  const model::VecX q0 = Eigen::Map<const model::VecX>(a::q0.data(), 7);
  plant.reset(0.0, q0, model::VecX::Zero(7));
  plant.advance_to(0.03);
  // the targets at rtol 1e-10: angles to 1e-8 relative and rates to
  // 1e-6; the invariant T + V (V with the drive's -mom beta) to 1e-7 of its
  // 1.4 J, which bounds what the steps leave over ~2.5 turns of the crank
  const a::ReferenceGap gap = a::reference_gap(linkage, plant.q(), plant.v());
  EXPECT_LE(gap.angles, 1e-8);
  EXPECT_LE(gap.rates, 1e-6);
  EXPECT_NEAR(gap.energy, 0.0, 1e-7 * a::energy);
  RecordProperty("angles_relative", a::format(gap.angles));
  RecordProperty("rates_relative", a::format(gap.rates));
  RecordProperty("energy_error", a::format(gap.energy));
  RecordProperty("steps", std::to_string(plant.stats().steps));
}

TEST(MechanismDae, RefusesAStartThatIsNotAssembled) {
  const model::PlanarLinkage linkage(a::linkage());
  MechanismDae plant(linkage, MechanismDaeOptions{});
  model::VecX q0 = Eigen::Map<const model::VecX>(a::q0.data(), 7);
  q0(2) += 1e-3;
  // a closure off by about 1e-3 rad x the arm lengths: named, with the limit
  EXPECT_THAT([&] { plant.reset(0.0, q0, model::VecX::Zero(7)); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::AllOf(
                  ::testing::HasSubstr("the start is not consistent: max |phi| = "), ::testing::HasSubstr("(limit 1e-09"))));
  // the same start assembled is taken
  auto d = linkage.make_data();
  ASSERT_EQ(linkage.assemble(&q0, *d).outcome, model::AssemblyOutcome::ok);
  EXPECT_NO_THROW(plant.reset(0.0, q0, model::VecX::Zero(7)));
}

}  // namespace
}  // namespace fivebar::dae
