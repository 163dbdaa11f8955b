#include "model/kinematics.hpp"

#include <cmath>
#include <limits>

#include <Eigen/LU>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "model/constraint.hpp"
#include "model/errors.hpp"
#include "support/configurations.hpp"
#include "support/eigen_compare.hpp"

namespace fivebar::model {
namespace {

using fivebar::testing::kDeg;
using fivebar::testing::matrices_near;
using fivebar::testing::Sample;
using fivebar::testing::sample_states;
using ::testing::HasSubstr;

/// sigma along a central difference: d sigma / dq, an independent route to rho.
Mat42 sigma_jacobian_fd(const Parameters& p, const Vec2& q, double h) {
  Mat42 j;
  for (int i = 0; i < 2; ++i) {
    Vec2 qp = q, qm = q;
    qp(i) += h;
    qm(i) -= h;
    j.col(i) = (calc_sigma(p, qp) - calc_sigma(p, qm)) / (2.0 * h);
  }
  return j;
}

TEST(Kinematics, SigmaClosesTheLoopOverTheWorkspace) {
  const Parameters p;
  int assembled = 0;
  // Grid of 5-deg steps over the actuated box; every assemblable point closes
  // to round-off: ~10 eps times the link length.
  for (double q1 = 0.0; q1 <= 180.0; q1 += 5.0) {
    for (double q2 = 0.0; q2 <= 200.0; q2 += 5.0) {
      const Assembly a = try_assemble(p, Vec2(q1 * kDeg, q2 * kDeg));
      if (a.status != AssemblyStatus::ok) continue;
      ++assembled;
      EXPECT_TRUE(matrices_near(calc_constraint(p, a.q_full), Vec2::Zero(), 1e-12)) << q1 << ", " << q2;
    }
  }
  EXPECT_GT(assembled, 500);  // the grid really covers the workspace
}

TEST(Kinematics, AssemblyModePutsEffectorLeftOfElbowLine) {
  const Parameters p;
  for (const Sample& s : sample_states(200)) {
    const Vec4 qf = calc_sigma(p, s.q);
    const Vec2 e1 = p.links[0].length * Vec2(std::cos(qf(0)), std::sin(qf(0)));
    const Vec2 e2 = Vec2(p.base_distance, 0.0) + p.links[1].length * Vec2(std::cos(qf(1)), std::sin(qf(1)));
    const Vec2 a = e2 - e1;
    const Vec2 b = calc_effector_position(p, qf) - e1;
    EXPECT_GT(a(0) * b(1) - a(1) * b(0), 0.0);
  }
}

TEST(Kinematics, PaperInitialConfigurationHasEffectorAboveElbows) {
  // the conventions' reference point (docs/model.md): at q = (90, 100) deg, P is about (0.18, 0.88) m.
  const Parameters p;
  const Assembly a = try_assemble(p, fivebar::testing::paper_initial());
  ASSERT_EQ(a.status, AssemblyStatus::ok);
  EXPECT_NEAR(a.p_world_effector(0), 0.18, 0.01);
  EXPECT_NEAR(a.p_world_effector(1), 0.88, 0.01);
  EXPECT_TRUE(matrices_near(calc_effector_position(p, a.q_full, Arm::a), a.p_world_effector, 1e-15));
}

TEST(Kinematics, EffectorFromEitherArmAgrees) {
  const Parameters p;
  for (const Sample& s : sample_states(200)) {
    const Vec4 qf = calc_sigma(p, s.q);
    EXPECT_TRUE(matrices_near(calc_effector_position(p, qf, Arm::a), calc_effector_position(p, qf, Arm::b), 1e-12));
  }
}

TEST(Kinematics, RhoHasIdentityTopRowsAndSpansTheConstraintNullSpace) {
  const Parameters p;
  for (const Sample& s : sample_states(200)) {
    const Vec4 qf = calc_sigma(p, s.q);
    const Mat42 rho = calc_rho(p, qf);
    EXPECT_TRUE(matrices_near(rho.topRows<2>(), Mat2::Identity(), 0.0));
    // |rho| <= ~1/margin = 10 here, |Phi_q| ~ 1 m: round-off ~ 1e-14.
    EXPECT_TRUE(matrices_near(calc_constraint_jacobian(p, qf) * rho, Mat24::Zero().leftCols<2>(), 1e-13));
  }
}

TEST(Kinematics, RhoIsDerivativeOfSigma) {
  const Parameters p;
  // Central differences of sigma, h = 1e-6: truncation ~ h^2 |sigma'''| with
  // |sigma'''| up to ~1e3 at margin 0.1 gives 1e-9; round-off ~ eps / h ~ 2e-10.
  for (const Sample& s : sample_states(200)) {
    EXPECT_TRUE(matrices_near(calc_rho(p, calc_sigma(p, s.q)), sigma_jacobian_fd(p, s.q, 1e-6), 1e-8));
  }
}

TEST(Kinematics, RhoDotIsTimeDerivativeOfRhoAlongTheMotion) {
  const Parameters p;
  // d/dt rho(sigma(q + t dq)) at t = 0 by central differences, h = 1e-6.
  // rho_dot reaches ~2e2 1/s near margin 0.1, and the difference quotient
  // carries round-off ~ eps |rho| / h plus truncation ~ h^2 |rho'''| |dq|^3,
  // together ~1e-8 relative: the tolerance is 5e-8 times max(1, |rho_dot|).
  const double h = 1e-6;
  for (const Sample& s : sample_states(200)) {
    const Mat42 fd = (calc_rho(p, calc_sigma(p, s.q + h * s.dq)) - calc_rho(p, calc_sigma(p, s.q - h * s.dq))) / (2.0 * h);
    const double scale = std::max(1.0, fd.cwiseAbs().maxCoeff());
    EXPECT_TRUE(matrices_near(calc_rho_dot(p, calc_sigma(p, s.q), s.dq), fd, 5e-8 * scale));
  }
}

TEST(Kinematics, ChainStateGathersTheSameQuantities) {
  // calc_chain_state takes the distal links' sines and cosines from the
  // geometry instead of from q3, q4: the two routes differ by round-off,
  // ~10 eps times the size of each quantity.
  const Parameters p;
  for (const Sample& s : sample_states(50)) {
    ChainState c;
    calc_chain_state(p, s.q, s.dq, &c);
    const Vec4 qf = calc_sigma(p, s.q);
    const Mat42 rho = calc_rho(p, qf);
    const double scale = 1e-14 * (1.0 + rho.cwiseAbs().maxCoeff());
    EXPECT_TRUE(matrices_near(c.q_full, qf, 0.0));
    EXPECT_TRUE(matrices_near(c.rho, rho, 10.0 * scale));
    EXPECT_TRUE(matrices_near(c.dq_full, rho * s.dq, 30.0 * scale));
    const Vec4 rho_dot_dq = calc_rho_dot(p, qf, s.dq) * s.dq;
    EXPECT_TRUE(matrices_near(c.rho_dot_dq, rho_dot_dq, 10.0 * scale * (1.0 + rho_dot_dq.cwiseAbs().maxCoeff())));
    EXPECT_NEAR(c.margin, calc_singularity_margin(p, qf), 1e-14);
  }
}

TEST(Kinematics, MarginIsNormalisedDeterminantOfDistalJacobian) {
  const Parameters p;
  for (const Sample& s : sample_states(100)) {
    const Vec4 qf = calc_sigma(p, s.q);
    const Mat2 distal = calc_constraint_jacobian(p, qf).rightCols<2>();
    const double det = std::abs(distal.determinant()) / (p.links[2].length * p.links[3].length);
    EXPECT_NEAR(calc_singularity_margin(p, qf), det, 1e-14);
  }
}

TEST(Kinematics, UnassemblableConfigurationIsAnErrorNamingTheDistance) {
  const Parameters p;
  const Vec2 q(180.0 * kDeg, 0.0);  // elbows 1.344 m apart, reach 0.92 m
  const Assembly a = try_assemble(p, q);
  EXPECT_EQ(a.status, AssemblyStatus::too_far);
  EXPECT_NEAR(a.elbow_distance, 0.424 + 2 * 0.46, 1e-12);
  EXPECT_TRUE(a.q_full.allFinite());
  try {
    calc_sigma(p, q);
    FAIL() << "calc_sigma accepted an unassemblable configuration";
  } catch (const AssemblyError& e) {
    EXPECT_NEAR(e.elbow_distance(), 1.344, 1e-12);
    EXPECT_DOUBLE_EQ(e.max_distance(), 0.92);
    EXPECT_THAT(e.what(), HasSubstr("exceeds a3 + a4 = 0.92 m"));
  }
}

TEST(Kinematics, CoincidentElbowsAreRefused) {
  // With a3 = a4 the elbows may not coincide: P would be anywhere on a circle.
  Parameters p;
  p.base_distance = 0.4;
  const double q1 = std::acos(0.4 / (2 * 0.46));  // puts E1 on E2 with q2 = pi - q1
  const Assembly a = try_assemble(p, Vec2(q1, M_PI - q1));
  EXPECT_EQ(a.status, AssemblyStatus::too_close);
  EXPECT_THROW(calc_sigma(p, Vec2(q1, M_PI - q1)), AssemblyError);
}

TEST(Kinematics, NonFiniteAnglesAreUnassemblableNotNan) {
  const Parameters p;
  const Assembly a = try_assemble(p, Vec2(std::numeric_limits<double>::quiet_NaN(), 1.0));
  EXPECT_NE(a.status, AssemblyStatus::ok);
  EXPECT_TRUE(a.q_full.allFinite());
}

/// q2 at which |E1 - E2| = fraction * (a3 + a4) for the given q1, by bisection
/// on the elbow distance (monotone over the bracket used here).
double q2_at_elbow_distance(const Parameters& p, double q1, double fraction) {
  const double target = fraction * (p.links[2].length + p.links[3].length);
  double lo = 100.0 * kDeg, hi = 0.0;  // distance shrinks as q2 grows from 0 to 100 deg at q1 = 120 deg
  for (int i = 0; i < 200; ++i) {
    const double mid = 0.5 * (lo + hi);
    (try_assemble(p, Vec2(q1, mid)).elbow_distance < target ? lo : hi) = mid;
  }
  return 0.5 * (lo + hi);
}

TEST(Kinematics, NearlyStretchedDistalLinksAreSingular) {
  // At |E1 - E2| -> a3 + a4 links 3 and 4 become collinear: the parallel
  // singularity. Assembly still succeeds; rho is refused with the margin.
  const Parameters p;
  const double q1 = 120.0 * kDeg;
  const Vec2 q(q1, q2_at_elbow_distance(p, q1, 1.0 - 1e-6));
  const Vec4 qf = calc_sigma(p, q);
  const double margin = calc_singularity_margin(p, qf);
  EXPECT_LT(margin, 1e-2);
  try {
    calc_rho(p, qf);
    FAIL() << "calc_rho accepted a singular configuration";
  } catch (const SingularityError& e) {
    EXPECT_DOUBLE_EQ(e.margin(), margin);
    EXPECT_DOUBLE_EQ(e.threshold(), p.singularity_threshold);
    EXPECT_THAT(e.what(), HasSubstr("singularity_threshold"));
  }
  ChainState c;
  EXPECT_THROW(calc_chain_state(p, q, Vec2::Zero(), &c), SingularityError);
  EXPECT_THROW(calc_rho_dot(p, qf, Vec2(1.0, 0.0)), SingularityError);
}

TEST(Kinematics, ThresholdIsConfigurable) {
  Parameters p;
  const Vec4 qf = calc_sigma(p, fivebar::testing::paper_initial());
  const double margin = calc_singularity_margin(p, qf);
  p.singularity_threshold = margin * 1.01;
  EXPECT_THROW(calc_rho(p, qf), SingularityError);
  p.singularity_threshold = margin * 0.99;
  EXPECT_NO_THROW(calc_rho(p, qf));
}

}  // namespace
}  // namespace fivebar::model
