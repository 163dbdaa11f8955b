// PlanarLinkage against three independent routes: the five-bar's closed
// forms (a derivation of their own, in the same coordinates), the published
// closed forms of Andrews' squeezing mechanism, and finite differences of
// the linkage's own scalar functions (phi, T, V) on mechanisms with
// prismatic joints, a prismatic closure, a spring and a damper.

#include <cmath>
#include <numbers>
#include <random>

#include <Eigen/Dense>
#include <gtest/gtest.h>

#include "model/five_bar_mechanism.hpp"
#include "model/kinematics.hpp"
#include "model/planar_linkage.hpp"
#include "model/reduced_dynamics.hpp"
#include "support/andrews.hpp"
#include "support/eigen_compare.hpp"

namespace fivebar::model {
namespace {

using testing::matrices_near;

/// max |x| over a matrix, at least `floor`: the scale a relative tolerance refers to
double scale_of(const Eigen::MatrixXd& m, double floor = 1e-300) { return std::max(m.cwiseAbs().maxCoeff(), floor); }

double wrap(double a) { return std::remainder(a, 2.0 * std::numbers::pi); }

// Both routes evaluate the same sums of products of sines and cosines in
// double precision, in different orders: they differ by a few rounding
// errors of the largest term, which 1e-12 relative bounds with a margin of
// about 1e3.
constexpr double kAgreement = 1e-12;

TEST(PlanarLinkage, TheFiveBarAgreesWithItsClosedFormsAtRandomStates) {
  const Parameters p;
  const FiveBarMechanism closed(p);
  const PlanarLinkage linkage(make_five_bar_linkage(p));
  ASSERT_EQ(linkage.nq(), 4);
  ASSERT_EQ(linkage.nc(), 2);
  ASSERT_EQ(linkage.nu(), 2);
  ASSERT_EQ(linkage.dependent(), (std::vector<int>{2, 3}));
  auto dc = closed.make_data();
  auto dl = linkage.make_data();
  std::mt19937_64 rng(20261217);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> rate(-5.0, 5.0);
  std::uniform_real_distribution<double> nudge(-1.0, 1.0);
  int admissible = 0;
  while (admissible < 1000) {
    VecX q(4), v(4);
    q << angle(rng), angle(rng), angle(rng), angle(rng);
    v << rate(rng), rate(rng), rate(rng), rate(rng);
    // the terms hold off the constraint manifold too: compare them at the
    // random q' first, then at the assembled one
    for (int pass = 0; pass < 2; ++pass) {
      closed.calc_dynamics(q, v, *dc);
      linkage.calc_dynamics(q, v, *dl);
      ASSERT_TRUE(matrices_near(dl->mass, dc->mass, kAgreement * scale_of(dc->mass)));
      ASSERT_TRUE(matrices_near(dl->bias, dc->bias, kAgreement * scale_of(dc->bias)));
      ASSERT_TRUE(matrices_near(dl->actuation, dc->actuation, 0.0));
      ASSERT_TRUE(matrices_near(dl->phi, dc->phi, kAgreement * scale_of(dc->phi_q)));
      ASSERT_TRUE(matrices_near(dl->phi_q, dc->phi_q, kAgreement * scale_of(dc->phi_q)));
      ASSERT_TRUE(matrices_near(dl->gamma, dc->gamma, kAgreement * scale_of(dc->gamma, 1e-3)));
      const double t = closed.kinetic_energy(q, v, *dc);
      EXPECT_NEAR(linkage.kinetic_energy(q, v, *dl), t, kAgreement * t);
      const double vp = closed.potential_energy(q, *dc);
      EXPECT_NEAR(linkage.potential_energy(q, *dl), vp, kAgreement * 10.0);
      if (pass == 1) break;
      // assemble: the closed form on its branch; Newton from a guess near it
      VecX qc = q;
      if (closed.assemble(&qc, *dc).outcome != AssemblyOutcome::ok) break;
      const double margin = closed.singularity_measure(qc, *dc);
      if (margin < p.singularity_threshold) break;
      // the other branch lies about 2 asin(margin) away: nudge well inside
      // the basin of this one
      VecX ql = qc;
      ql(2) += 0.25 * margin * nudge(rng);
      ql(3) += 0.25 * margin * nudge(rng);
      const AssemblyReport r = linkage.assemble(&ql, *dl);
      ASSERT_EQ(r.outcome, AssemblyOutcome::ok) << "Newton from near q' = " << qc.transpose();
      EXPECT_LE(r.residual, 1e-15);
      EXPECT_NEAR(wrap(ql(2) - qc(2)), 0.0, kAgreement);
      EXPECT_NEAR(wrap(ql(3) - qc(3)), 0.0, kAgreement);
      EXPECT_NEAR(linkage.singularity_measure(qc, *dl), closed.singularity_measure(qc, *dc), kAgreement);
      // dependent velocities on the manifold: rho dq of the closed form
      VecX vl = v;
      ASSERT_TRUE(linkage.complete_velocity(qc, &vl, *dl));
      const Vec4 rho_dq = calc_rho(p, Vec4(qc)) * Vec2(v.head<2>());
      EXPECT_TRUE(matrices_near(vl, VecX(rho_dq), kAgreement * scale_of(VecX(rho_dq))));
      q = qc;
      ++admissible;
    }
  }
}

// The reduced products unrolled for the shipped sizes (the five-bar's
// (4, 2), Andrews' (7, 6)) are the run-time-size loops' operations in the
// same order: the same terms to the bit, at random assembled states.
TEST(PlanarLinkage, UnrolledReducedProductsAreTheRunTimeSizeOnesToTheBit) {
  const Parameters p;
  const PlanarLinkage five_bar(make_five_bar_linkage(p));
  const PlanarLinkage andrews(testing::andrews::linkage());
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> nudge(-0.2, 0.2);
  // starts on each mechanism's branch: the five-bar's closed-form assembly
  // at the paper's initial angles (90, 100) deg, Andrews' published start
  const FiveBarMechanism closed(p);
  auto dc = closed.make_data();
  VecX five_bar_start = VecX::Zero(4);
  five_bar_start.head<2>() << std::numbers::pi / 2, 100.0 * std::numbers::pi / 180;
  ASSERT_EQ(closed.assemble(&five_bar_start, *dc).outcome, AssemblyOutcome::ok);
  for (const PlanarLinkage* m : {&five_bar, &andrews}) {
    const VecX start = m == &five_bar ? five_bar_start : VecX(Eigen::Map<const VecX>(testing::andrews::q0.data(), 7));
    auto d = m->make_data();
    int compared = 0;
    for (int k = 0; k < 100; ++k) {
      VecX q = start, v(m->nq());
      for (int j = 0; j < m->nq(); ++j) v(j) = 10.0 * nudge(rng);
      for (int i : m->independent()) q(i) += nudge(rng);
      if (m->assemble(&q, *d).outcome != AssemblyOutcome::ok || !m->complete_velocity(q, &v, *d)) continue;
      ReducedMechanismTerms unrolled, plain;
      ASSERT_TRUE(calc_reduced_terms(*m, q, v, *d, &unrolled));
      calc_dependent_map(*m, *d, &plain);
      calc_reduced_terms_mapped(*m, *d, &plain, false);
      EXPECT_TRUE(unrolled.rho == plain.rho && unrolled.acc0 == plain.acc0 && unrolled.mass_rho == plain.mass_rho);
      EXPECT_TRUE(unrolled.force == plain.force && unrolled.mass == plain.mass && unrolled.bias == plain.bias);
      ++compared;
    }
    EXPECT_GE(compared, 50);
  }
}

TEST(PlanarLinkage, SmallTurnsPoseTheBodiesAsAFreshEvaluationDoes) {
  // Angles within 1e-3 rad of the last one the library's cos and sin were
  // taken at are turned from it by the angle-sum formulas (planar_linkage.cpp,
  // turn()). A walk of 20000 small moves, as Newton's corrections and an
  // integrator's stages make, must leave every body point where a data that
  // never posed before puts it: both are a few rounding errors of a unit
  // circle from the exact value (1e-15 m on a link of 0.2 m bounds 50 of
  // them) and the walk's errors must not add up (each turn starts from a
  // library value).
  const Parameters p;
  const PlanarLinkage linkage(make_five_bar_linkage(p));
  const LinkageOutline outline = linkage_outline(linkage.description());
  auto walked = linkage.make_data();
  std::mt19937_64 rng(20261218);
  std::uniform_real_distribution<double> small(-4e-4, 4e-4);
  VecX q(4);
  q << 2.1, 2.3, 0.4, 1.0;
  double largest = 0.0;
  for (int step = 0; step < 20000; ++step) {
    for (int k = 0; k < 4; ++k) q(k) += small(rng);
    const auto a = linkage.outline_positions(q, outline, *walked);
    if (step % 1000 != 999) continue;
    auto fresh = linkage.make_data();
    const auto b = linkage.outline_positions(q, outline, *fresh);
    for (std::size_t body = 0; body < a.size(); ++body) {
      for (std::size_t i = 0; i < a[body].size(); ++i) largest = std::max(largest, (a[body][i] - b[body][i]).norm());
    }
  }
  EXPECT_LE(largest, 1e-15);
  // and the turned poses' terms: the same at the walk's end to 1e-12 relative
  auto fresh = linkage.make_data();
  const VecX v = VecX::Constant(4, 0.3);
  linkage.calc_dynamics(q, v, *walked);
  linkage.calc_dynamics(q, v, *fresh);
  EXPECT_TRUE(matrices_near(walked->mass, fresh->mass, kAgreement * scale_of(fresh->mass)));
  EXPECT_TRUE(matrices_near(walked->bias, fresh->bias, kAgreement * scale_of(fresh->bias)));
}

TEST(PlanarLinkage, AndrewsMechanismHasThePublishedMassMatrixForcesAndConstraints) {
  namespace a = testing::andrews;
  const PlanarLinkage linkage(a::linkage());
  ASSERT_EQ(linkage.nq(), 7);
  ASSERT_EQ(linkage.nc(), 6);
  ASSERT_EQ(linkage.independent(), (std::vector<int>{0}));
  auto data = linkage.make_data();
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> angle(-std::numbers::pi, std::numbers::pi);
  std::uniform_real_distribution<double> rate(-1e3, 1e3);
  for (int k = 0; k < 200; ++k) {
    VecX q(7), v(7);
    for (int i = 0; i < 7; ++i) {
      q(i) = angle(rng);
      v(i) = rate(rng);
    }
    linkage.calc_dynamics(q, v, *data);
    const Eigen::MatrixXd m = a::published_mass(q);
    ASSERT_TRUE(matrices_near(data->mass, m, kAgreement * scale_of(m)));
    const Eigen::VectorXd f = a::published_forces(q, v);
    ASSERT_TRUE(matrices_near(data->bias, -f, kAgreement * scale_of(f)));
    ASSERT_TRUE(matrices_near(data->phi, a::published_constraints(q), kAgreement * 0.1));
  }
}

TEST(PlanarLinkage, AndrewsMechanismStartsWithThePublishedAccelerationsMultipliersAndEnergy) {
  namespace a = testing::andrews;
  const PlanarLinkage linkage(a::linkage());
  auto data = linkage.make_data();
  VecX q = Eigen::Map<const VecX>(a::q0.data(), 7);
  const VecX v = VecX::Zero(7);
  linkage.calc_dynamics(q, v, *data);
  EXPECT_LE(data->phi.cwiseAbs().maxCoeff(), 1e-16);  // the published start is consistent
  // [M Phi_q^T; Phi_q 0] [a; -lambda] = [-h; -gamma] (our multipliers enter
  // with + Phi_q^T lambda, the test set's with - G^T lambda: the same numbers)
  Eigen::MatrixXd k = Eigen::MatrixXd::Zero(13, 13);
  k.topLeftCorner(7, 7) = data->mass;
  k.topRightCorner(7, 6) = data->phi_q.transpose();
  k.bottomLeftCorner(6, 7) = data->phi_q;
  Eigen::VectorXd rhs(13);
  rhs << -data->bias, -data->gamma;
  const Eigen::VectorXd x = k.fullPivLu().solve(rhs);
  const VecX w_pub = Eigen::Map<const VecX>(a::w0.data(), 7);
  const VecX l_pub = Eigen::Map<const VecX>(a::lambda0.data(), 6);
  // the source says its start reproduces to 5e-16 relative; the system's
  // condition (~1e8 from the 1e-7 kg m^2 inertias against 1e-2 m arms) leaves 1e-9
  EXPECT_TRUE(matrices_near(x.head(7), w_pub, 1e-9 * w_pub.cwiseAbs().maxCoeff()));
  EXPECT_TRUE(matrices_near(x.tail(6), l_pub, 1e-9 * l_pub.cwiseAbs().maxCoeff()));
  EXPECT_NEAR(linkage.kinetic_energy(q, v, *data), 0.0, 0.0);
  EXPECT_NEAR(linkage.potential_energy(q, *data) + a::mom * a::q0[0], a::energy, 1e-15);
  // Newton reassembles the start from beta alone and a rough guess
  VecX guess = q;
  for (int i = 1; i < 7; ++i) guess(i) += 0.05;
  const AssemblyReport r = linkage.assemble(&guess, *data);
  ASSERT_EQ(r.outcome, AssemblyOutcome::ok);
  EXPECT_TRUE(matrices_near(guess, q, 1e-13));
}

/// A test mechanism with every kind of element the derivation handles: a
/// crank (revolute from the ground) carrying a slider (prismatic along the
/// crank, so the slide sees the crank's rotation), a rocker on the ground,
/// a link hinged on the rocker, a prismatic closure that keeps the link's
/// point on the crank's line at a fixed angle, a spring and a damper,
/// gravity and a constant torque. (The revolute closure is the five-bar's
/// and Andrews'.)
LinkageDescription element_zoo(double damping) {
  LinkageDescription m;
  m.bodies = {{"crank", 0.7, Vec2(0.2, 0.05), 0.01}, {"slider", 0.3, Vec2(0.02, -0.01), 0.002},
              {"rocker", 0.5, Vec2(0.15, 0.0), 0.008}, {"link", 0.4, Vec2(0.1, 0.03), 0.004}};
  LinkageJoint crank;
  crank.name = "theta";
  crank.child = 0;
  LinkageJoint slide;
  slide.name = "s";
  slide.type = LinkageJointType::prismatic;
  slide.parent = 0;
  slide.child = 1;
  slide.parent_point = Vec2(0.1, 0.02);
  slide.axis = Vec2(2.0, 0.1);  // normalised by the constructor
  slide.child_point = Vec2(0.01, 0.0);
  slide.angle_offset = 0.3;
  LinkageJoint rocker;
  rocker.name = "psi";
  rocker.parent_point = Vec2(0.6, 0.1);
  rocker.child = 2;
  rocker.angle_offset = 0.2;
  LinkageJoint link;
  link.name = "chi";
  link.parent = 2;
  link.parent_point = Vec2(0.3, 0.0);
  link.child = 3;
  link.child_point = Vec2(-0.02, 0.01);
  m.joints = {crank, slide, rocker, link};
  LinkageClosure on_line;
  on_line.name = "on_line";
  on_line.type = LinkageJointType::prismatic;
  on_line.body_a = 0;
  on_line.point_a = Vec2(0.05, 0.0);
  on_line.axis = Vec2(1.0, 0.2);
  on_line.body_b = 3;
  on_line.point_b = Vec2(0.25, 0.02);
  on_line.angle_offset = 0.4;
  m.closures = {on_line};
  LinkageSpring spring;
  spring.name = "spring";
  spring.body_a = 1;
  spring.point_a = Vec2(0.03, 0.01);
  spring.body_b = kGround;
  spring.point_b = Vec2(0.2, 0.5);
  spring.stiffness = 120.0;
  spring.rest_length = 0.1;
  spring.damping = damping;
  m.springs = {spring};
  m.torques = {{2, 0.7}};
  m.actuated = {0};
  m.free = {1};
  return m;
}

TEST(PlanarLinkage, TermsMatchFiniteDifferencesOfPhiEnergyAndPotential) {
  const PlanarLinkage linkage(element_zoo(0.0));
  ASSERT_EQ(linkage.nq(), 4);
  ASSERT_EQ(linkage.nc(), 2);
  auto data = linkage.make_data();
  auto probe = linkage.make_data();
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> value(-1.5, 1.5);
  const int n = 4;
  // central differences, step h: error ~ h^2 |f'''| / 6 + eps |f| / h;
  // h = 1e-5 gives ~1e-10 on these O(1) terms, checked at 1e-9 of their scale
  const double h = 1e-5;
  const double tol = 1e-9;
  for (int k = 0; k < 50; ++k) {
    VecX q(n), v(n);
    for (int i = 0; i < n; ++i) {
      q(i) = value(rng);
      v(i) = value(rng);
    }
    linkage.calc_dynamics(q, v, *data);
    // Phi_q = d phi / dq; gamma = d/dq (Phi_q v) v
    MatX phi_q_fd(2, n), dphiq_v(2, n);
    for (int j = 0; j < n; ++j) {
      VecX qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      linkage.calc_constraint(qp, *probe);
      const VecX phi_p = probe->phi;
      const VecX phiq_v_p = probe->phi_q * v;
      linkage.calc_constraint(qm, *probe);
      phi_q_fd.col(j) = (phi_p - probe->phi) / (2 * h);
      dphiq_v.col(j) = (phiq_v_p - probe->phi_q * v) / (2 * h);
    }
    EXPECT_TRUE(matrices_near(data->phi_q, phi_q_fd, tol * scale_of(phi_q_fd)));
    const VecX gamma_fd = dphiq_v * v;
    EXPECT_TRUE(matrices_near(data->gamma, gamma_fd, tol * scale_of(gamma_fd, 1.0)));
    // gamma alone (the ODE plant's predictor), where the constraint at q is
    // already evaluated: the same velocity product, by the same route
    linkage.calc_constraint(q, *probe);
    ASSERT_TRUE(linkage.calc_velocity_product(q, v, *probe));
    EXPECT_TRUE(matrices_near(probe->gamma, gamma_fd, tol * scale_of(gamma_fd, 1.0)));
    EXPECT_TRUE(matrices_near(probe->gamma, data->gamma, 1e-14 * scale_of(data->gamma, 1.0)));
    // M: T = 1/2 v^T M v, so M = the Hessian of T in v (T is quadratic: exact up to rounding)
    EXPECT_NEAR(0.5 * v.dot(data->mass * v), linkage.kinetic_energy(q, v, *probe), 1e-13);
    // Lagrange: h(q, v) = dM/dt v - dT/dq + dV/dq
    MatX m_dot = MatX::Zero(n, n);
    VecX dt_dq(n), dv_dq(n);
    for (int j = 0; j < n; ++j) {
      VecX qp = q, qm = q;
      qp(j) += h;
      qm(j) -= h;
      dt_dq(j) = (linkage.kinetic_energy(qp, v, *probe) - linkage.kinetic_energy(qm, v, *probe)) / (2 * h);
      dv_dq(j) = (linkage.potential_energy(qp, *probe) - linkage.potential_energy(qm, *probe)) / (2 * h);
      linkage.calc_dynamics(qp, v, *probe);
      const MatX mp = probe->mass;
      linkage.calc_dynamics(qm, v, *probe);
      m_dot += (mp - probe->mass) / (2 * h) * v(j);
    }
    const VecX bias_fd = m_dot * v - dt_dq + dv_dq;
    EXPECT_TRUE(matrices_near(data->bias, bias_fd, tol * scale_of(bias_fd, 1.0)));
  }
}

TEST(PlanarLinkage, TheDamperAddsItsRateTimesTheLengthGradient) {
  const double c = 3.5;
  const PlanarLinkage damped(element_zoo(c));
  const PlanarLinkage undamped(element_zoo(0.0));
  auto d1 = damped.make_data();
  auto d0 = undamped.make_data();
  VecX q(4), v(4);
  q << 0.3, 0.05, -0.4, 1.1;
  v << 0.7, -0.2, 0.5, -1.3;
  damped.calc_dynamics(q, v, *d1);
  undamped.calc_dynamics(q, v, *d0);
  // the spring's length l(q) by finite differences of the attachment points
  const LinkageSpring& s = damped.description().springs[0];
  auto length = [&](const VecX& x) {
    return (damped.point_position(x, s.body_b, s.point_b, *d0) - damped.point_position(x, s.body_a, s.point_a, *d0)).norm();
  };
  const double h = 1e-6;
  VecX grad(4);
  for (int j = 0; j < 4; ++j) {
    VecX qp = q, qm = q;
    qp(j) += h;
    qm(j) -= h;
    grad(j) = (length(qp) - length(qm)) / (2 * h);
  }
  const VecX expected = c * grad.dot(v) * grad;  // h gains c l' dl/dq
  undamped.calc_dynamics(q, v, *d0);
  EXPECT_TRUE(matrices_near(VecX(d1->bias - d0->bias), expected, 1e-8));
  // and takes out the power c l'^2 (the undamped linkage none)
  damped.calc_dynamics(q, v, *d1);
  EXPECT_NEAR(d1->dissipation, c * grad.dot(v) * grad.dot(v), 1e-8);
  EXPECT_EQ(d0->dissipation, 0.0);
}

TEST(PlanarLinkage, EnergyChangesAtTheNonconservativePowerAlongTheMotion) {
  // dE/dt = (B u) . v - dissipation on the constraint manifold. E = T + V
  // by central differences along the motion through an assembled state,
  // q(+-e) = q +- e v + e^2 a / 2, v(+-e) = v +- e a, with a from the
  // acceleration-level system. A central difference's error here is
  // 1.8e3 e^2 (measured: 1.8e-3 at e = 1e-3, 1.8e-5 at 1e-4, 1.8e-7 at
  // 1e-5); Richardson's combination of e and e/2 cancels it, leaving
  // O(e^4) and rounding eps E / e ~ 1e-12 at e = 1e-4: checked at 1e-9
  // of the power's scale.
  const PlanarLinkage m(element_zoo(3.5));
  auto d = m.make_data();
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> value(-1.0, 1.0);
  const double e = 1e-4;
  int checked = 0;
  for (int k = 0; k < 40; ++k) {
    VecX q = VecX::Zero(4), v = VecX::Zero(4);
    q << 0.3 + 0.3 * value(rng), 0.05 + 0.02 * value(rng), -0.4, 1.1;
    if (m.assemble(&q, *d).outcome != AssemblyOutcome::ok) continue;
    v(0) = value(rng), v(1) = value(rng);
    if (!m.complete_velocity(q, &v, *d)) continue;
    VecX u(1);
    u << 2.0 * value(rng);
    m.calc_dynamics(q, v, *d);
    const double power = calc_nonconservative_power(*d, u, v);
    MatX k_matrix;
    VecX rhs;
    calc_acceleration_system(*d, u, &k_matrix, &rhs);
    const VecX a = VecX(k_matrix.fullPivLu().solve(rhs)).head(4);
    auto energy = [&](double s) {
      const VecX qs = q + s * v + 0.5 * s * s * a, vs = v + s * a;
      return m.kinetic_energy(qs, vs, *d) + m.potential_energy(qs, *d);
    };
    auto central = [&](double s) { return (energy(s) - energy(-s)) / (2 * s); };
    const double de_dt = (4.0 * central(0.5 * e) - central(e)) / 3.0;  // Richardson: the e^2 term cancels
    const double scale = std::abs(u(0) * v(0)) + d->dissipation + 1.0;
    EXPECT_NEAR(de_dt, power, 1e-9 * scale) << "state " << k;
    ++checked;
  }
  EXPECT_GE(checked, 20);
}

TEST(PlanarLinkage, SingularityMeasureIsTheSineBetweenLinksThreeAndFourAndGuardsTheVelocities) {
  // For the five-bar the dependent block's columns are links 3 and 4 turned
  // by 90 degrees, so its determinant over its column norms is |sin(q1 + q3
  // - q2 - q4)|, the angle between them (geometry, not the code's route):
  // 1 perpendicular, 0 collinear. The guard (1e-13, model/mechanism.cpp)
  // lets a velocity be completed at an angle of 1e-11 rad and refuses it at
  // 1e-14, where the block's solve would amplify round-off by 1e14.
  const Parameters p;
  const PlanarLinkage linkage(make_five_bar_linkage(p));
  auto d = linkage.make_data();
  for (const double angle : {std::numbers::pi / 2, 1e-11, 1e-14, 0.0}) {
    VecX q(4);
    q << 1.0, 2.0, 0.5 + angle, -0.5;
    EXPECT_NEAR(linkage.singularity_measure(q, *d), std::abs(std::sin(angle)), 1e-15) << angle;
    VecX v = VecX::Zero(4);
    v(0) = 1.0;
    EXPECT_EQ(linkage.complete_velocity(q, &v, *d), angle > 1e-13) << angle;
  }
}

TEST(PlanarLinkage, TheStaticLoadOfTheFiveBarIsItsClosedFormReducedGravity) {
  // a second derivation: the closed form's g(q) = rho^T g'(q') (docs/model.md)
  // against the linkage's static load, at actuated angles over the
  // workspace; both are round-off apart (1e-12 of the largest torque)
  const Parameters p;
  const PlanarLinkage linkage(make_five_bar_linkage(p));
  auto d = linkage.make_data();
  ReducedMechanismTerms terms;
  VecX u;
  int checked = 0;
  for (double q1 = 60.0; q1 <= 120.0; q1 += 15.0) {
    for (double q2 = 70.0; q2 <= 130.0; q2 += 15.0) {
      const Vec2 qa(q1 * std::numbers::pi / 180.0, q2 * std::numbers::pi / 180.0);
      Vec4 q_full;
      try {
        q_full = calc_sigma(p, qa);
      } catch (const std::exception&) {
        continue;  // outside the workspace or at the singularity
      }
      ASSERT_TRUE(calc_static_load(linkage, VecX(q_full), *d, &terms, &u));
      const Vec2 g = calc_reduced_gravity(p, qa);
      EXPECT_NEAR(u(0), g(0), 1e-12 * g.cwiseAbs().maxCoeff()) << qa.transpose();
      EXPECT_NEAR(u(1), g(1), 1e-12 * g.cwiseAbs().maxCoeff()) << qa.transpose();
      ++checked;
    }
  }
  EXPECT_GE(checked, 15);
}

TEST(PlanarLinkage, OutlineConnectsEveryAttachmentPointAndDrawsAOnePointBodyToItsCentreOfMass) {
  // A pendulum (one joint: its only point is the pivot) hanging from a
  // slider on a horizontal rail, with a spring from the ground to the slider.
  LinkageDescription d;
  d.bodies = {{"slider", 1.0, Vec2(0.0, 0.0), 0.01}, {"bob", 0.5, Vec2(0.0, -0.4), 0.02}};
  LinkageJoint rail;
  rail.name = "x", rail.type = LinkageJointType::prismatic, rail.parent = kGround, rail.child = 0;
  rail.parent_point = Vec2(0.1, 0.2);
  LinkageJoint swing;
  swing.name = "phi", swing.parent = 0, swing.child = 1, swing.parent_point = Vec2(0.05, 0.0);
  d.joints = {rail, swing};
  d.springs = {{"return", kGround, Vec2(-0.3, 0.2), 0, Vec2(0.0, 0.0), 10.0, 0.2, 0.0}};
  d.free = {0, 1};
  const LinkageOutline o = linkage_outline(d);
  ASSERT_EQ(o.bodies.size(), 2U);
  // the slider: its rail point, the pivot it carries (the spring's end repeats the rail point)
  ASSERT_EQ(o.bodies[0].size(), 2U);
  EXPECT_EQ(o.bodies[0][0], Vec2(0.0, 0.0));
  EXPECT_EQ(o.bodies[0][1], Vec2(0.05, 0.0));
  // the bob: its pivot, then its centre of mass
  ASSERT_EQ(o.bodies[1].size(), 2U);
  EXPECT_EQ(o.bodies[1][1], Vec2(0.0, -0.4));
  ASSERT_EQ(o.ground.size(), 2U);
  EXPECT_EQ(o.ground[1], Vec2(-0.3, 0.2));
  // world positions: the slider at the rail point + x along the axis, the
  // bob's centre of mass 0.4 m from the pivot at angle phi from straight down
  const PlanarLinkage m(d);
  auto data = m.make_data();
  VecX q(2);
  q << 0.25, 0.3;
  const std::vector<std::vector<Vec2>> w = m.outline_positions(q, o, *data);
  EXPECT_NEAR((w[0][0] - Vec2(0.35, 0.2)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((w[1][0] - Vec2(0.40, 0.2)).norm(), 0.0, 1e-15);
  EXPECT_NEAR((w[1][1] - Vec2(0.40 + 0.4 * std::sin(0.3), 0.2 - 0.4 * std::cos(0.3))).norm(), 0.0, 1e-15);
}

struct BadCase {
  const char* what;
  void (*spoil)(LinkageDescription&);
  const char* path;
  const char* message;
};

TEST(PlanarLinkage, RefusesDescriptionsThatMakeNoMechanismNamingTheItem) {
  const BadCase cases[] = {
      {"massless body", [](LinkageDescription& m) { m.bodies[1].mass = 0.0; }, "bodies[1].mass", "> 0"},
      {"unknown parent", [](LinkageDescription& m) { m.joints[2].parent = 9; }, "joints[2].parent", "names no body"},
      {"second parent", [](LinkageDescription& m) { m.joints[3].child = 0; }, "joints[3].child", "already the child"},
      {"cycle", [](LinkageDescription& m) { m.joints[0].parent = 1; }, "", ""},
      {"orphan body", [](LinkageDescription& m) { m.bodies.push_back({"extra", 1.0, Vec2::Zero(), 0.1}); }, "bodies[4]", "child of no joint"},
      {"independent count", [](LinkageDescription& m) { m.free.clear(); }, "actuated", "leave 2 independent"},
      {"named twice", [](LinkageDescription& m) { m.free = {0}; }, "free[0]", "named twice"},
      {"zero axis", [](LinkageDescription& m) { m.joints[1].axis = Vec2::Zero(); }, "joints[1].axis", "non-zero"},
      {"closure on itself", [](LinkageDescription& m) { m.closures[0].body_b = 0; }, "closures[0]", "on itself"},
      {"negative stiffness", [](LinkageDescription& m) { m.springs[0].stiffness = -1.0; }, "springs[0].stiffness", ">= 0"},
      {"torque on no joint", [](LinkageDescription& m) { m.torques[0].joint = 4; }, "torques[0].joint", "names no joint"},
  };
  for (const BadCase& c : cases) {
    LinkageDescription m = element_zoo(0.0);
    c.spoil(m);
    try {
      PlanarLinkage linkage(m);
      ADD_FAILURE() << c.what << ": accepted";
    } catch (const LinkageError& e) {
      if (std::string(c.path).empty()) {
        EXPECT_NE(std::string(e.what()).find("cycle"), std::string::npos) << c.what << ": " << e.what();
        continue;
      }
      EXPECT_EQ(e.path(), c.path) << c.what << ": " << e.what();
      EXPECT_NE(std::string(e.what()).find(c.message), std::string::npos) << c.what << ": " << e.what();
    }
  }
}

}  // namespace
}  // namespace fivebar::model
