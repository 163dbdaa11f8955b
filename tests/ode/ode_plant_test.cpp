#include "ode/ode_plant.hpp"

#include <cmath>
#include <cstdio>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controller/baselines.hpp"
#include "dae/dae_plant.hpp"
#include "model/errors.hpp"
#include "support/configurations.hpp"
#include "support/eigen_compare.hpp"
#include "support/test_controllers.hpp"

namespace fivebar::ode {
namespace {

using fivebar::testing::kDeg;
using ::testing::HasSubstr;

OdeOptions make_options(Stepper s, double rtol) {
  OdeOptions o;
  o.stepper = s;
  o.rtol = rtol;
  o.atol = rtol * 1e-2;
  return o;
}

struct OdeRun {
  double max_energy_drift = 0;  ///< max |E - E0| [J]
  double max_balance = 0;       ///< max |E - E0 - W| [J]
  double energy0 = 0;
  std::vector<OdeSample> samples;  ///< every 1 ms
  SolverStats stats;
  PlantStatus status = PlantStatus::ok;
};

OdeRun run(const OdeOptions& o, std::unique_ptr<controller::Controller> c, const Vec2& q0, double t_end) {
  OdePlant plant(model::Parameters{}, o, std::move(c));
  plant.reset(q0, Vec2::Zero());
  OdeRun r;
  r.samples.push_back(plant.sample());
  r.energy0 = r.samples.front().energy;
  const int steps = static_cast<int>(std::lround(t_end / 1e-3));
  for (int k = 1; k <= steps; ++k) {
    r.status = plant.advance_to(k * 1e-3);
    const OdeSample x = plant.sample();
    r.samples.push_back(x);
    r.max_energy_drift = std::max(r.max_energy_drift, std::abs(x.energy - r.energy0));
    r.max_balance = std::max(r.max_balance, std::abs(x.energy - r.energy0 - x.work));
    if (r.status != PlantStatus::ok) break;
  }
  r.stats = plant.stats();
  return r;
}

class OdeSteppers : public ::testing::TestWithParam<Stepper> {};

TEST_P(OdeSteppers, FreeFallConservesEnergy) {
  const OdeRun r = run(make_options(GetParam(), 1e-10), std::make_unique<controller::NoTorque>(),
                       fivebar::testing::paper_initial(), 0.5);
  const double rel = r.max_energy_drift / std::abs(r.energy0);
  std::printf("%s free fall, rtol 1e-10: |dE|/E0 = %.2e, %ld steps, %ld rhs\n", to_string(GetParam()).c_str(), rel,
              r.stats.steps, r.stats.rhs_evals);
  // the bound: 1e-7 relative, 1000 x rtol of global error growth
  EXPECT_EQ(r.status, PlantStatus::ok);
  EXPECT_LT(rel, 1e-7);
}

TEST_P(OdeSteppers, ConstantTorqueWorkEqualsEnergyGain) {
  const OdeRun r = run(make_options(GetParam(), 1e-10), std::make_unique<controller::ConstantTorque>(Vec2(0.3, -0.2)),
                       Vec2(120.0 * kDeg, 130.0 * kDeg), 0.5);
  std::printf("%s constant torque: max |E - E0 - W| = %.2e J\n", to_string(GetParam()).c_str(), r.max_balance);
  EXPECT_GT(std::abs(r.samples.back().work), 1e-3);
  EXPECT_LT(r.max_balance, 1e-7);
}

/// max over the run of |q'_DAE - q'_ODE|, angles compared modulo 2 pi.
double dae_ode_gap(Stepper s, std::unique_ptr<controller::Controller> c, const Vec2& q0) {
  dae::DaeOptions o;
  o.rtol = 1e-10;
  o.atol = 1e-12;
  dae::DaePlant dae_plant(model::Parameters{}, o, c->clone());
  dae_plant.reset(q0, Vec2::Zero());
  const OdeRun ode_run = run(make_options(s, 1e-10), std::move(c), q0, 0.5);
  double gap = 0.0;
  for (std::size_t k = 1; k < ode_run.samples.size(); ++k) {
    dae_plant.advance_to(ode_run.samples[k].t);
    const Vec4 d = dae_plant.sample().q - ode_run.samples[k].q;
    for (int i = 0; i < 4; ++i) gap = std::max(gap, std::abs(std::remainder(d(i), 2.0 * M_PI)));
  }
  return gap;
}

TEST_P(OdeSteppers, AgreesWithTheDaePlant) {
  // Two models of one mechanism, each at rtol 1e-10: agreement to ~100 x rtol.
  const double fall = dae_ode_gap(GetParam(), std::make_unique<controller::NoTorque>(), fivebar::testing::paper_initial());
  const double push = dae_ode_gap(GetParam(), std::make_unique<controller::ConstantTorque>(Vec2(0.3, -0.2)),
                                  Vec2(120.0 * kDeg, 130.0 * kDeg));
  std::printf("%s vs ggl DAE, max |q'_DAE - q'_ODE|: free fall %.2e rad, constant torque %.2e rad\n",
              to_string(GetParam()).c_str(), fall, push);
  EXPECT_LT(fall, 1e-7);
  EXPECT_LT(push, 1e-7);
}

TEST_P(OdeSteppers, WalkingIntoTheSingularityStopsThereWithoutNan) {
  const OdeRun r = run(make_options(GetParam(), 1e-8), std::make_unique<controller::ConstantTorque>(Vec2(2.0, -2.0)),
                       fivebar::testing::paper_initial(), 2.0);
  ASSERT_EQ(r.status, PlantStatus::singular);
  const OdeSample& last = r.samples.back();
  std::printf("%s stretching torque: singular at t = %.6f s, margin %.3e\n", to_string(GetParam()).c_str(), last.t,
              last.margin);
  // the DAE plant meets the same crossing at t = 0.2204 s; the bisection on
  // the dense output puts the margin at the threshold to ~the local error
  EXPECT_NEAR(last.t, 0.2204, 1e-3);
  EXPECT_NEAR(last.margin, model::Parameters{}.singularity_threshold, 1e-5);
  for (const OdeSample& s : r.samples) {
    ASSERT_TRUE(s.q.allFinite() && s.dq.allFinite() && std::isfinite(s.energy)) << "t = " << s.t;
  }
}

std::string stepper_name(const ::testing::TestParamInfo<Stepper>& param_info) { return to_string(param_info.param); }
INSTANTIATE_TEST_SUITE_P(Both, OdeSteppers, ::testing::Values(Stepper::rosenbrock4, Stepper::dopri5), stepper_name);

TEST(OdePlant, Rosenbrock4HandlesAStiffLoopInFarFewerSteps) {
  // PD plus gravity with Kp = 4e5 N m/rad, Kd = 4000 N m s/rad: closed-loop
  // eigenvalues near -Kd / D ~ -8e4 and -Kp / Kd = -1e2 1/s; dopri5's
  // stability region forces steps of ~3 / 8e4 s whatever the tolerance,
  // rosenbrock4's (L-stable) does not.
  controller::PdGravityGains gains;
  gains.kp = Vec2(4e5, 4e5);
  gains.kd = Vec2(4000.0, 4000.0);
  auto make = [&] {
    return std::make_unique<controller::PdGravity>(model::Parameters{}, fivebar::testing::paper_final(), gains);
  };
  const OdeRun stiff = run(make_options(Stepper::rosenbrock4, 1e-6), make(), fivebar::testing::paper_initial(), 0.5);
  const OdeRun explicit_run = run(make_options(Stepper::dopri5, 1e-6), make(), fivebar::testing::paper_initial(), 0.5);
  std::printf("stiff PD, 0.5 s, rtol 1e-6: rosenbrock4 %ld steps, dopri5 %ld steps (ratio %.1f)\n", stiff.stats.steps,
              explicit_run.stats.steps, static_cast<double>(explicit_run.stats.steps) / static_cast<double>(stiff.stats.steps));
  EXPECT_EQ(stiff.status, PlantStatus::ok);
  EXPECT_GT(explicit_run.stats.steps, 5 * stiff.stats.steps);
  // both reach the same state: the stiffness changes the cost, not the answer
  EXPECT_TRUE(fivebar::testing::matrices_near(stiff.samples.back().q, explicit_run.samples.back().q, 1e-4));
}

TEST(OdePlant, RefusesAnUnassemblableStart) {
  OdePlant plant(model::Parameters{}, OdeOptions{}, std::make_unique<controller::NoTorque>());
  EXPECT_THROW(plant.reset(Vec2(180.0 * kDeg, 0.0), Vec2::Zero()), model::AssemblyError);
}

TEST(OdePlant, RefusesAStartOnTheSingularity) {
  model::Parameters p;
  p.singularity_threshold = 0.9;
  OdePlant plant(p, OdeOptions{}, std::make_unique<controller::NoTorque>());
  EXPECT_THROW(plant.reset(fivebar::testing::paper_initial(), Vec2::Zero()), model::SingularityError);
}

TEST(OdePlant, StepLimitEndsWithASolverErrorAndTheTime) {
  OdeOptions o;
  o.max_steps = 3;
  OdePlant plant(model::Parameters{}, o, std::make_unique<controller::NoTorque>());
  plant.reset(fivebar::testing::paper_initial(), Vec2::Zero());
  try {
    plant.advance_to(1.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    EXPECT_EQ(e.flag_name(), "ODE_TOO_MANY_STEPS");
    EXPECT_GT(e.time(), 0.0);
    EXPECT_LT(e.time(), 1.0);
    EXPECT_THAT(e.what(), HasSubstr("max_steps"));
  }
}

TEST(OdePlant, RejectsBadOptionsByName) {
  OdeOptions o;
  o.rtol = 0.0;
  EXPECT_THAT([&] { OdePlant(model::Parameters{}, o, std::make_unique<controller::NoTorque>()); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("OdeOptions::rtol = 0")));
  EXPECT_THROW(parse_stepper("rk45"), std::invalid_argument);
}

TEST(OdeSystem, FiniteDifferenceJacobianMatchesCentralDifferences) {
  // The stepper's Jacobian is a forward difference (error ~ sqrt(eps) |f''|);
  // central differences at h = 1e-5 (error ~ h^2 |f'''|) are the reference.
  const fivebar::testing::DynamicTestController c;
  const OdeSystem system(model::Parameters{}, c);
  const int n = system.layout().size;
  std::vector<double> x(static_cast<std::size_t>(n)), jac(static_cast<std::size_t>(n * n)), dfdt(x.size());
  std::vector<double> fp(x.size()), fm(x.size());
  system.initial_state(Vec2(100.0 * kDeg, 120.0 * kDeg), Vec2(0.8, -0.6), x.data());
  system.jacobian(0.0, x.data(), jac.data(), dfdt.data());
  double worst = 0.0;
  for (int j = 0; j < n; ++j) {
    std::vector<double> xp = x, xm = x;
    xp[static_cast<std::size_t>(j)] += 1e-5;
    xm[static_cast<std::size_t>(j)] -= 1e-5;
    system.rhs(0.0, xp.data(), fp.data());
    system.rhs(0.0, xm.data(), fm.data());
    for (int i = 0; i < n; ++i) {
      const double central = (fp[static_cast<std::size_t>(i)] - fm[static_cast<std::size_t>(i)]) / 2e-5;
      worst = std::max(worst, std::abs(central - jac[static_cast<std::size_t>(i * n + j)]) / std::max(1.0, std::abs(central)));
    }
  }
  EXPECT_LT(worst, 1e-5);
}

}  // namespace
}  // namespace fivebar::ode
