// The general DAE plant of a mechanism against the published reference of
// Andrews' squeezing mechanism (IVP test set, PSIDE at 1e-14) and its
// energy invariant.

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
  // The targets at rtol 1e-10: angles to 1e-8 relative and rates to
  // 1e-6, each relative to the component's own size (at least 1 rad and
  // 1 rad/s: gamma ends at 0.04 rad, where a relative measure means nothing).
  const double angles = a::worst_relative(plant.q(), a::q_ref, 1.0);
  const double rates = a::worst_relative(plant.v(), a::v_ref, 1.0);
  EXPECT_LE(angles, 1e-8);
  EXPECT_LE(rates, 1e-6);
  // T + V (V with the drive's -mom beta) is conserved; at rtol 1e-10 over
  // ~2.5 turns of the crank, 1e-7 of its 1.4 J bounds what the steps leave
  auto data = linkage.make_data();
  const double e = linkage.kinetic_energy(plant.q(), plant.v(), *data) + linkage.potential_energy(plant.q(), *data) +
                   a::mom * a::q0[0];
  EXPECT_NEAR(e, a::energy, 1e-7 * a::energy);
  RecordProperty("angles_relative", std::to_string(angles));
  RecordProperty("rates_relative", std::to_string(rates));
  RecordProperty("energy_error", std::to_string(e - a::energy));
  RecordProperty("steps", std::to_string(plant.stats().steps));
}

TEST(MechanismDae, RefusesAStartThatIsNotAssembled) {
  const model::PlanarLinkage linkage(a::linkage());
  MechanismDae plant(linkage, MechanismDaeOptions{});
  model::VecX q0 = Eigen::Map<const model::VecX>(a::q0.data(), 7);
  q0(2) += 1e-3;
  EXPECT_THROW(plant.reset(0.0, q0, model::VecX::Zero(7)), std::invalid_argument);
}

}  // namespace
}  // namespace fivebar::dae
