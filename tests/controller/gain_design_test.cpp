#include "controller/gain_design.hpp"

#include <cmath>

#include <Eigen/Eigenvalues>
#include <Eigen/LU>
#include <gtest/gtest.h>

#include "model/constraint.hpp"
#include "model/kinematics.hpp"
#include "model/reduced_dynamics.hpp"
#include "model/serial_dynamics.hpp"
#include "support/configurations.hpp"
#include "support/eigen_compare.hpp"

namespace fivebar::controller {
namespace {

using fivebar::testing::kDeg;

TEST(GainDesign, LyapunovMatrixSolvesTheEquationAndIsPositiveDefinite) {
  for (double a : {0.5, 2.0, 7.0}) {
    for (double b : {0.1, 1.0, 12.0}) {
      const Mat4 am = calc_observer_error_matrix(a, b);
      const Mat4 p = solve_lyapunov(am);
      // a 16 x 16 LU solve of entries ~a, b: residual ~ 10 eps cond; 1e-12
      EXPECT_TRUE(fivebar::testing::matrices_near(Mat4(am.transpose() * p + p * am), Mat4(-Mat4::Identity()), 1e-12))
          << "a = " << a << ", b = " << b;
      EXPECT_TRUE(fivebar::testing::matrices_near(p, Mat4(p.transpose()), 0.0));
      EXPECT_GT(Eigen::SelfAdjointEigenSolver<Mat4>(p).eigenvalues().minCoeff(), 0.0);
    }
  }
}

TEST(GainDesign, ObserverMatrixIsThePaperA) {
  // (29) printed entry by entry.
  Mat4 expected;
  expected << -2, 0, 1, 0, 0, -2, 0, 1, -1, 0, 0, 0, 0, -1, 0, 0;
  EXPECT_TRUE(fivebar::testing::matrices_near(calc_observer_error_matrix(2.0, 1.0), expected, 0.0));
}

TEST(GainDesign, NonHurwitzMatrixIsRefused) {
  EXPECT_THROW(solve_lyapunov(Mat4::Identity()), std::invalid_argument);
}

TEST(GainDesign, ConstantsFollowTheFormulasOfTheProof) {
  OutputFeedbackGains g;
  g.L = 20.0;
  g.a = 3.0;
  g.b = 2.0;
  g.c1 = 1.5;
  WorkspaceBox box;
  box.grid = 5;
  box.directions = 8;
  const GainDesign d = design_gains(model::Parameters{}, g, box);
  const double d1 = 2.0 + 9.0 / 4.0;                          // (30)
  const double d2 = (2.0 + 3.0 * d1) * (2.0 + 3.0 * d1) + d1 + 0.25;  // (31)
  EXPECT_DOUBLE_EQ(d.d1, d1);
  EXPECT_DOUBLE_EQ(d.d2, d2);
  EXPECT_DOUBLE_EQ(d.l_star, std::max(1.5 * d1 * d1, 1.5 * 1.5));
  EXPECT_EQ(d.l_exceeds_l_star, 20.0 > d.l_star);
  EXPECT_TRUE(d.hurwitz);
  EXPECT_TRUE(d.p_positive_definite);
  EXPECT_LT(d.lyapunov_residual, 1e-12);
  // ||P|| is the largest eigenvalue of the SPD P
  EXPECT_NEAR(d.p_norm, Eigen::SelfAdjointEigenSolver<Mat4>(d.p_matrix).eigenvalues().maxCoeff(), 1e-14);
}

TEST(GainDesign, VelocityBoundSetsC1ByRemarkOne) {
  OutputFeedbackGains g;
  WorkspaceBox box;
  box.grid = 5;
  box.directions = 8;
  const GainDesign d = design_gains(model::Parameters{}, g, box, 2.0);
  EXPECT_NEAR(d.gains.c1, 6.0 * d.p_norm * 2.0 * d.k_phi, 1e-12);
  EXPECT_THROW(design_gains(model::Parameters{}, g, box, -1.0), std::invalid_argument);
}

TEST(GainDesign, KphiBoundsTheVelocityTermComputedByTheMultiplierRoute) {
  // Independent route to D^{-1} C(q, e) e: with u = g(q) the reduced
  // acceleration is -D^{-1} C e; get it from the KKT system of the serial
  // model instead, at points inside the box. The sampled maximum k_phi must
  // bound every one of them up to the grid's coarseness; on the grid points
  // themselves it is exact, so sample exactly there.
  const model::Parameters p;
  WorkspaceBox box;
  box.grid = 9;
  box.directions = 16;
  int samples = 0, skipped = 0;
  const double k_phi = estimate_k_phi(p, box, &samples, &skipped);
  EXPECT_EQ(samples + skipped * box.directions, box.grid * box.grid * box.directions);
  double worst = 0.0;
  for (int i = 0; i < box.grid; ++i) {
    for (int j = 0; j < box.grid; ++j) {
      const Vec2 q = box.q_min + Vec2(i * (box.q_max(0) - box.q_min(0)) / (box.grid - 1),
                                      j * (box.q_max(1) - box.q_min(1)) / (box.grid - 1));
      if (model::try_assemble(p, q).status != model::AssemblyStatus::ok) continue;
      const Vec4 qf = model::calc_sigma(p, q);
      if (model::calc_singularity_margin(p, qf) < p.singularity_threshold) continue;
      for (int k = 0; k < box.directions; ++k) {
        const Vec2 e(std::cos(2 * M_PI * k / box.directions), std::sin(2 * M_PI * k / box.directions));
        const Vec4 dqf = model::calc_rho(p, qf) * e;
        const Vec2 g = model::calc_reduced_gravity(p, q);
        Eigen::Matrix<double, 6, 6> kkt = Eigen::Matrix<double, 6, 6>::Zero();
        kkt.topLeftCorner<4, 4>() = model::calc_serial_mass_matrix(p, qf);
        kkt.topRightCorner<4, 2>() = -model::calc_constraint_jacobian(p, qf).transpose();
        kkt.bottomLeftCorner<2, 4>() = model::calc_constraint_jacobian(p, qf);
        Eigen::Matrix<double, 6, 1> rhs;
        rhs.head<4>() = Vec4(g(0), g(1), 0, 0) - model::calc_serial_coriolis_torque(p, qf, dqf) - model::calc_serial_gravity(p, qf);
        rhs.tail<2>() = -model::calc_constraint_bias(p, qf, dqf);
        worst = std::max(worst, kkt.partialPivLu().solve(rhs).head<2>().norm());
      }
    }
  }
  std::printf("k_phi over the default box (9x9 grid, 16 directions): %.4f 1/rad (KKT route %.4f)\n", k_phi, worst);
  EXPECT_GT(k_phi, 0.0);
  EXPECT_NEAR(k_phi, worst, 1e-9 * worst);
}

// estimate_k_phi keeps its last results per (robot, box): a repeated call
// returns the same value, and a robot that differs is estimated afresh. D
// and C are linear in the masses and inertias, so D^{-1} C (and k_phi) is
// the same for a robot with every one of them doubled: a second route to
// the value that a stale memo entry could not give for the changed robot.
TEST(GainDesign, KphiIsRememberedPerRobotAndBoxAndRecomputedForAnother) {
  WorkspaceBox box;
  box.grid = 7;
  box.directions = 12;
  const model::Parameters a;
  model::Parameters heavier = a, changed = a;
  for (model::Link& l : heavier.links) l.mass *= 2.0, l.inertia *= 2.0;
  changed.links[2].inertia *= 3.0;
  const double k_a = estimate_k_phi(a, box, nullptr, nullptr);
  const double k_changed = estimate_k_phi(changed, box, nullptr, nullptr);
  const double k_heavier = estimate_k_phi(heavier, box, nullptr, nullptr);
  EXPECT_EQ(estimate_k_phi(a, box, nullptr, nullptr), k_a);
  EXPECT_GT(std::abs(k_changed - k_a), 1e-3 * k_a);
  EXPECT_NEAR(k_heavier, k_a, 1e-12 * k_a);  // round-off of the LLT solves only
  WorkspaceBox finer = box;
  finer.directions = 13;  // other directions: another maximum over them
  EXPECT_NE(estimate_k_phi(a, finer, nullptr, nullptr), k_a);
}

TEST(GainDesign, LyapunovFunctionIsZeroOnlyAtTheOrigin) {
  const GainDesign d = design_gains(model::Parameters{}, OutputFeedbackGains{}, WorkspaceBox{Vec2(1.5, 1.7), Vec2(1.6, 1.8), 2, 4});
  EXPECT_DOUBLE_EQ(calc_lyapunov_v2(d.gains, d.p_matrix, Vec2::Zero(), Vec2::Zero(), Vec2::Zero(), Vec2::Zero()), 0.0);
  EXPECT_GT(calc_lyapunov_v2(d.gains, d.p_matrix, Vec2(1e-3, 0), Vec2::Zero(), Vec2(1e-3, 0), Vec2::Zero()), 0.0);
  EXPECT_GT(calc_lyapunov_v2(d.gains, d.p_matrix, Vec2::Zero(), Vec2(0, 0.1), Vec2::Zero(), Vec2::Zero()), 0.0);
}

}  // namespace
}  // namespace fivebar::controller
