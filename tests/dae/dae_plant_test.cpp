#include "dae/dae_plant.hpp"

#include <cmath>
#include <cstdio>

#include <Eigen/LU>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controller/baselines.hpp"
#include "controller/output_feedback.hpp"
#include "model/constraint.hpp"
#include "model/errors.hpp"
#include "model/serial_dynamics.hpp"
#include "support/configurations.hpp"
#include "support/test_controllers.hpp"

namespace fivebar::dae {
namespace {

using fivebar::testing::kDeg;
using ::testing::AllOf;
using ::testing::HasSubstr;

/// What a run measured, sampled every 1 ms.
struct RunSummary {
  double max_phi = 0;          ///< max |phi| [m]
  double max_dphi = 0;         ///< max |Phi_q dq'| [m/s]
  double max_energy_drift = 0; ///< max |E - E0| [J]
  double max_balance = 0;      ///< max |E - E0 - W| [J]
  double energy0 = 0;          ///< E(0) [J]
  plant::Row last;              ///< final sample
  SolverStats stats;
  PlantStatus status = PlantStatus::ok;
};

DaeOptions make_options(Formulation f, double rtol, double alpha = 0.0, double beta = 0.0) {
  DaeOptions o;
  o.formulation = f;
  o.rtol = rtol;
  o.atol = rtol * 1e-2;
  o.baumgarte_alpha = alpha;
  o.baumgarte_beta = beta;
  return o;
}

RunSummary run(const DaeOptions& o, std::unique_ptr<controller::Controller> c, const Vec2& q0, double t_end,
               const Vec2& dq0 = Vec2::Zero()) {
  const model::Parameters p;
  DaePlant plant(p, o, std::move(c));
  plant.reset(q0, dq0);
  RunSummary s;
  s.energy0 = plant.sample().energy;
  const int steps = static_cast<int>(std::lround(t_end / 1e-3));
  for (int k = 1; k <= steps; ++k) {
    s.status = plant.advance_to(k * 1e-3);
    const plant::Row x = plant.sample();
    s.max_phi = std::max(s.max_phi, x.phi.norm());
    s.max_dphi = std::max(s.max_dphi, x.dphi.norm());
    s.max_energy_drift = std::max(s.max_energy_drift, std::abs(x.energy - s.energy0));
    s.max_balance = std::max(s.max_balance, std::abs(x.energy - s.energy0 - x.work));
    s.last = x;
    if (s.status != PlantStatus::ok) break;
  }
  s.stats = plant.stats();
  return s;
}

RunSummary free_fall(const DaeOptions& o, double t_end = 0.5) {
  return run(o, std::make_unique<controller::NoTorque>(), fivebar::testing::paper_initial(), t_end);
}

TEST(DaePlant, FreeFallWithGglConservesEnergyAndStaysOnTheManifold) {
  const RunSummary s = free_fall(make_options(Formulation::ggl, 1e-10));
  std::printf("ggl free fall, rtol 1e-10: |dE|/E0 = %.2e, |phi| = %.2e m, |dphi| = %.2e m/s, %ld steps\n",
              s.max_energy_drift / std::abs(s.energy0), s.max_phi, s.max_dphi, s.stats.steps);
  // The bounds: a relative energy error of 1e-7 is 1000 x rtol, the
  // global-error growth expected over ~1000 steps; the position and velocity
  // constraints are enforced by the Newton iteration to ~rtol * scale.
  EXPECT_EQ(s.status, PlantStatus::ok);
  EXPECT_LT(s.max_energy_drift / std::abs(s.energy0), 1e-7);
  EXPECT_LT(s.max_phi, 1e-9);
  EXPECT_LT(s.max_dphi, 1e-8);
  EXPECT_NEAR(s.last.t, 0.5, 1e-12);
}

TEST(DaePlant, PlainIndex1DriftsMoreThanGglAndBaumgarteBoundsIt) {
  const double rtol = 1e-8;
  const RunSummary ggl = free_fall(make_options(Formulation::ggl, rtol), 1.0);
  const RunSummary plain = free_fall(make_options(Formulation::index1, rtol), 1.0);
  const RunSummary baum = free_fall(make_options(Formulation::index1, rtol, 20.0, 20.0), 1.0);
  std::printf("1 s free fall, rtol 1e-8, max |phi| [m]: ggl %.2e, index1 %.2e, index1+Baumgarte %.2e\n",
              ggl.max_phi, plain.max_phi, baum.max_phi);
  std::printf("                           max |dphi| [m/s]: ggl %.2e, index1 %.2e, index1+Baumgarte %.2e\n",
              ggl.max_dphi, plain.max_dphi, baum.max_dphi);
  // index1 integrates only the acceleration constraint: position drift grows
  // with the integration error, unchecked. ggl enforces phi itself.
  // Measured: phi 1.2e-7 vs 5.6e-10 m (210x), dphi 4.2e-7 vs 2.4e-8 m/s (18x);
  // ggl at Newton coefficient 0.02, index1 at IDA's 0.33 (docs/dae.md).
  EXPECT_EQ(plain.status, PlantStatus::ok);
  EXPECT_GT(plain.max_phi, 10.0 * ggl.max_phi);
  EXPECT_GT(plain.max_dphi, 3.0 * ggl.max_dphi);
  // Baumgarte feedback (alpha = beta = 20 1/s, critically damped) pulls the
  // drift back: smaller than the plain form's.
  EXPECT_LT(baum.max_phi, plain.max_phi);
  EXPECT_LT(baum.max_phi, 1e-6);
}

TEST(DaePlant, ConstantTorqueWorkEqualsEnergyGain) {
  const RunSummary s = run(make_options(Formulation::ggl, 1e-10),
                           std::make_unique<controller::ConstantTorque>(Vec2(0.3, -0.2)),
                           Vec2(120.0 * kDeg, 130.0 * kDeg), 0.5);
  std::printf("constant torque, ggl rtol 1e-10: max |E - E0 - W| = %.2e J, W(0.5) = %.4f J\n", s.max_balance,
              s.last.work);
  EXPECT_EQ(s.status, PlantStatus::ok);
  EXPECT_GT(std::abs(s.last.work), 1e-3);  // the torque did real work
  EXPECT_LT(s.max_balance, 1e-7);
}

TEST(DaePlant, TighterToleranceConvergesToTheReference) {
  const RunSummary ref = free_fall(make_options(Formulation::ggl, 1e-12));
  double previous = INFINITY;
  for (double rtol : {1e-6, 1e-8, 1e-10}) {
    const RunSummary s = free_fall(make_options(Formulation::ggl, rtol));
    const double err = (s.last.q - ref.last.q).cwiseAbs().maxCoeff();
    std::printf("ggl rtol %.0e: |q'(0.5) - q'_ref| = %.2e rad\n", rtol, err);
    EXPECT_LT(err, previous);
    EXPECT_LT(err, 1e3 * rtol);  // global error within ~1000 x rtol
    previous = err;
  }
}

TEST(DaePlant, TheAutomaticNewtonTestTakesFewerStepsThanIdasDefaultAtNoLargerError) {
  // At rtol 1e-8 the rule gives 1e-11 / 1e-8 -> 0.02 (clamped), against
  // IDA's own 0.33; docs/dae.md measured fewer steps with it (the likely
  // reason: less of Newton's remainder in BDF's error estimate). The
  // reference is rtol 1e-12, where the rule gives IDA's 0.33 itself.
  const RunSummary ref = free_fall(make_options(Formulation::ggl, 1e-12));
  DaeOptions idas = make_options(Formulation::ggl, 1e-8);
  idas.newton_coefficient = 0.33;
  const DaeOptions automatic = make_options(Formulation::ggl, 1e-8);
  ASSERT_DOUBLE_EQ(automatic.newton_coefficient_in_force(), 0.02);
  ASSERT_DOUBLE_EQ(make_options(Formulation::ggl, 1e-12).newton_coefficient_in_force(), 0.33);
  // index1 and index3 keep IDA's own coefficient at every rtol
  ASSERT_DOUBLE_EQ(make_options(Formulation::index1, 1e-8).newton_coefficient_in_force(), kIdaNewtonCoefficient);
  ASSERT_DOUBLE_EQ(make_options(Formulation::index3, 1e-8).newton_coefficient_in_force(), kIdaNewtonCoefficient);
  const RunSummary a = free_fall(idas);
  const RunSummary b = free_fall(automatic);
  const double err_a = (a.last.q - ref.last.q).cwiseAbs().maxCoeff();
  const double err_b = (b.last.q - ref.last.q).cwiseAbs().maxCoeff();
  std::printf("ggl free fall rtol 1e-8: Newton coefficient 0.33: %ld steps, error %.2e rad; 0.02: %ld steps, error %.2e rad\n",
              a.stats.steps, err_a, b.stats.steps, err_b);
  EXPECT_EQ(b.status, PlantStatus::ok);
  // docs/dae.md: 232 -> 153 steps measured; the test asks for 20 % fewer
  EXPECT_LT(static_cast<double>(b.stats.steps), 0.8 * static_cast<double>(a.stats.steps));
  // and an error no larger than IDA's default gives, both within the
  // global-error bound of TighterToleranceConvergesToTheReference
  EXPECT_LE(err_b, err_a);
  EXPECT_LT(err_b, 1e3 * 1e-8);
  // the closure still within the drift check's default limit, 10 x rtol
  EXPECT_LT(b.max_phi, 10.0 * 1e-8);
}

TEST(DaePlant, FormulationsAgreeAtTightTolerance) {
  const RunSummary ref = free_fall(make_options(Formulation::ggl, 1e-12));
  const RunSummary ggl = free_fall(make_options(Formulation::ggl, 1e-10));
  const RunSummary i1 = free_fall(make_options(Formulation::index1, 1e-10, 10.0, 10.0));
  const RunSummary i3 = free_fall(make_options(Formulation::index3, 1e-10));
  const RunSummary i3_tight = free_fall(make_options(Formulation::index3, 1e-12));
  auto gap = [&ref](const RunSummary& s) { return (s.last.q - ref.last.q).cwiseAbs().maxCoeff(); };
  std::printf("|q'(0.5) - ggl@1e-12| [rad]: ggl@1e-10 %.2e, index1@1e-10 %.2e, index3@1e-10 %.2e, index3@1e-12 %.2e\n",
              gap(ggl), gap(i1), gap(i3), gap(i3_tight));
  // ggl and index1 at rtol 1e-10: global error ~10 x rtol.
  EXPECT_LT(gap(ggl), 1e-8);
  EXPECT_LT(gap(i1), 1e-8);
  // index3 keeps v' and lambda out of the error test, so its error control
  // sees only q': at the same rtol it is measurably less accurate, and it
  // needs rtol 1e-12 to come within 1e-7 (measured ~1e-8, docs/dae.md).
  EXPECT_GT(gap(i3), 10.0 * gap(ggl));
  EXPECT_LT(gap(i3), 1e-6);
  EXPECT_LT(gap(i3_tight), 1e-7);
}

TEST(DaePlant, ControllerStateIsIntegratedWithThePlant) {
  // The test controller's state obeys xi' = -3 xi + sin(q - 1.7) + 0.1 dq; at
  // a tight tolerance its integral must satisfy that ODE sampled along the run
  // (checked through a trapezoidal sum of the sampled right-hand side).
  const model::Parameters p;
  DaePlant plant(p, make_options(Formulation::ggl, 1e-10),
                 std::make_unique<fivebar::testing::DynamicTestController>());
  plant.reset(fivebar::testing::paper_initial(), Vec2::Zero());
  auto rhs = [](const plant::Row& x, int i) {
    return -3.0 * x.xi[static_cast<std::size_t>(i)] + std::sin(x.q(i) - 1.7) + 0.1 * x.dq(i);
  };
  plant::Row prev = plant.sample();
  Vec2 integral(prev.xi[0], prev.xi[1]);
  const double dt = 1e-4;
  for (int k = 1; k <= 2000; ++k) {
    ASSERT_EQ(plant.advance_to(k * dt), PlantStatus::ok);
    const plant::Row x = plant.sample();
    for (int i = 0; i < 2; ++i) integral(i) += 0.5 * dt * (rhs(prev, i) + rhs(x, i));
    prev = x;
  }
  // trapezoidal error ~ T dt^2 |xi'''| / 12 ~ 0.2 * 1e-8 * 10 / 12 ~ 2e-9
  EXPECT_NEAR(prev.xi[0], integral(0), 1e-8);
  EXPECT_NEAR(prev.xi[1], integral(1), 1e-8);
}

TEST(DaePlant, StopsWithSingularStatusWhenTheLinksStretch) {
  // Torques that spread the elbows apart drive links 3 and 4 to collinear.
  const RunSummary s = run(make_options(Formulation::ggl, 1e-8),
                           std::make_unique<controller::ConstantTorque>(Vec2(2.0, -2.0)),
                           fivebar::testing::paper_initial(), 2.0);
  ASSERT_EQ(s.status, PlantStatus::singular);
  std::printf("stretching torque: singular at t = %.6f s, margin %.3e\n", s.last.t, s.last.margin);
  EXPECT_LT(s.last.t, 2.0);
  // IDA's root finder locates the crossing to ~rtol: the margin at the stop
  // is the threshold (1e-2) to within 1e-6.
  EXPECT_NEAR(s.last.margin, model::Parameters{}.singularity_threshold, 1e-6);
  EXPECT_TRUE(s.last.q.allFinite());
}

TEST(DaePlant, MultipliersMatchAKktSolveAtTheSampledState) {
  // Independent route to lambda: at a sampled (q', dq', u), solve
  //   [D' -Phi_q^T; Phi_q 0] [ddq'; lambda] = [u' - C' dq' - g'; -gamma]
  // and compare. lambda is outside the error test and the samples are IDA's
  // interpolants between steps, so the two agree only to the interpolation
  // error of the output: measured 1e-9 to 4e-7 N on ~1 N at rtol 1e-10.
  const model::Parameters p;
  for (Formulation f : {Formulation::ggl, Formulation::index1}) {
    DaePlant plant(p, make_options(f, 1e-10), std::make_unique<controller::ConstantTorque>(Vec2(0.3, -0.2)));
    plant.reset(fivebar::testing::paper_initial(), Vec2(0.5, -0.5));
    for (double t : {0.1, 0.2, 0.3}) {
      ASSERT_EQ(plant.advance_to(t), PlantStatus::ok);
      const plant::Row x = plant.sample();
      Eigen::Matrix<double, 6, 6> kkt = Eigen::Matrix<double, 6, 6>::Zero();
      kkt.topLeftCorner<4, 4>() = model::calc_serial_mass_matrix(p, x.q);
      kkt.topRightCorner<4, 2>() = -model::calc_constraint_jacobian(p, x.q).transpose();
      kkt.bottomLeftCorner<2, 4>() = model::calc_constraint_jacobian(p, x.q);
      Eigen::Matrix<double, 6, 1> rhs;
      rhs.head<4>() = Vec4(x.u(0), x.u(1), 0, 0) - model::calc_serial_coriolis_torque(p, x.q, x.dq) -
                      model::calc_serial_gravity(p, x.q);
      rhs.tail<2>() = -model::calc_constraint_bias(p, x.q, x.dq);
      const Vec2 lambda = kkt.partialPivLu().solve(rhs).tail<2>();
      std::printf("%s t = %.1f: lambda = (%.6f, %.6f), KKT gap %.2e\n", to_string(f).c_str(), t, x.lambda(0),
                  x.lambda(1), (x.lambda - lambda).norm());
      EXPECT_LT((x.lambda - lambda).norm(), 1e-6 * std::max(1.0, lambda.norm()));
    }
  }
}

TEST(DaePlant, RefusesAnUnassemblableStart) {
  DaePlant plant(model::Parameters{}, DaeOptions{}, std::make_unique<controller::NoTorque>());
  EXPECT_THROW(plant.reset(Vec2(180.0 * kDeg, 0.0), Vec2::Zero()), model::AssemblyError);
}

TEST(DaePlant, RefusesAStartOnTheSingularity) {
  model::Parameters p;
  p.singularity_threshold = 0.9;  // q^i (margin 0.69) is now inside the guard band
  DaePlant plant(p, DaeOptions{}, std::make_unique<controller::NoTorque>());
  EXPECT_THROW(plant.reset(fivebar::testing::paper_initial(), Vec2::Zero()), model::SingularityError);
}

TEST(DaePlant, RejectsNonPositiveTolerance) {
  DaeOptions o;
  o.rtol = 0.0;
  EXPECT_THAT([&] { DaePlant(model::Parameters{}, o, std::make_unique<controller::NoTorque>()); },
              ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("DaeOptions::rtol = 0")));
}

TEST(DaePlant, RejectsANewtonCoefficientOutsideZeroToOne) {
  for (double c : {-0.1, 1.5, static_cast<double>(NAN)}) {
    DaeOptions o;
    o.newton_coefficient = c;
    EXPECT_THAT([&] { DaePlant(model::Parameters{}, o, std::make_unique<controller::NoTorque>()); },
                ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("DaeOptions::newton_coefficient")));
  }
  DaeOptions given;
  given.newton_coefficient = 1.0;  // the top of the range is accepted and used as given
  EXPECT_NO_THROW(given.validate());
  EXPECT_DOUBLE_EQ(given.newton_coefficient_in_force(), 1.0);
}

