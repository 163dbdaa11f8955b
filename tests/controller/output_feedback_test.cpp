#include "controller/output_feedback.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <random>

#include <Eigen/Cholesky>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controller/baselines.hpp"
#include "controller/saturation.hpp"
#include "controller/sensitivities.hpp"
#include "model/errors.hpp"
#include "model/kinematics.hpp"
#include "model/reduced_dynamics.hpp"
#include "support/configurations.hpp"
#include "support/eigen_compare.hpp"

namespace fivebar::controller {
namespace {

using fivebar::testing::matrices_near;
using ::testing::HasSubstr;

OutputFeedback make(double L, ControlLaw law = ControlLaw::first_line) {
  OutputFeedbackGains g;
  g.L = L;
  g.a = 2.5;
  g.b = 1.5;
  g.c1 = 0.7;
  OutputFeedbackOptions o;
  o.law = law;
  return OutputFeedback(model::Parameters{}, fivebar::testing::paper_final(), g, o);
}

TEST(OutputFeedback, FirstLineOf31ExpandsAsTheErratumStates) {
  // the control law as docs/controller.md states it (the erratum's first line): v = -L d1 (L^2 + L (d2 - d1) + c1) z1hat - (L^2 + L d2 + c1) z2hat,
  // a second derivation of the same law. Round-off ~10 eps |v| with |v| ~ L^3.
  std::mt19937 rng(5u);
  std::uniform_real_distribution<double> x(-1.0, 1.0);
  for (double L : {20.0, 800.0}) {
    const OutputFeedback c = make(L);
    const double d1 = c.gains().d1(), d2 = c.gains().d2(), c1 = c.gains().c1;
    for (int i = 0; i < 20; ++i) {
      const Vec2 z1hat(x(rng), x(rng)), z2hat(x(rng), x(rng));
      const Vec2 expected = -L * d1 * (L * L + L * (d2 - d1) + c1) * z1hat - (L * L + L * d2 + c1) * z2hat;
      EXPECT_TRUE(matrices_near(c.calc_v(z1hat, z2hat), expected, 1e-14 * L * L * L * 100));
    }
  }
}

TEST(OutputFeedback, PrintedSecondLineFeedsPositionBackWithTheWrongSign) {
  const Vec2 z1hat(0.1, -0.2);
  const Vec2 v_first = make(20.0).calc_v(z1hat, Vec2::Zero());
  const Vec2 v_printed = make(20.0, ControlLaw::printed_second_line).calc_v(z1hat, Vec2::Zero());
  EXPECT_LT(v_first.dot(z1hat), 0.0);   // restoring
  EXPECT_GT(v_printed.dot(z1hat), 0.0); // destabilising
}

TEST(OutputFeedback, TorqueIsReducedInertiaTimesVPlusGravity) {
  const OutputFeedback c = make(20.0);
  const model::Parameters p;
  const std::vector<double> xi = {0.1, -0.05, 0.3, 0.2};
  Measurement y;
  y.q = Vec2(1.8, 2.0);
  const Vec2 v = c.calc_v(Vec2(xi[0], xi[1]), Vec2(xi[2], xi[3]));
  const Vec2 expected = model::calc_reduced_mass_matrix(p, y.q) * v + model::calc_reduced_gravity(p, y.q);
  EXPECT_TRUE(matrices_near(c.torque(0.0, xi, y), expected, 1e-9));
}

TEST(OutputFeedback, ObserverFollowsEquation27) {
  const OutputFeedback c = make(20.0);
  const std::vector<double> xi = {0.1, -0.05, 0.3, 0.2};
  Measurement y;
  y.q = fivebar::testing::paper_final() + Vec2(0.12, -0.04);  // z1 = (0.12, -0.04)
  std::vector<double> dxi(4);
  c.derivative(0.0, xi, y, dxi);
  const Vec2 z1(0.12, -0.04), z1hat(0.1, -0.05), z2hat(0.3, 0.2);
  const double L = 20.0, a = 2.5, b = 1.5;
  const Vec2 dz1 = z2hat + L * a * (z1 - z1hat);
  const Vec2 dz2 = c.calc_v(z1hat, z2hat) + L * L * b * (z1 - z1hat);
  EXPECT_NEAR(dxi[0], dz1(0), 1e-12);
  EXPECT_NEAR(dxi[1], dz1(1), 1e-12);
  EXPECT_NEAR(dxi[2], dz2(0), 1e-9);
  EXPECT_NEAR(dxi[3], dz2(1), 1e-9);
}

TEST(OutputFeedback, ObserverStartsAtTheMeasuredErrorAndAtRest) {
  const OutputFeedback c = make(20.0);
  Measurement y0;
  y0.q = fivebar::testing::paper_initial();
  std::vector<double> xi(4);
  c.initial_state(y0, xi);
  const Vec2 z1 = y0.q - fivebar::testing::paper_final();
  EXPECT_DOUBLE_EQ(xi[0], z1(0));
  EXPECT_DOUBLE_EQ(xi[1], z1(1));
  EXPECT_EQ(xi[2], 0.0);
  EXPECT_EQ(xi[3], 0.0);
}

TEST(OutputFeedback, AppliedObserverInputIsWhatTheSaturatedTorqueProduces) {
  OutputFeedbackGains g;
  OutputFeedbackOptions o;
  o.torque_limit = Vec2(5.0, 5.0);
  o.observer_input = ObserverInput::applied;
  const OutputFeedback c(model::Parameters{}, fivebar::testing::paper_final(), g, o);
  const model::Parameters p;
  const std::vector<double> xi = {-1.0, -1.0, 0.0, 0.0};  // far from the set point: saturates
  Measurement y;
  y.q = fivebar::testing::paper_initial();
  std::vector<double> dxi(4);
  c.derivative(0.0, xi, y, dxi);
  const Vec2 u_sat = saturate(c.torque(0.0, xi, y), Vec2(5.0, 5.0));
  const Vec2 v_applied = model::calc_reduced_mass_matrix(p, y.q).llt().solve(u_sat - model::calc_reduced_gravity(p, y.q));
  const Vec2 innovation = (y.q - fivebar::testing::paper_final()) - Vec2(-1.0, -1.0);
  EXPECT_NEAR(dxi[2], v_applied(0) + g.L * g.L * g.b * innovation(0), 1e-9);
  EXPECT_NEAR(dxi[3], v_applied(1) + g.L * g.L * g.b * innovation(1), 1e-9);
}

/// z = (q, dq, xi) as one vector, and back.
struct ZPoint {
  Measurement y;
  std::vector<double> xi;
  double& at(int j) { return j < 2 ? y.q(j) : j < 4 ? y.dq(j - 2) : xi[static_cast<std::size_t>(j - 4)]; }
};

TEST(OutputFeedback, ItsJacobianMatchesCentralDifferencesOfTheLaw) {
  // The independent route: central differences of torque() and derivative()
  // themselves, step h = 1e-6 max(1, |z_j|): round-off ~eps / h = 2e-10 of
  // the output's scale; truncation h^2 |d3u/dq3| / 6, large where D(q)
  // curves strongly near margins of 0.1 (at h = 1e-4 and 1e-5 the q columns
  // missed by up to 7e-4 and 7e-6 of the scale, falling as h^2: the
  // differences' error, not the closed form's). The closed form must agree
  // to 1e-8 of the scale in every column.
  std::mt19937 rng(17u);
  std::uniform_real_distribution<double> x(-1.0, 1.0);
  const auto states = fivebar::testing::sample_states(25);
  for (double L : {20.0, 800.0}) {
    for (ControlLaw law : {ControlLaw::first_line, ControlLaw::printed_second_line}) {
      const OutputFeedback c = make(L, law);
      Eigen::MatrixXd du_dz(2, 8), df_dz(4, 8);
      for (const auto& state : states) {
        ZPoint z{{state.q, Vec2::Zero()}, {0.3 * x(rng), 0.3 * x(rng), 5.0 * x(rng), 5.0 * x(rng)}};
        const std::optional<Vec2> u = c.jacobian(0.0, z.xi, z.y, du_dz, df_dz);
        ASSERT_TRUE(u.has_value());
        EXPECT_TRUE(matrices_near(*u, c.torque(0.0, z.xi, z.y), 0.0));  // the same value, bit for bit
        std::vector<double> f(4), fp(4), fm(4);
        c.derivative(0.0, z.xi, z.y, f);
        const double u_scale = std::max(1.0, u->cwiseAbs().maxCoeff());
        const double f_scale = std::max(1.0, Eigen::Map<const Eigen::Vector4d>(f.data()).cwiseAbs().maxCoeff());
        for (int j = 0; j < 8; ++j) {
          const double saved = z.at(j);
          const double h = 1e-6 * std::max(1.0, std::abs(saved));
          z.at(j) = saved + h;
          const Vec2 up = c.torque(0.0, z.xi, z.y);
          c.derivative(0.0, z.xi, z.y, fp);
          z.at(j) = saved - h;
          const Vec2 um = c.torque(0.0, z.xi, z.y);
          c.derivative(0.0, z.xi, z.y, fm);
          z.at(j) = saved;
          const double step = std::max(1.0, std::abs(saved));  // the column's change over a step of its scale
          const Vec2 du = (up - um) / (2.0 * h);
          const double tol_u = 1e-8 * u_scale;
          EXPECT_LT((du_dz.col(j) - du).cwiseAbs().maxCoeff() * step, tol_u) << "L " << L << " du/dz column " << j;
          for (int i = 0; i < 4; ++i) {
            const double dfi = (fp[static_cast<std::size_t>(i)] - fm[static_cast<std::size_t>(i)]) / (2.0 * h);
            EXPECT_LT(std::abs(df_dz(i, j) - dfi) * step, 1e-8 * f_scale) << "L " << L << " df/dz (" << i << ", " << j << ")";
          }
        }
      }
    }
  }
}

TEST(OutputFeedback, ThePlantsSensitivitiesAreItsOwnJacobian) {
  const OutputFeedback c = make(800.0);
  Measurement y;
  y.q = fivebar::testing::paper_initial();
  const std::vector<double> xi = {0.1, -0.05, 0.3, 0.2};
  Eigen::MatrixXd du_dz(2, 8), df_dz(4, 8);
  const Vec2 u = *c.jacobian(0.0, xi, y, du_dz, df_dz);
  Sensitivities s(4);
  EXPECT_TRUE(matrices_near(s.evaluate(c, 0.0, xi, y), u, 0.0));
  EXPECT_TRUE(matrices_near(s.du_dz(), du_dz, 0.0));
  EXPECT_TRUE(matrices_near(s.df_dz(), df_dz, 0.0));
}

TEST(OutputFeedback, TheAppliedObserverInputLeavesItsJacobianToDifferences) {
  // v then depends on the saturation: no closed form, the plants difference
  OutputFeedbackGains g;
  OutputFeedbackOptions o;
  o.observer_input = ObserverInput::applied;
  o.torque_limit = Vec2(50.0, 50.0);
  const OutputFeedback c(model::Parameters{}, fivebar::testing::paper_final(), g, o);
  Eigen::MatrixXd du_dz(2, 8), df_dz(4, 8);
  Measurement y;
  y.q = fivebar::testing::paper_initial();
  const std::vector<double> xi = {0.1, -0.05, 0.3, 0.2};
  EXPECT_FALSE(c.jacobian(0.0, xi, y, du_dz, df_dz).has_value());
}

TEST(OutputFeedback, EvaluatesALittlePastTheRobotsSingularityThreshold) {
  // A plant stops at the crossing of the threshold, which may lie a rounding
  // error past it; the row there needs the torque. Here a state well past
  // (margin between 0.1 and 0.9 of the threshold): the model refuses it, the
  // law evaluates it, as D v + g at the relaxed threshold.
  const model::Parameters p;
  const Vec2 q_past = fivebar::testing::state_past_threshold(p);
  ASSERT_FALSE(q_past.isZero());
  EXPECT_THROW(model::calc_reduced_mass_matrix(p, q_past), model::SingularityError);
  const OutputFeedback c = make(800.0);
  const std::vector<double> xi = {0.1, -0.05, 0.3, 0.2};
  Measurement y;
  y.q = q_past;
  model::Parameters relaxed = p;
  relaxed.singularity_threshold = model::kRelaxedSingularityThreshold;
  const Vec2 v = c.calc_v(Vec2(xi[0], xi[1]), Vec2(xi[2], xi[3]));
  const Vec2 expected = model::calc_reduced_mass_matrix(relaxed, q_past) * v + model::calc_reduced_gravity(relaxed, q_past);
  EXPECT_TRUE(matrices_near(c.torque(0.0, xi, y), expected, 1e-12 * expected.norm()));
}

// PD + gravity and its filtered variant likewise: g(q) at a state past the
// threshold, where the model refuses it, as the relaxed threshold gives it.
TEST(PdGravity, EvaluatesALittlePastTheRobotsSingularityThreshold) {
  const model::Parameters p;
  const Vec2 q_past = fivebar::testing::state_past_threshold(p);
  ASSERT_FALSE(q_past.isZero());
  EXPECT_THROW(model::calc_reduced_gravity(p, q_past), model::SingularityError);
  model::Parameters relaxed = p;
  relaxed.singularity_threshold = model::kRelaxedSingularityThreshold;
  const Vec2 g = model::calc_reduced_gravity(relaxed, q_past);
  PdGravityGains gains;
  gains.kp = Vec2(20.0, 20.0);
  gains.kd = Vec2(2.0, 2.0);
  const Vec2 qd = fivebar::testing::paper_final();
  Measurement y;
  y.q = q_past;
  y.dq = Vec2(0.5, -0.25);
  const PdGravity pd(p, qd, gains);
  EXPECT_TRUE(matrices_near(pd.torque(0.0, {}, y), Vec2(-gains.kp.cwiseProduct(q_past - qd) - gains.kd.cwiseProduct(y.dq) + g), 1e-12 * g.norm()));
  const PdFiltered filtered(p, qd, gains, 0.01);
  const std::vector<double> xi = {q_past(0), q_past(1)};  // filtered velocity 0
  EXPECT_TRUE(matrices_near(filtered.torque(0.0, xi, y), Vec2(-gains.kp.cwiseProduct(q_past - qd) + g), 1e-12 * g.norm()));
}

// The ODE plant hands the controller its own D(q) and g(q) (computed at the
// state's dq; D and g do not depend on it). The law must give the same
// torque, derivative and Jacobian bit for bit with them, read them only for
// its own model at the same q, and otherwise compute its own.
TEST(OutputFeedback, ReadsThePlantsModelTermsOnlyForItsOwnModelAtTheSameQ) {
  model::Parameters relaxed;  // what the ODE plant's right-hand side evaluates with
  relaxed.singularity_threshold = model::kRelaxedSingularityThreshold;
  OutputFeedbackOptions applied;
  applied.observer_input = ObserverInput::applied;
  applied.torque_limit = Vec2(40.0, 40.0);
  const OutputFeedback laws[] = {make(800.0), OutputFeedback(model::Parameters{}, fivebar::testing::paper_final(), {}, applied)};
  const std::vector<double> xi = {0.1, -0.05, 0.3, 0.2};
  for (const fivebar::testing::Sample& st : fivebar::testing::sample_states(20)) {
    model::ReducedTerms terms;
    model::calc_reduced_terms(relaxed, st.q, st.dq, &terms, model::PassiveAngles::skipped);
    Measurement own, hinted;
    own.q = hinted.q = st.q;
    hinted.plant_terms = &terms;
    hinted.plant_params = &relaxed;
    for (const OutputFeedback& c : laws) {
      EXPECT_EQ(c.torque(0.0, xi, hinted), c.torque(0.0, xi, own));
      std::vector<double> d_own(4), d_hinted(4);
      c.derivative(0.0, xi, own, d_own);
      c.derivative(0.0, xi, hinted, d_hinted);
      EXPECT_EQ(d_hinted, d_own);
    }
    Eigen::MatrixXd a(2, 8), b(4, 8), a_h(2, 8), b_h(4, 8);
    EXPECT_EQ(*laws[0].jacobian(0.0, xi, hinted, a_h, b_h), *laws[0].jacobian(0.0, xi, own, a, b));
    EXPECT_EQ(a_h, a);
    EXPECT_EQ(b_h, b);

    // read when they are the law's own: altered terms change the torque ...
    model::ReducedTerms altered = terms;
    altered.mass *= 2.0;
    altered.gravity *= 2.0;
    hinted.plant_terms = &altered;
    EXPECT_NE(laws[0].torque(0.0, xi, hinted), laws[0].torque(0.0, xi, own));
    // ... and ignored for another model (a perturbed plant) or another q
    model::Parameters heavier = relaxed;
    heavier.links[2].mass *= 1.1;
    hinted.plant_params = &heavier;
    EXPECT_EQ(laws[0].torque(0.0, xi, hinted), laws[0].torque(0.0, xi, own));
    hinted.plant_params = &relaxed;
    Measurement moved = hinted;
    moved.q(0) += 1e-9;
    Measurement moved_own;
    moved_own.q = moved.q;
    EXPECT_EQ(laws[0].torque(0.0, xi, moved), laws[0].torque(0.0, xi, moved_own));
    // the finite-difference route moves q: it must not carry the terms along
    Sensitivities s(4, false), s_own(4, false);
    EXPECT_EQ(s.evaluate(laws[0], 0.0, xi, moved), s_own.evaluate(laws[0], 0.0, xi, moved_own));
    EXPECT_EQ(s.du_dz(), s_own.du_dz());
  }
}

TEST(OutputFeedback, RejectsBadGainsByName) {
  OutputFeedbackGains g;
  g.L = 0.5;
  EXPECT_THAT([&] { g.validate(); }, ::testing::ThrowsMessage<std::invalid_argument>(HasSubstr("OutputFeedbackGains::L = 0.5")));
  g = OutputFeedbackGains{};
  g.b = 0.0;
  EXPECT_THROW(g.validate(), std::invalid_argument);
  OutputFeedbackOptions o;
  o.observer_input = ObserverInput::applied;  // without a limit
  EXPECT_THROW(OutputFeedback(model::Parameters{}, Vec2::Zero(), OutputFeedbackGains{}, o), std::invalid_argument);
}

TEST(Saturation, ClampsEachJointAndKeepsTheInnerState) {
  EXPECT_TRUE(matrices_near(saturate(Vec2(7.0, -9.0), Vec2(5.0, 4.0)), Vec2(5.0, -4.0), 0.0));
  EXPECT_TRUE(matrices_near(saturate(Vec2(1.0, -2.0), Vec2(5.0, 4.0)), Vec2(1.0, -2.0), 0.0));
  const SaturatedController s(std::make_unique<OutputFeedback>(make(20.0)), Vec2(5.0, 5.0));
  EXPECT_EQ(s.state_size(), 4);
  EXPECT_EQ(s.state_name(2), "z2hat_1");
  EXPECT_THROW(SaturatedController(std::make_unique<NoTorque>(), Vec2(0.0, 1.0)), std::invalid_argument);
}

}  // namespace
}  // namespace fivebar::controller
