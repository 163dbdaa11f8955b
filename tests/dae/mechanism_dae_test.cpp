// The general DAE plant of a mechanism against the published reference of
// Andrews' squeezing mechanism (IVP test set, PSIDE at 1e-14) and its
// energy invariant.

#include <map>
#include <numbers>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controller/baselines.hpp"
#include "dae/dae_plant.hpp"
#include "dae/mechanism_dae.hpp"
#include "model/five_bar_mechanism.hpp"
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

TEST(MechanismDae, TheIndexOneAndIndexThreeFormsAgainstAndrewsReference) {
  // The other two forms against the published state, at GGL's tolerance.
  // index1 holds only the acceleration-level constraint: the closure is
  // free to drift (as the integration error accumulates in phi, with
  // nothing to pull it back), yet the motion stays at the tolerance's
  // accuracy. index3 holds phi = 0 exactly, but its velocities are out of
  // the error test: the rates, and the energy through them, are the ones
  // that lose accuracy (docs/mechanisms.md, "Which DAE form").
  const model::PlanarLinkage linkage(a::linkage());
  const model::VecX q0 = Eigen::Map<const model::VecX>(a::q0.data(), 7);
  auto d = linkage.make_data();
  std::map<Formulation, a::ReferenceGap> gaps;
  std::map<Formulation, double> drifts;
  for (const Formulation f : {Formulation::index1, Formulation::index3}) {
    MechanismDaeOptions options;
    options.rtol = 1e-10;
    options.atol = 1e-10;
    options.formulation = f;
    MechanismDae plant(linkage, options);
    plant.reset(0.0, q0, model::VecX::Zero(7));
    double drift = 0.0;
    for (int k = 1; k <= 30; ++k) {
      plant.advance_to(1e-3 * k);
      linkage.calc_constraint(plant.q(), *d);
      drift = std::max(drift, d->phi.cwiseAbs().maxCoeff());
    }
    const a::ReferenceGap gap = a::reference_gap(linkage, plant.q(), plant.v());
    RecordProperty(to_string(f) + "_angles_relative", a::format(gap.angles));
    RecordProperty(to_string(f) + "_rates_relative", a::format(gap.rates));
    RecordProperty(to_string(f) + "_energy_error", a::format(gap.energy));
    RecordProperty(to_string(f) + "_max_abs_phi", a::format(drift));
    gaps[f] = gap;
    drifts[f] = drift;
  }
  // measured: index1 angles 1.2e-8, rates 1.4e-6, max |phi| 2.7e-10; index3
  // 1.6e-5, 5.3e-3, 1.7e-13 (GGL: 1.2e-9, 3.8e-7, above). The bounds: index1
  // within 1e3 rtol of the angles and 1e5 rtol of the rates (ten times GGL's
  // targets), its drift above round-off and below 1e2 rtol; index3's closure
  // at round-off (1e-11), its rates far off: the forms' signatures
  EXPECT_LE(gaps[Formulation::index1].angles, 1e3 * 1e-10);
  EXPECT_LE(gaps[Formulation::index1].rates, 1e5 * 1e-10);
  EXPECT_GT(drifts[Formulation::index1], 1e-12);
  EXPECT_LE(drifts[Formulation::index1], 1e2 * 1e-10);
  EXPECT_LE(drifts[Formulation::index3], 1e-11);
  EXPECT_GT(drifts[Formulation::index1], 100.0 * drifts[Formulation::index3]);
  EXPECT_GT(gaps[Formulation::index3].rates, 100.0 * gaps[Formulation::index1].rates);
  EXPECT_LE(gaps[Formulation::index3].angles, 1e-4);
}

TEST(MechanismDae, TheMultipliersOfTheFiveBarAsALinkageAreTheClosedFormPlantsOnes) {
  // Two derivations of the same constraint forces: the closed-form five-bar's
  // DAE plant (its own serial dynamics and phi) and the general DAE on the
  // five-bar written as a PlanarLinkage, whose phi and Phi_q equal the closed
  // form's (PlanarLinkage tests), so that both solve M v' + h = Phi_q^T
  // lambda for the same lambda. A free swing from q^i at rtol 1e-8: at the
  // start both lambdas come from the acceleration-level system (measured
  // 5e-16 of their scale, the KKT solves' rounding; bounded at 1e-12). On
  // the output grid each lambda is IDA's interpolant of an algebraic
  // variable, which the error test does not see (docs/mechanisms.md): the
  // two step sequences differ, and so do the interpolants, by 4.9e-6 of
  // the peak |lambda| over 0.3 s (measured); bounded at 2e-5.
  const model::Parameters p;
  const model::PlanarLinkage linkage(model::make_five_bar_linkage(p));
  dae::DaePlant closed(p, dae::DaeOptions{}, std::make_unique<controller::NoTorque>());
  const Vec2 q0(std::numbers::pi / 2, std::numbers::pi * 100.0 / 180.0);
  closed.reset(q0, Vec2::Zero());
  const model::VecX qfull = closed.sample().q;
  MechanismDae general(linkage, MechanismDaeOptions{});
  general.reset(0.0, qfull, model::VecX::Zero(4));
  const auto gap = [&] {
    const Vec2 a = closed.sample().lambda;
    const model::VecX b = general.lambda();
    return std::pair{(b - model::VecX(a)).cwiseAbs().maxCoeff(), a.cwiseAbs().maxCoeff()};
  };
  const auto [start_gap, start_scale] = gap();
  EXPECT_GT(start_scale, 0.1);  // the gravity load at the start (0.52 N): not a vanishing force
  EXPECT_LE(start_gap, 1e-12 * start_scale);
  double worst = 0.0, scale = start_scale;
  for (int k = 1; k <= 300; ++k) {
    ASSERT_EQ(closed.advance_to(1e-3 * k), plant::Status::ok);
    ASSERT_EQ(general.advance_to(1e-3 * k), plant::Status::ok);
    const auto [g, s] = gap();
    worst = std::max(worst, g);
    scale = std::max(scale, s);
  }
  EXPECT_LE(worst, 2e-5 * scale) << "scale " << scale;
  std::ostringstream measured;
  measured << worst / scale << " (start " << start_gap / start_scale << ")";
  ::testing::Test::RecordProperty("lambda_gap_relative", measured.str());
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
