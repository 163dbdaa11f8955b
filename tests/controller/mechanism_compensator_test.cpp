/// The paper's compensator and gain design on a general mechanism
/// (controller/mechanism_compensator.hpp), each against a route of its own:
/// the five-bar's closed-form law and plant (output_feedback.hpp, the
/// five-bar's ODE plant), the five-bar's closed-form k_phi, and for one
/// degree of freedom the identity C(q, dq) dq = 1/2 D'(q) dq^2 of Lagrange's
/// equations, differenced.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "controller/gain_design.hpp"
#include "controller/mechanism_compensator.hpp"
#include "controller/output_feedback.hpp"
#include "dae/mechanism_dae.hpp"
#include "model/five_bar_mechanism.hpp"
#include "model/kinematics.hpp"
#include "model/planar_linkage.hpp"
#include "ode/mechanism_ode.hpp"
#include "support/closed_loop.hpp"
#include "support/configurations.hpp"
#include "validation/mechanism_file.hpp"

namespace fivebar::controller {
namespace {

using model::VecX;
using testing::kDeg;

OutputFeedbackGains gains_with(double L) {
  OutputFeedbackGains g;
  g.L = L;
  return g;
}

VecX full(const Vec4& q) { return VecX(q); }

TEST(MechanismCompensator, GivesTheFiveBarLawsInputsAndObserverRatesOnItsLinkage) {
  // the linkage's rho^T M rho and rho^T h(q, 0) against the closed forms'
  // D and g, through the whole law: u = D v + g with v of order L^2 |z|;
  // the two routes' terms agree to round-off (1e-12), u to 1e-10 of its size
  const model::Parameters p;
  const model::PlanarLinkage linkage(model::make_five_bar_linkage(p));
  const Vec2 qd = testing::paper_final();
  const OutputFeedbackGains g = gains_with(800.0);
  MechanismCompensator law(linkage, VecX(qd), g);
  const OutputFeedback closed(p, qd, g);
  ASSERT_EQ(law.state_size(), 4);
  EXPECT_EQ(law.state_name(0), "z1hat_q1");
  EXPECT_EQ(law.state_name(3), "z2hat_q2");
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> spread(-0.2, 0.2);
  int checked = 0;
  for (const testing::Sample& s : testing::sample_states(50)) {
    const VecX q = full(model::calc_sigma(p, s.q));
    VecX v = VecX::Zero(4);
    VecX xi(4);
    for (int i = 0; i < 4; ++i) xi(i) = spread(rng);
    VecX u(2), dxi(4);
    law.input(0.0, xi, q, v, &u);
    law.derivative(0.0, xi, q, v, &dxi);
    Measurement y;
    y.q = s.q;
    const std::span<const double> xs(xi.data(), 4);
    const Vec2 u_closed = closed.torque(0.0, xs, y);
    double dxi_closed[4];
    closed.derivative(0.0, xs, y, std::span<double>(dxi_closed, 4));
    const double u_scale = u_closed.cwiseAbs().maxCoeff();
    EXPECT_NEAR(u(0), u_closed(0), 1e-10 * u_scale) << s.q.transpose();
    EXPECT_NEAR(u(1), u_closed(1), 1e-10 * u_scale) << s.q.transpose();
    for (int i = 0; i < 4; ++i) EXPECT_NEAR(dxi(i), dxi_closed[i], 1e-12 * std::max(1.0, std::abs(dxi_closed[i])));
    ++checked;
  }
  EXPECT_EQ(checked, 50);
}

TEST(MechanismCompensator, RemembersItsLastInputOnlyForTheSameStateAndCoordinates) {
  // u depends on xi and q alone: asked again at both it gives its last value;
  // a change of either (xi only, q only) is computed afresh, as a new law would
  const model::Parameters p;
  const model::PlanarLinkage linkage(model::make_five_bar_linkage(p));
  MechanismCompensator law(linkage, VecX(testing::paper_final()), gains_with(20.0));
  const VecX q = full(model::calc_sigma(p, Vec2(1.6, 1.8)));
  const VecX q2 = full(model::calc_sigma(p, Vec2(1.5, 1.8)));
  VecX xi(4), xi2(4), v = VecX::Zero(4), u(2), again(2), fresh(2);
  xi << 0.1, -0.2, 0.3, 0.05;
  xi2 << 0.1, -0.2, 0.3, 0.06;
  law.input(0.0, xi, q, v, &u);
  law.input(0.0, xi, q, VecX::Ones(4), &again);  // v is not read
  EXPECT_EQ(again, u);
  for (const auto& [x, at] : {std::pair{xi2, q}, {xi2, q2}, {xi, q2}}) {
    law.input(0.0, x, at, v, &again);
    MechanismCompensator(linkage, VecX(testing::paper_final()), gains_with(20.0)).input(0.0, x, at, v, &fresh);
    EXPECT_EQ(again, fresh);
    EXPECT_NE(again, u);
  }
}

TEST(MechanismCompensator, ReadsOnlyTheMeasuredCoordinates) {
  // output feedback: the plant's dependent coordinates only pick the branch;
  // moved off the closure by 1e-3 rad the input is the same to round-off
  const model::Parameters p;
  const model::PlanarLinkage linkage(model::make_five_bar_linkage(p));
  MechanismCompensator law(linkage, VecX(testing::paper_final()), gains_with(20.0));
  const VecX q = full(model::calc_sigma(p, testing::paper_initial()));
  Vec4 moved = model::calc_sigma(p, testing::paper_initial());
  moved(2) += 1e-3;
  moved(3) -= 1e-3;
  const VecX off = full(moved);
  const VecX xi = VecX::Constant(4, 0.1), v = VecX::Zero(4);
  VecX u(2), u_off(2);
  law.input(0.0, xi, q, v, &u);
  law.input(0.0, xi, off, v, &u_off);
  EXPECT_NEAR((u - u_off).cwiseAbs().maxCoeff(), 0.0, 1e-12 * u.cwiseAbs().maxCoeff());
}

TEST(MechanismCompensator, OnTheLinkageFollowsTheFiveBarsOwnClosedLoop) {
  // the paper's move (90, 100) -> (150, 160) deg at L = 20: the five-bar's
  // own ODE plant under its closed-form compensator against the linkage's
  // general plants under the mechanism compensator, all at rtol 1e-8. Two
  // independent integrations of a contracting loop, each within about
  // 100 rtol of its scale: they agree within 2e-6 rad on the angles and
  // 2e-6 of the observer states' largest value, every 1 ms (measured 1.8e-7
  // and 7.4e-8).
  const model::Parameters p;
  const model::PlanarLinkage linkage(model::make_five_bar_linkage(p));
  const Vec2 qd = testing::paper_final();
  const OutputFeedbackGains g = gains_with(20.0);
  const testing::LoopRun closed = testing::run_loop(testing::PlantKind::ode, OutputFeedback(p, qd, g), testing::paper_initial(), 0.4);
  ASSERT_EQ(closed.status, plant::Status::ok);
  const MechanismCompensator law(linkage, VecX(qd), g);
  const VecX q0 = full(model::calc_sigma(p, testing::paper_initial()));
  const VecX v0 = VecX::Zero(4);
  ode::MechanismOdeOptions oo;
  oo.stepper = ode::DenseStepperKind::rosenbrock4;
  ode::MechanismOde ode(linkage, oo, &law);
  dae::MechanismDae dae(linkage, {}, &law);
  ode.reset(0.0, q0, v0);
  dae.reset(0.0, q0, v0);
  double worst_q = 0.0, worst_xi = 0.0, xi_scale = 0.0;
  for (const testing::LoopSample& s : closed.samples) {
    for (const double x : s.xi) xi_scale = std::max(xi_scale, std::abs(x));
    if (s.t == 0.0) continue;
    ode.advance_to(s.t);
    dae.advance_to(s.t);
    for (const auto* plant_q : {&ode.q(), &dae.q()}) {
      worst_q = std::max(worst_q, ((*plant_q).head<2>() - s.q.head<2>()).cwiseAbs().maxCoeff());
    }
    for (const auto* xi : {&ode.law_state(), &dae.law_state()}) {
      for (int i = 0; i < 4; ++i) worst_xi = std::max(worst_xi, std::abs((*xi)(i) - s.xi[static_cast<std::size_t>(i)]));
    }
  }
  std::printf("largest differences from the five-bar's own loop: q %.2e rad, xi %.2e of its scale %.2e\n", worst_q,
              worst_xi / xi_scale, xi_scale);
  EXPECT_LT(worst_q, 2e-6);
  EXPECT_LT(worst_xi, 2e-6 * xi_scale);
  // and the move is made: within 1e-2 rad of qd at 0.4 s (a check that the
  // comparison is of a loop that works)
  EXPECT_LT((ode.q().head<2>() - VecX(qd)).cwiseAbs().maxCoeff(), 1e-2);
}

// rosenbrock4 needs df/dt. The compensator does not read t and says so
// (time_invariant()): the linkage ODE's Jacobian then has df/dt = 0 exactly
// and costs f and one difference per column x' depends on, none in t. A law
// that reads t gets df/dt by a forward difference in t. That is checked
// against a second route: with u(t) = A sin(w t) d, f is affine in u, so
// df/dt = (f[u = d] - f[u = 0]) A w cos(w t), from two plants with constant
// inputs. The difference's error: its truncation, ht w / 2 relative (3e-7
// here), and the right-hand side's rounding over ht: the assembly's Newton
// leaves x' to 1e-12 of its scale (tests/ode/mechanism_ode_test.cpp), so
// 2e-12 max|f| / ht.
TEST(MechanismCompensator, TheLinkageOdeDifferencesInTOnlyForALawThatReadsT) {
  const model::Parameters p;
  const model::PlanarLinkage linkage(model::make_five_bar_linkage(p));
  const VecX q0 = full(model::calc_sigma(p, testing::paper_initial()));
  const VecX v0 = VecX::Zero(4);
  const double t = 0.3;
  ode::MechanismOdeOptions oo;
  oo.stepper = ode::DenseStepperKind::rosenbrock4;

  const MechanismCompensator law(linkage, VecX(testing::paper_final()), gains_with(20.0));
  ASSERT_TRUE(law.time_invariant());
  ode::MechanismOde compensated(linkage, oo, &law);
  compensated.reset(0.0, q0, v0);
  // x = (q_i, v_i, xi, W), nine entries
  const std::vector<double> xc{q0(0), q0(1), 0.3, -0.2, -1.0, -1.0, 2.0, 3.0, 0.0};
  std::vector<double> jac(81), dfdt(9, 1.0);
  const long before = compensated.stats().rhs;
  compensated.jacobian(t, xc.data(), jac.data(), dfdt.data());
  EXPECT_EQ(compensated.stats().rhs - before, 1 + 8);
  for (double d : dfdt) EXPECT_EQ(d, 0.0);
  // as rosenbrock4 calls them: f, then the Jacobian at the same point, which reuses that f
  std::vector<double> f_here(9), jac_again(81);
  compensated.rhs(t, xc.data(), f_here.data());
  const long before_pair = compensated.stats().rhs;
  compensated.jacobian(t, xc.data(), jac_again.data(), dfdt.data());
  EXPECT_EQ(compensated.stats().rhs - before_pair, 8);
  // the same columns, to the right-hand side's rounding over the difference
  // step (the assembly leaves x' to 1e-12 of its scale; measured: bitwise equal)
  double f_max = 0.0;
  for (double v : f_here) f_max = std::max(f_max, std::abs(v));
  const double column_noise = 2e-12 * f_max / std::sqrt(std::numeric_limits<double>::epsilon());
  for (std::size_t i = 0; i < 81; ++i) EXPECT_NEAR(jac_again[i], jac[i], column_noise) << "entry " << i;

  const double A = 50.0, w = 10.0;
  const Vec2 dir(1.0, 0.5);
  auto swept = [&](double time, const VecX&, const VecX&, VecX* u) { *u = VecX(std::sin(w * time) * A * dir); };
  auto constant = [](const Vec2& value) { return [value](double, const VecX&, const VecX&, VecX* u) { *u = VecX(value); }; };
  ode::MechanismOde timed(linkage, oo, swept);
  ode::MechanismOde along_d(linkage, oo, constant(dir));
  ode::MechanismOde at_rest(linkage, oo, constant(Vec2::Zero()));
  for (ode::MechanismOde* plant : {&timed, &along_d, &at_rest}) plant->reset(0.0, q0, v0);
  const std::vector<double> x{q0(0), q0(1), 0.3, -0.2, 0.0};  // (q_i, v_i, W)
  std::vector<double> j5(25), dfdt5(5), f(5), f_d(5), f_0(5);
  const long before_timed = timed.stats().rhs;
  timed.jacobian(t, x.data(), j5.data(), dfdt5.data());
  EXPECT_EQ(timed.stats().rhs - before_timed, 1 + 4 + 1);
  timed.rhs(t, x.data(), f.data());
  along_d.rhs(t, x.data(), f_d.data());
  at_rest.rhs(t, x.data(), f_0.data());
  const double ht = std::sqrt(std::numeric_limits<double>::epsilon()) * std::max(1.0, t);
  double f_scale = 0.0, expected_scale = 0.0;
  std::vector<double> expected(5);
  for (std::size_t i = 0; i < 5; ++i) {
    expected[i] = (f_d[i] - f_0[i]) * A * w * std::cos(w * t);
    f_scale = std::max(f_scale, std::abs(f[i]));
    expected_scale = std::max(expected_scale, std::abs(expected[i]));
  }
  ASSERT_GT(expected_scale, 0.0);
  const double tolerance = ht * w / 2 * expected_scale + 2e-12 * f_scale / ht;
  double gap = 0.0;
  for (std::size_t i = 0; i < 5; ++i) {
    EXPECT_NEAR(dfdt5[i], expected[i], tolerance) << "entry " << i;
    gap = std::max(gap, std::abs(dfdt5[i] - expected[i]));
  }
  std::printf("df/dt by the difference in t against the second route: largest gap %.2e, tolerance %.2e, scale %.2e\n", gap,
              tolerance, expected_scale);
}

TEST(MechanismGainDesign, KPhiOfTheFiveBarLinkageIsTheClosedFormsEstimate) {
  // the same box and sampling through two derivations of C(q, dq) dq; the
  // continuation from the paper's start stays on the five-bar's branch, so
  // the same grid points are skipped
  const model::Parameters p;
  const model::PlanarLinkage linkage(model::make_five_bar_linkage(p));
  WorkspaceBox box;
  box.grid = 11;
  box.directions = 36;
  int samples = 0, skipped = 0;
  const double closed = estimate_k_phi(p, box, &samples, &skipped);
  MechanismBox mbox;
  mbox.q_min = VecX(box.q_min);
  mbox.q_max = VecX(box.q_max);
  mbox.grid = box.grid;
  mbox.directions = box.directions;
  const GainDesign d = design_mechanism_gains(linkage, full(model::calc_sigma(p, testing::paper_initial())), mbox, gains_with(20.0),
                                              p.singularity_threshold);
  EXPECT_NEAR(d.k_phi, closed, 1e-9 * closed);
  EXPECT_EQ(d.k_phi_samples, samples);
  EXPECT_EQ(d.k_phi_skipped, skipped);
  // the robot-free part is the five-bar design's
  const GainDesign five = design_gains(p, gains_with(20.0), box);
  EXPECT_EQ(d.p_norm, five.p_norm);
  EXPECT_EQ(d.l_star, five.l_star);
}

TEST(MechanismGainDesign, KPhiOfTheFourBarIsHalfTheLogDerivativeOfItsReducedMass) {
  // one degree of freedom: T = 1/2 D(q) dq^2, so Lagrange's equation is
  // D q'' + 1/2 D'(q) q'^2 + V'(q) = u and k_phi = max |D'(q) / (2 D(q))|.
  // D' by central differences of the reduced mass (h = 1e-5 rad: truncation
  // h^2 D''' / 6 and round-off eps D / h both below 1e-9 of D'), over the
  // same grid
  const validation::MechanismFile f = validation::parse_mechanism_file(std::string(FIVEBAR_SCENARIO_DIR) + "/robots/four-bar.yaml");
  const model::Mechanism& m = *f.mechanism;
  const int crank = m.independent()[0];
  MechanismBox box;
  box.q_min = VecX::Constant(1, f.configuration(crank) - 20.0 * kDeg);
  box.q_max = VecX::Constant(1, f.configuration(crank) + 20.0 * kDeg);
  box.grid = 9;
  const GainDesign d = design_mechanism_gains(m, f.configuration, box, gains_with(20.0), 1e-6);
  auto data = m.make_data();
  model::ReducedMechanismTerms terms;
  auto reduced_mass = [&](double angle, VecX* q) {
    (*q)(crank) = angle;
    EXPECT_EQ(m.assemble(q, *data).outcome, model::AssemblyOutcome::ok);
    EXPECT_TRUE(model::calc_reduced_terms(m, *q, VecX::Zero(m.nq()), *data, &terms));
    return terms.mass(0, 0);
  };
  double worst = 0.0;
  VecX q = f.configuration;
  // walk the grid in steps of 5 deg from the start: the branch the design's continuation keeps
  for (int k = 0; k < box.grid; ++k) {
    const double angle = box.q_min(0) + k * (box.q_max(0) - box.q_min(0)) / (box.grid - 1);
    q = f.configuration;
    for (int s = 1; s <= 10; ++s) reduced_mass(f.configuration(crank) + s * (angle - f.configuration(crank)) / 10.0, &q);
    const double h = 1e-5;
    VecX qp = q, qm = q;
    const double slope = (reduced_mass(angle + h, &qp) - reduced_mass(angle - h, &qm)) / (2.0 * h);
    worst = std::max(worst, std::abs(slope / (2.0 * reduced_mass(angle, &q))));
  }
  EXPECT_NEAR(d.k_phi, worst, 1e-7 * worst);
  EXPECT_EQ(d.k_phi_samples, box.grid);
  EXPECT_EQ(d.k_phi_skipped, 0);
}

TEST(MechanismCompensator, RefusesMechanismsItCannotServe) {
  const validation::MechanismFile andrews =
      validation::parse_mechanism_file(std::string(FIVEBAR_SCENARIO_DIR) + "/robots/andrews.yaml");
  EXPECT_THAT([&] { MechanismCompensator(*andrews.mechanism, VecX::Zero(1), gains_with(20.0)); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("fully actuated")));
  const model::PlanarLinkage five(model::make_five_bar_linkage(model::Parameters{}));
  EXPECT_THAT([&] { MechanismCompensator(five, VecX::Zero(3), gains_with(20.0)); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("needs 2 values")));
  EXPECT_THAT([&] { MechanismCompensator(five, VecX::Zero(2), gains_with(0.5)); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("L")));
  MechanismBox box;
  box.q_min = VecX::Zero(2);
  box.q_max = VecX::Ones(2);
  box.grid = 1001;
  EXPECT_THAT([&] { design_mechanism_gains(five, VecX::Zero(4), box, gains_with(20.0), 1e-6); },
              ::testing::ThrowsMessage<std::invalid_argument>(::testing::HasSubstr("exceed 1e6")));
}

}  // namespace
}  // namespace fivebar::controller
