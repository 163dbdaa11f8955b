#include "ode/ode_plant.hpp"

#include <cmath>
#include <cstdio>
#include <random>

#include <Eigen/Eigenvalues>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controller/baselines.hpp"
#include "controller/output_feedback.hpp"
#include "dae/dae_plant.hpp"
#include "ode/stepper_choice.hpp"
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
  std::vector<plant::Row> samples;  ///< every 1 ms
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
    const plant::Row x = plant.sample();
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
  const plant::Row& last = r.samples.back();
  std::printf("%s stretching torque: singular at t = %.6f s, margin %.3e\n", to_string(GetParam()).c_str(), last.t,
              last.margin);
  // the DAE plant meets the same crossing at t = 0.2204 s; the bisection on
  // the dense output puts the margin at the threshold to ~the local error
  EXPECT_NEAR(last.t, 0.2204, 1e-3);
  EXPECT_NEAR(last.margin, model::Parameters{}.singularity_threshold, 1e-5);
  for (const plant::Row& s : r.samples) {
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

/// A time-varying law (a swept torque on top of PD), so that df/dt is not zero.
class SweptTorque final : public controller::Controller {
 public:
  std::string name() const override { return "swept"; }
  bool reads_velocity() const override { return true; }
  Vec2 torque(double t, std::span<const double> /*xi*/, const controller::Measurement& y) const override {
    return Vec2(0.4 * std::sin(7.0 * t) - 2.0 * (y.q(0) - 1.9) - 0.3 * y.dq(0), 0.2 * std::cos(5.0 * t) - 2.0 * (y.q(1) - 2.1));
  }
  std::unique_ptr<controller::Controller> clone() const override { return std::make_unique<SweptTorque>(*this); }
};

/// max over entries of |J - J_central| / max(1, |J_central row|), and the same for df/dt.
std::pair<double, double> jacobian_error(const OdeSystem& system, const std::vector<double>& x, double t) {
  const int n = system.layout().size;
  const auto un = static_cast<std::size_t>(n);
  std::vector<double> jac(un * un), dfdt(un), fp(un), fm(un);
  system.jacobian(t, x.data(), jac.data(), dfdt.data());
  std::vector<double> central(un * un), central_t(un);
  for (int j = 0; j <= n; ++j) {  // column n: the time derivative
    const double h = 1e-6 * std::max(1.0, j < n ? std::abs(x[static_cast<std::size_t>(j)]) : std::abs(t));
    std::vector<double> xp = x, xm = x;
    double tp = t, tm = t;
    if (j < n) {
      xp[static_cast<std::size_t>(j)] += h, xm[static_cast<std::size_t>(j)] -= h;
    } else {
      tp += h, tm -= h;
    }
    system.rhs(tp, xp.data(), fp.data());
    system.rhs(tm, xm.data(), fm.data());
    for (std::size_t i = 0; i < un; ++i) (j < n ? central[i * un + static_cast<std::size_t>(j)] : central_t[i]) = (fp[i] - fm[i]) / (2.0 * h);
  }
  double worst = 0.0, worst_t = 0.0;
  for (std::size_t i = 0; i < un; ++i) {
    double scale = 1.0;
    for (std::size_t j = 0; j < un; ++j) scale = std::max(scale, std::abs(central[i * un + j]));
    for (std::size_t j = 0; j < un; ++j) worst = std::max(worst, std::abs(jac[i * un + j] - central[i * un + j]) / scale);
    worst_t = std::max(worst_t, std::abs(dfdt[i] - central_t[i]) / std::max(1.0, std::abs(central_t[i])));
  }
  return {worst, worst_t};
}

class OdeJacobians : public ::testing::TestWithParam<Jacobian> {};

TEST_P(OdeJacobians, MatchCentralDifferencesOfTheRightHandSide) {
  // Both routes against central differences of rhs at h = 1e-6 max(1, |x_j|)
  // (truncation h^2 |f_xxx| / 6, round-off eps |f| / h ~ 2e-10 |f|), at
  // random states. The finite-difference route's own error is
  // ~sqrt(eps) |f_xx| / |f_x| ~ 1e-8 relative. The analytic route's is that
  // of the controller's forward differences: for the compensator at L = 800
  // with observer states of 0.5, u = D(q) v + g reaches 1e9 N m, and
  // du/dq by a forward difference (step 4e-8) is off by h |u_qq| / 2 ~ 60
  // N m, i.e. ~2e4 in ddq's q-columns after D^{-1}, whose true value (~300)
  // is what is left of two 1e9 terms cancelling; against the row's largest
  // entry (~1.6e9) that is 1.3e-5. The limits, 1e-4 for the analytic and
  // 1e-6 for the finite-difference route, still catch a wrong term, which
  // is off by order one.
  const model::Parameters p;
  controller::OutputFeedbackGains gains;
  gains.L = 800.0;
  const controller::OutputFeedback compensator(p, fivebar::testing::paper_final(), gains);
  const fivebar::testing::DynamicTestController dynamic;
  const SweptTorque swept;
  const controller::Controller* laws[] = {&compensator, &dynamic, &swept};
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> xi(-0.5, 0.5);
  for (const controller::Controller* c : laws) {
    const OdeSystem system(p, *c, kRhsSingularityThreshold, GetParam());
    for (const fivebar::testing::Sample& s : fivebar::testing::sample_states(8)) {
      std::vector<double> x(static_cast<std::size_t>(system.layout().size));
      system.initial_state(s.q, s.dq, x.data());
      for (int i = 0; i < system.layout().n_xi; ++i) x[static_cast<std::size_t>(system.layout().xi + i)] += xi(rng);
      const auto [worst, worst_t] = jacobian_error(system, x, 0.3);
      const double limit = GetParam() == Jacobian::analytic ? 1e-4 : 1e-6;
      EXPECT_LT(worst, limit) << c->name();
      EXPECT_LT(worst_t, limit) << c->name();
    }
  }
}

INSTANTIATE_TEST_SUITE_P(Both, OdeJacobians, ::testing::Values(Jacobian::analytic, Jacobian::finite_difference),
                         [](const ::testing::TestParamInfo<Jacobian>& i) { return to_string(i.param); });

TEST(OdePlant, BothJacobiansGiveTheSameTrajectoryOnThePaperLoop) {
  // rosenbrock4 with either Jacobian: the Jacobian enters only the linear
  // solves, so the two runs are different integrations of the same ODE; at
  // rtol 1e-8 they agree to the tolerance's reach (1e-6 rad on the stiff
  // start, a hundred times rtol), and the analytic one needs no
  // right-hand sides for its Jacobian.
  const model::Parameters p;
  controller::OutputFeedbackGains gains;
  gains.L = 800.0;
  plant::Row end[2];
  SolverStats stats[2];
  for (int k = 0; k < 2; ++k) {
    OdeOptions o;
    o.jacobian = k == 0 ? Jacobian::analytic : Jacobian::finite_difference;
    OdePlant plant(p, o, std::make_unique<controller::OutputFeedback>(p, fivebar::testing::paper_final(), gains));
    plant.reset(fivebar::testing::paper_initial(), Vec2::Zero());
    ASSERT_EQ(plant.advance_to(0.05), PlantStatus::ok);
    end[k] = plant.sample();
    stats[k] = plant.stats();
  }
  EXPECT_TRUE(fivebar::testing::matrices_near(end[0].q, end[1].q, 1e-6));
  EXPECT_LT(stats[0].rhs_evals, stats[1].rhs_evals - 4 * stats[1].jacobian_evals);  // >= 4 state columns saved per Jacobian
  EXPECT_EQ(parse_jacobian("finite_difference"), Jacobian::finite_difference);
  EXPECT_THROW(parse_jacobian("numeric"), std::invalid_argument);
}

TEST(OdePlant, Rosenbrock4AgreesWithDopri5UnderATimeVaryingLaw) {
  // The swept torque makes the plant depend on t, so rosenbrock4's stages
  // weigh h df/dt by d_i; dopri5 needs no df/dt, an independent route. Both
  // at the same rtol 1e-8 (atol 1e-10) for 1 s: each meets ~rtol, so they
  // agree to a small multiple of it; 1e-7 rad (10 x rtol) is the bound.
  // Boost 1.74's d4 made rosenbrock4 of first order in t here
  // (ode/dense_stepper.cpp): 8.6e-6 rad off dopri5, in 4697 steps (459 now).
  OdeRun r[2];
  for (int k = 0; k < 2; ++k) {
    r[k] = run(make_options(k == 0 ? Stepper::rosenbrock4 : Stepper::dopri5, 1e-8), std::make_unique<SweptTorque>(),
               Vec2(110.0 * kDeg, 125.0 * kDeg), 1.0);
    ASSERT_EQ(r[k].status, PlantStatus::ok);
  }
  double gap = 0.0;
  for (std::size_t i = 0; i < r[0].samples.size(); ++i) gap = std::max(gap, (r[0].samples[i].q - r[1].samples[i].q).cwiseAbs().maxCoeff());
  std::printf("rosenbrock4 against dopri5 under a swept torque: %.2e rad, %ld and %ld steps\n", gap, r[0].stats.steps, r[1].stats.steps);
  EXPECT_LT(gap, 1e-7);
}

/// The compensator's closed loop linearised at the set point at rest, by
/// hand from (27), (30), (31): there u = D v + g cancels the robot to
/// ddq = v, so each joint is the 4-state linear system (e, de, z1hat, z2hat),
///   e' = de,  de' = v,  z1hat' = z2hat + L a (e - z1hat),
///   z2hat' = v + L^2 b (e - z1hat),  v = L^2 d1^2 z1hat - k2 (z2hat + L d1 z1hat).
double hand_fastest_pole(const controller::OutputFeedbackGains& g) {
  const double l = g.L, d1 = g.d1(), k2 = l * l + l * g.d2() + g.c1;
  const double v_z1 = l * l * d1 * d1 - k2 * l * d1, v_z2 = -k2;
  Eigen::Matrix4d a;
  a << 0, 1, 0, 0,  //
      0, 0, v_z1, v_z2,  //
      l * g.a, 0, -l * g.a, 1,  //
      l * l * g.b, 0, v_z1 - l * l * g.b, v_z2;
  return Eigen::EigenSolver<Eigen::Matrix4d>(a, false).eigenvalues().cwiseAbs().maxCoeff();
}

TEST(OdeStepperChoice, ReadsTheCompensatorsFastestPoleAndPicksByIt) {
  // fastest_pole (eigenvalues of the plant's analytic Jacobian) against the
  // hand linearisation; the controller's forward differences leave ~1e-8
  // relative, so 1e-6.
  const model::Parameters p;
  for (double l : {20.0, 800.0}) {
    controller::OutputFeedbackGains g;
    g.L = l;
    const controller::OutputFeedback c(p, fivebar::testing::paper_final(), g);
    const OdeSystem system(p, c);
    std::vector<double> x(static_cast<std::size_t>(system.layout().size));
    system.initial_state(fivebar::testing::paper_final(), Vec2::Zero(), x.data());
    const double pole = fastest_pole(system, 0.0, x.data());
    EXPECT_NEAR(pole, hand_fastest_pole(g), 1e-6 * hand_fastest_pole(g)) << "L = " << l;
    // L = 20: dopri5 needs ~pole / 3.3 steps per second, fewer than
    // rosenbrock4's; L = 800: it would need 2e5
    EXPECT_EQ(choose_stepper({pole}).stepper, l < 100.0 ? Stepper::dopri5 : Stepper::rosenbrock4) << "L = " << l;
  }
  EXPECT_EQ(choose_stepper({1.0, kExplicitPoleLimit * 1.01}).stepper, Stepper::rosenbrock4);  // the fastest decides
  EXPECT_EQ(choose_stepper({kExplicitPoleLimit}).stepper, Stepper::dopri5);
  EXPECT_THAT(choose_stepper({5e5}).reason, HasSubstr("5e+05 1/s > 3e+03 1/s: rosenbrock4"));
}

TEST(OdeStepperChoice, ThePlantResolvesAutoAtResetFromItsStart) {
  const model::Parameters p;
  OdeOptions o;
  o.stepper = Stepper::automatic;
  OdePlant free(p, o, std::make_unique<controller::NoTorque>());
  free.reset(fivebar::testing::paper_initial(), Vec2::Zero());
  EXPECT_EQ(free.options().stepper, Stepper::dopri5);
  controller::OutputFeedbackGains g;
  g.L = 800.0;
  OdePlant stiff(p, o, std::make_unique<controller::OutputFeedback>(p, fivebar::testing::paper_final(), g));
  stiff.reset(fivebar::testing::paper_initial(), Vec2::Zero());
  EXPECT_EQ(stiff.options().stepper, Stepper::rosenbrock4);
  EXPECT_EQ(parse_stepper("auto"), Stepper::automatic);
}

/// A PD law whose damping jumps from 2 to 2000 N m s at t = 0.2 s: not
/// stiff at the start, stiff after (fastest pole ~ Kd / D ~ 1e5 1/s).
class DampingStep final : public controller::Controller {
 public:
  std::string name() const override { return "damping_step"; }
  bool reads_velocity() const override { return true; }
  Vec2 torque(double t, std::span<const double> /*xi*/, const controller::Measurement& y) const override {
    const double kd = t < 0.2 ? 2.0 : 2000.0;
    return -20.0 * (y.q - fivebar::testing::paper_final()) - kd * y.dq;
  }
  std::unique_ptr<controller::Controller> clone() const override { return std::make_unique<DampingStep>(*this); }
};

TEST(OdeStepperChoice, AnAutomaticPlantSwitchesToRosenbrock4WhenTheLoopTurnsStiff) {
  // dopri5 from the start; after the jump its steps are set by stability,
  // and within one watch window (200 steps) the plant moves to rosenbrock4.
  // Against a run on rosenbrock4 throughout: the same ODE, so agreement to
  // the tolerance's reach (1e-6 rad at rtol 1e-8), in a small fraction of
  // the ~1e5 steps dopri5 would need for the remaining 0.8 s.
  const model::Parameters p;
  plant::Row end[2];
  SolverStats stats[2];
  std::string choice;
  for (int k = 0; k < 2; ++k) {
    OdeOptions o;
    o.stepper = k == 0 ? Stepper::automatic : Stepper::rosenbrock4;
    OdePlant plant(p, o, std::make_unique<DampingStep>());
    plant.reset(fivebar::testing::paper_initial(), Vec2::Zero());
    for (int i = 1; i <= 1000; ++i) ASSERT_EQ(plant.advance_to(i * 1e-3), PlantStatus::ok);
    end[k] = plant.sample();
    stats[k] = plant.stats();
    if (k == 0) {
      choice = plant.stepper_choice();
      EXPECT_EQ(plant.options().stepper, Stepper::rosenbrock4);
    }
  }
  std::printf("%s; steps %ld (rosenbrock4 throughout: %ld)\n", choice.c_str(), stats[0].steps, stats[1].steps);
  EXPECT_THAT(choice, HasSubstr(": dopri5; switched to rosenbrock4 at t = 0.2"));
  EXPECT_TRUE(fivebar::testing::matrices_near(end[0].q, end[1].q, 1e-6));
  EXPECT_LT(stats[0].steps, stats[1].steps + 2000);
}

}  // namespace
}  // namespace fivebar::ode
