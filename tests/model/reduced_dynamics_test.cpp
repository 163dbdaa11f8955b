#include "model/reduced_dynamics.hpp"

#include <cmath>
#include <random>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "model/constraint.hpp"
#include "model/errors.hpp"
#include "model/serial_dynamics.hpp"
#include "support/configurations.hpp"
#include "support/eigen_compare.hpp"
#include "support/finite_difference.hpp"

namespace fivebar::model {
namespace {

using fivebar::testing::kDeg;
using fivebar::testing::matrices_near;
using fivebar::testing::Sample;
using fivebar::testing::sample_states;

/// Potential energy along the closed chain, V(sigma(q)).
double chain_potential(const Parameters& p, const Vec2& q) { return calc_potential_energy(p, calc_sigma(p, q)); }

/// dD/dq_i by central differences of the reduced mass matrix.
Mat2 reduced_mass_partial(const Parameters& p, const Vec2& q, int i, double h) {
  Vec2 qp = q, qm = q;
  qp(i) += h;
  qm(i) -= h;
  return (calc_reduced_mass_matrix(p, qp) - calc_reduced_mass_matrix(p, qm)) / (2.0 * h);
}

// Central differences through sigma at h = 1e-6: round-off ~ eps |D| / h ~
// 1e-10 times the amplification of sigma (<= 10 at margin 0.1), truncation
// ~ h^2 |D'''| ~ 1e-9; the tolerance 1e-7 includes |dq| <= 3 and two sums.
constexpr double kH = 1e-6;
constexpr double kFdTol = 1e-7;

TEST(ReducedDynamics, MassMatrixIsSymmetricPositiveDefinite) {
  const Parameters p;
  for (const Sample& s : sample_states(200)) {
    const Mat2 d = calc_reduced_mass_matrix(p, s.q);
    EXPECT_TRUE(matrices_near(d, d.transpose(), 1e-15));
    EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat2>(d).eigenvalues().minCoeff(), 0.0);
  }
}

TEST(ReducedDynamics, KineticEnergyAlongTheChainIsHalfDqDDq) {
  // Independent route: the chain's velocities from finite differences of
  // sigma (not rho), fed to the serial kinetic energy.
  const Parameters p;
  for (const Sample& s : sample_states(100)) {
    const Vec4 dq_full = (calc_sigma(p, s.q + kH * s.dq) - calc_sigma(p, s.q - kH * s.dq)) / (2.0 * kH);
    const double t_serial = calc_kinetic_energy(p, calc_sigma(p, s.q), dq_full);
    const double t_reduced = 0.5 * s.dq.dot(calc_reduced_mass_matrix(p, s.q) * s.dq);
    EXPECT_NEAR(t_reduced, t_serial, kFdTol);
  }
}

TEST(ReducedDynamics, CoriolisTorqueIsChristoffelFormOfReducedMassMatrix) {
  // The Euler-Lagrange equations of L = 1/2 dq^T D(q) dq - V give
  // C dq = dD/dt dq - 1/2 d/dq (dq^T D dq), with D differentiated numerically.
  const Parameters p;
  for (const Sample& s : sample_states(100)) {
    Mat2 partial[2] = {reduced_mass_partial(p, s.q, 0, kH), reduced_mass_partial(p, s.q, 1, kH)};
    const Mat2 d_dot = partial[0] * s.dq(0) + partial[1] * s.dq(1);
    const Vec2 grad(s.dq.dot(partial[0] * s.dq), s.dq.dot(partial[1] * s.dq));
    const Vec2 expected = d_dot * s.dq - 0.5 * grad;
    ReducedTerms terms;
    calc_reduced_terms(p, s.q, s.dq, &terms);
    EXPECT_TRUE(matrices_near(terms.coriolis_torque, expected, kFdTol));
  }
}

TEST(ReducedDynamics, MassMatrixRateMinusTwiceCoriolisIsSkewSymmetric) {
  const Parameters p;
  for (const Sample& s : sample_states(100)) {
    const Mat2 d_dot = reduced_mass_partial(p, s.q, 0, kH) * s.dq(0) + reduced_mass_partial(p, s.q, 1, kH) * s.dq(1);
    const Mat2 n = d_dot - 2.0 * calc_reduced_coriolis_matrix(p, s.q, s.dq);
    EXPECT_TRUE(matrices_near(n, -n.transpose(), kFdTol));
  }
}

TEST(ReducedDynamics, CoriolisMatrixTimesVelocityIsTheCoriolisTorque) {
  const Parameters p;
  for (const Sample& s : sample_states(100)) {
    ReducedTerms terms;
    calc_reduced_terms(p, s.q, s.dq, &terms);
    EXPECT_TRUE(matrices_near(calc_reduced_coriolis_matrix(p, s.q, s.dq) * s.dq, terms.coriolis_torque, 1e-12));
  }
}

TEST(ReducedDynamics, GravityIsGradientOfPotentialAlongTheChain) {
  const Parameters p;
  for (const Sample& s : sample_states(100)) {
    const Eigen::Matrix<double, 1, 2> grad = fivebar::testing::central_jacobian<1, 2>(
        [&](const Vec2& q) { return Eigen::Matrix<double, 1, 1>(chain_potential(p, q)); }, s.q, kH);
    EXPECT_TRUE(matrices_near(calc_reduced_gravity(p, s.q), grad.transpose(), kFdTol));
  }
}

TEST(ReducedDynamics, AccelerationEqualsLagrangeMultiplierSolution) {
  // Second derivation: solve the constrained serial model (1)-(2) at the
  // acceleration level directly,
  //   [ D'    -Phi_q^T ] [ddq']   [u' - C' dq' - g']
  //   [ Phi_q     0    ] [ lam ] = [ -gamma          ],
  // and compare its actuated accelerations with the reduced model. Both are
  // exact linear algebra: agreement to ~1e-10 (condition number ~1e3 times
  // the ~1e2 rad/s^2 scale times eps).
  const Parameters p;
  for (const Sample& s : sample_states(100)) {
    const Vec2 u(0.4 * s.dq(0), -0.3 * s.dq(1));  // any torque will do
    const Vec4 qf = calc_sigma(p, s.q);
    const Vec4 dqf = calc_rho(p, qf) * s.dq;
    Eigen::Matrix<double, 6, 6> kkt = Eigen::Matrix<double, 6, 6>::Zero();
    kkt.topLeftCorner<4, 4>() = calc_serial_mass_matrix(p, qf);
    kkt.topRightCorner<4, 2>() = -calc_constraint_jacobian(p, qf).transpose();
    kkt.bottomLeftCorner<2, 4>() = calc_constraint_jacobian(p, qf);
    Eigen::Matrix<double, 6, 1> rhs;
    rhs.head<4>() = Vec4(u(0), u(1), 0.0, 0.0) - calc_serial_coriolis_torque(p, qf, dqf) - calc_serial_gravity(p, qf);
    rhs.tail<2>() = -calc_constraint_bias(p, qf, dqf);
    const Eigen::Matrix<double, 6, 1> x = kkt.partialPivLu().solve(rhs);
    EXPECT_TRUE(matrices_near(calc_reduced_acceleration(p, s.q, s.dq, u), x.head<2>(), 1e-10));
  }
}

/// One RK4 step of the reduced model with u = 0.
void rk4_step(const Parameters& p, double h, Vec2* q, Vec2* dq) {
  const Vec2 u = Vec2::Zero();
  const Vec2 k1q = *dq;
  const Vec2 k1v = calc_reduced_acceleration(p, *q, *dq, u);
  const Vec2 k2q = *dq + 0.5 * h * k1v;
  const Vec2 k2v = calc_reduced_acceleration(p, *q + 0.5 * h * k1q, k2q, u);
  const Vec2 k3q = *dq + 0.5 * h * k2v;
  const Vec2 k3v = calc_reduced_acceleration(p, *q + 0.5 * h * k2q, k3q, u);
  const Vec2 k4q = *dq + h * k3v;
  const Vec2 k4v = calc_reduced_acceleration(p, *q + h * k3q, k4q, u);
  *q += h / 6.0 * (k1q + 2.0 * k2q + 2.0 * k3q + k4q);
  *dq += h / 6.0 * (k1v + 2.0 * k2v + 2.0 * k3v + k4v);
}

/// Largest |E(t) - E(0)| of a free motion from (90, 100) deg over 0.3 s.
double free_motion_energy_error(double h) {
  const Parameters p;
  Vec2 q = fivebar::testing::paper_initial();
  Vec2 dq(1.0, -1.0);
  const double e0 = calc_reduced_energy(p, q, dq);
  double worst = 0.0;
  const int steps = static_cast<int>(std::lround(0.3 / h));
  for (int i = 0; i < steps; ++i) {
    rk4_step(p, h, &q, &dq);
    worst = std::max(worst, std::abs(calc_reduced_energy(p, q, dq) - e0));
  }
  return worst;
}

TEST(ReducedDynamics, FreeMotionConservesEnergyToTheOrderOfRk4) {
  // D, C and g together: without friction or torque, E = T + V is constant.
  // RK4's energy error scales like h^4, so halving h must divide it by about
  // 16 (asserted > 10 to allow the higher-order terms), and at h = 1e-3 it
  // must be small in absolute terms.
  const double coarse = free_motion_energy_error(2e-3);
  const double fine = free_motion_energy_error(1e-3);
  std::printf("RK4 energy error: h = 2e-3 -> %.3e J, h = 1e-3 -> %.3e J, ratio %.1f\n", coarse, fine, coarse / fine);
  EXPECT_LT(fine, 1e-8);
  EXPECT_GT(coarse / fine, 10.0);
}

TEST(ReducedDynamics, HoldingTorqueBalancesGravity) {
  // Statics: with u = g(q) and dq = 0 the chain does not accelerate.
  const Parameters p;
  for (const Sample& s : sample_states(50)) {
    const Vec2 acc = calc_reduced_acceleration(p, s.q, Vec2::Zero(), calc_reduced_gravity(p, s.q));
    EXPECT_TRUE(matrices_near(acc, Vec2::Zero(), 1e-12));
  }
}

TEST(ReducedDynamics, ReportsUnassemblableAndSingularStates) {
  const Parameters p;
  EXPECT_THROW(calc_reduced_acceleration(p, Vec2(180.0 * kDeg, 0.0), Vec2::Zero(), Vec2::Zero()), AssemblyError);
  Parameters strict = p;
  strict.singularity_threshold = 0.99;  // everything on the paper's path is "too near" now
  EXPECT_THROW(calc_reduced_mass_matrix(strict, fivebar::testing::paper_initial()), SingularityError);
}

TEST(ReducedDynamics, SkippingThePassiveAnglesChangesNothingTheDynamicsRead) {
  // The right-hand sides skip the two atan2 calls for q3, q4: the terms must
  // be the same to the last bit (they read only the trig, which is computed
  // from the geometry either way), and the skipped angles must be NaN, not
  // a stale value someone could read by mistake.
  const Parameters p;
  for (const Sample& s : sample_states(50)) {
    ReducedTerms full, fast;
    calc_reduced_terms(p, s.q, s.dq, &full);
    calc_reduced_terms(p, s.q, s.dq, &fast, PassiveAngles::skipped);
    EXPECT_EQ(fast.mass, full.mass);
    EXPECT_EQ(fast.coriolis_torque, full.coriolis_torque);
    EXPECT_EQ(fast.gravity, full.gravity);
    EXPECT_EQ(fast.chain.rho, full.chain.rho);
    EXPECT_EQ(fast.chain.q_full.head<2>(), full.chain.q_full.head<2>());
    EXPECT_TRUE(std::isnan(fast.chain.q_full(2)) && std::isnan(fast.chain.q_full(3)));
  }
  Parameters strict = p;
  strict.singularity_threshold = 0.99;
  ReducedTerms terms;
  EXPECT_THROW(calc_reduced_terms(strict, fivebar::testing::paper_initial(), Vec2::Zero(), &terms, PassiveAngles::skipped),
               SingularityError);
}

TEST(ReducedDynamics, AccelerationJacobianMatchesCentralDifferences) {
  // The closed form (through the constrained model's derivatives) against
  // central differences of calc_reduced_acceleration itself, at random
  // states and torques. Step h = 1e-5: truncation h^2 |f_xxx| / 6 ~ 2e-11
  // times the third derivatives (O(10) at margin >= 0.1 with |dq| <= 3),
  // round-off eps |ddq| / h ~ 2e-11 |ddq| with |ddq| <= ~1e3 here; the
  // tolerance 1e-6 (relative to max(1, entry)) leaves a factor ~100 on the
  // larger of the two. Each state also at dq = 0 exactly, where the closed
  // form skips the velocity terms (zero there).
  const Parameters p;
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> torque(-5.0, 5.0);
  constexpr double h = 1e-5, tol = 1e-6;
  for (const Sample& s : sample_states(40)) {
    const Vec2 u(torque(rng), torque(rng));
    for (const Vec2& dq0 : {s.dq, Vec2(Vec2::Zero())}) {
      ReducedAccelerationJacobian j;
      calc_reduced_acceleration_jacobian(p, s.q, dq0, u, &j);
      EXPECT_TRUE(matrices_near(j.acceleration, calc_reduced_acceleration(p, s.q, dq0, u), 1e-12));
      const Mat2 fd_q = fivebar::testing::central_jacobian<2, 2>([&](const Vec2& q) { return calc_reduced_acceleration(p, q, dq0, u); }, s.q, h);
      const Mat2 fd_dq = fivebar::testing::central_jacobian<2, 2>([&](const Vec2& dq) { return calc_reduced_acceleration(p, s.q, dq, u); }, dq0, h);
      const Mat2 fd_u = fivebar::testing::central_jacobian<2, 2>([&](const Vec2& uu) { return calc_reduced_acceleration(p, s.q, dq0, uu); }, u, h);
      for (int r = 0; r < 2; ++r) {
        for (int c = 0; c < 2; ++c) {
          EXPECT_NEAR(j.d_q(r, c), fd_q(r, c), tol * std::max(1.0, std::abs(fd_q(r, c)))) << "d_q(" << r << "," << c << ")";
          EXPECT_NEAR(j.d_dq(r, c), fd_dq(r, c), tol * std::max(1.0, std::abs(fd_dq(r, c)))) << "d_dq(" << r << "," << c << ")";
          EXPECT_NEAR(j.d_u(r, c), fd_u(r, c), tol * std::max(1.0, std::abs(fd_u(r, c)))) << "d_u(" << r << "," << c << ")";
        }
      }
    }
  }
}

// At rest d_dq = 0 exactly (C(q, dq) dq is quadratic in dq), and at_rest()
// of terms taken at some dq is what calc_reduced_terms gives at dq = 0, bit
// for bit (the way the compensator uses the plant's terms).
TEST(ReducedDynamics, TermsAtRestAreThoseComputedAtRest) {
  const Parameters p;
  const Vec2 u(1.5, -2.0);
  for (const Sample& s : sample_states(40)) {
    ReducedAccelerationJacobian j;
    calc_reduced_acceleration_jacobian(p, s.q, Vec2::Zero(), u, &j);
    EXPECT_EQ(j.d_dq, Mat2::Zero());
    ReducedTerms moving, still;
    calc_reduced_terms(p, s.q, s.dq, &moving, PassiveAngles::skipped);
    calc_reduced_terms(p, s.q, Vec2::Zero(), &still, PassiveAngles::skipped);
    ReducedAccelerationJacobian from_moving;
    calc_reduced_acceleration_jacobian(p, at_rest(moving), u, &from_moving);
    EXPECT_EQ(from_moving.d_q, j.d_q);
    EXPECT_EQ(from_moving.acceleration, j.acceleration);
    EXPECT_EQ(at_rest(moving).mass, still.mass);
    EXPECT_EQ(at_rest(moving).gravity, still.gravity);
    EXPECT_EQ(at_rest(moving).chain.rho_dot_dq, still.chain.rho_dot_dq);
    EXPECT_EQ(at_rest(moving).chain.dq_full, still.chain.dq_full);
  }
}

}  // namespace
}  // namespace fivebar::model