TEST(DaePlant, TooManyStepsIsASolverErrorWithTimeAndState) {
  DaeOptions o;
  o.max_steps = 5;
  DaePlant plant(model::Parameters{}, o, std::make_unique<controller::NoTorque>());
  plant.reset(fivebar::testing::paper_initial(), Vec2::Zero());
  try {
    plant.advance_to(1.0);
    FAIL() << "expected a SolverError";
  } catch (const SolverError& e) {
    EXPECT_EQ(e.flag_name(), "IDA_TOO_MUCH_WORK");
    EXPECT_GT(e.time(), 0.0);
    EXPECT_LT(e.time(), 1.0);
    EXPECT_EQ(e.last_state().size(), static_cast<std::size_t>(plant.system().layout().size));
    EXPECT_THAT(e.what(), HasSubstr("failed at t = "));
  }
}

std::unique_ptr<DaePlant> index3_compensator(double L) {
  const model::Parameters p;
  controller::OutputFeedbackGains g;
  g.L = L;
  DaeOptions o;
  o.formulation = Formulation::index3;
  return std::make_unique<DaePlant>(p, o, std::make_unique<controller::OutputFeedback>(p, fivebar::testing::paper_final(), g));
}

TEST(DaePlantIndex3, ThePaperStartAtL20RunsFromAFirstStepAboveTheRoundOffFloor) {
  // The accurate first step here (2.2e-10 s) is below the floor (3.4e-10 s):
  // started there, IDA failed at t = 0 with IDA_CONV_FAIL. Lifted to 10
  // floors it runs through the stiff start.
  const auto plant = index3_compensator(20.0);
  plant->reset(fivebar::testing::paper_initial(), Vec2::Zero());
  EXPECT_EQ(plant->advance_to(0.02), PlantStatus::ok);
  EXPECT_GT(plant->stats().steps, 50);
}

TEST(DaePlantIndex3, ThePaperStartAtL800IsRefusedWithTheNumbers) {
  // Its accurate first step (1.1e-14 s) is 3e4 times below the floor: the
  // refusal comes from reset, before a step, and says why.
  const auto plant = index3_compensator(800.0);
  EXPECT_THAT([&] { plant->reset(fivebar::testing::paper_initial(), Vec2::Zero()); },
              ::testing::ThrowsMessage<std::invalid_argument>(
                  AllOf(HasSubstr("index3 cannot start"), HasSubstr("round-off floor h3 ="), HasSubstr("use ggl"))));
}

}  // namespace
}  // namespace fivebar::dae
