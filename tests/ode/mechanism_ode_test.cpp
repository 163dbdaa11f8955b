// The general reduced-ODE plant of a mechanism (coordinate partitioning)
// against the published reference of Andrews' squeezing mechanism.

#include <cmath>
#include <vector>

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

// The plant's Newton starts from the last evaluation's q moved along the
// manifold to second order (tangent and curvature), O(dq_i^3) off it. A
// walk of steps 1e-2 rad in Andrews' independent angle (ten times an
// integrator's stage spacing here) then closes in one Newton iteration per
// evaluation; a first-order start (O(dq_i^2)) needs two. Each evaluation is
// still that of the closed configuration: the same x' as a plant started at
// the configuration assembled there by continuation (which it leaves as it
// is), to the rounding of the terms (1e-12 of their scale).
TEST(MechanismOde, NewtonStartsOnTheManifoldToSecondOrderAndEndsAsAFreshAssembly) {
  const model::PlanarLinkage linkage(a::linkage());
  const model::VecX q0 = Eigen::Map<const model::VecX>(a::q0.data(), 7);
  MechanismOdeOptions options;
  MechanismOde plant(linkage, options);
  plant.reset(0.0, q0, model::VecX::Zero(7));
  const int beta = linkage.independent()[0];
  std::vector<double> x(2, 0.0), dxdt(2), fresh_dxdt(2);
  x[1] = 5.0;  // a rate, so that the accelerations' velocity terms count
  auto data = linkage.make_data();
  for (int k = 1; k <= 40; ++k) {
    x[0] = q0(beta) + 1e-2 * k;
    const long before = plant.stats().newton_iterations;
    plant.rhs(0.0, x.data(), dxdt.data());
    EXPECT_EQ(plant.stats().newton_iterations - before, 1) << "step " << k;
    model::VecX q(7);
    const model::VecX qi = model::VecX::Constant(1, x[0]);
    ASSERT_EQ(model::assemble_along(linkage, q0, qi, options.singularity_threshold, *data, &q).outcome,
              model::AssemblyOutcome::ok);
    MechanismOde fresh(linkage, options);
    fresh.reset(0.0, q, model::VecX::Zero(7));
    fresh.rhs(0.0, x.data(), fresh_dxdt.data());
    const double scale = std::max(std::abs(fresh_dxdt[1]), 1.0);
    EXPECT_NEAR(dxdt[1], fresh_dxdt[1], 1e-12 * scale) << "step " << k;
  }
}

}  // namespace
}  // namespace fivebar::ode
