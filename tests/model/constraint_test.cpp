#include "model/constraint.hpp"

#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "model/kinematics.hpp"
#include "support/eigen_compare.hpp"
#include "support/finite_difference.hpp"

namespace fivebar::model {
namespace {

using fivebar::testing::central_jacobian;
using fivebar::testing::matrices_near;

struct State {
  Vec4 q;
  Vec4 dq;
};

/// phi and its derivatives are defined for any q' (on or off the manifold).
std::vector<State> states(int count) {
  std::mt19937 rng(11u);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_real_distribution<double> rate(-3.0, 3.0);
  std::vector<State> out(static_cast<std::size_t>(count));
  for (State& s : out) {
    for (int k = 0; k < 4; ++k) {
      s.q(k) = angle(rng);
      s.dq(k) = rate(rng);
    }
  }
  return out;
}

// Central differences, h = 1e-5, on phi of size ~1 m: truncation ~ h^2/6 ~
// 2e-11, round-off ~ eps / h ~ 2e-11; 1e-9 bounds both.
constexpr double kH = 1e-5;
constexpr double kTol = 1e-9;

TEST(Constraint, JacobianMatchesFiniteDifferences) {
  const Parameters p;
  for (const State& s : states(100)) {
    const Mat24 fd = central_jacobian<2, 4>([&](const Vec4& q) { return calc_constraint(p, q); }, s.q, kH);
    EXPECT_TRUE(matrices_near(calc_constraint_jacobian(p, s.q), fd, kTol));
  }
}

TEST(Constraint, JacobianRateMatchesFiniteDifferenceAlongTheMotion) {
  const Parameters p;
  // d/dt Phi_q(q' + t dq') at t = 0; |dq'| <= 3 rad/s scales the tolerance by 3.
  for (const State& s : states(100)) {
    const Mat24 fd = (calc_constraint_jacobian(p, s.q + kH * s.dq) -
                      calc_constraint_jacobian(p, s.q - kH * s.dq)) / (2.0 * kH);
    EXPECT_TRUE(matrices_near(calc_constraint_jacobian_dot(p, s.q, s.dq), fd, 9.0 * kTol));
  }
}

TEST(Constraint, BiasIsSecondDerivativeOfPhiAtZeroAcceleration) {
  const Parameters p;
  // Along q'(t) = q' + t dq' (ddq' = 0), d^2 phi/dt^2 = gamma. Second central
  // difference with h = 1e-4: truncation ~ h^2/12 |phi''''| |dq'|^4 ~ 1e-7,
  // round-off ~ 4 eps / h^2 ~ 1e-7; 1e-6 bounds both.
  const double h = 1e-4;
  for (const State& s : states(100)) {
    const Vec2 fd = (calc_constraint(p, s.q + h * s.dq) - 2.0 * calc_constraint(p, s.q) +
                     calc_constraint(p, s.q - h * s.dq)) / (h * h);
    EXPECT_TRUE(matrices_near(calc_constraint_bias(p, s.q, s.dq), fd, 1e-6));
  }
}

TEST(Constraint, BiasIsJacobianRateTimesVelocity) {
  const Parameters p;
  for (const State& s : states(100)) {
    const Vec2 product = calc_constraint_jacobian_dot(p, s.q, s.dq) * s.dq;
    EXPECT_TRUE(matrices_near(calc_constraint_bias(p, s.q, s.dq), product, 1e-13));
  }
}

TEST(Constraint, WeightedHessianMatchesFiniteDifferencesOfJacobian) {
  const Parameters p;
  const Vec2 w(0.7, -1.3);
  for (const State& s : states(100)) {
    const Mat4 fd = central_jacobian<4, 4>(
        [&](const Vec4& q) { return Vec4(calc_constraint_jacobian(p, q).transpose() * w); }, s.q, kH);
    EXPECT_TRUE(matrices_near(calc_constraint_hessian(p, calc_joint_trig(s.q), w), fd, 2.0 * kTol));
  }
}

TEST(Constraint, VelocityConstraintJacobianIsJacobianRate) {
  // d/dq' (Phi_q v) at fixed v, by finite differences, equals Phi_q_dot along v.
  const Parameters p;
  for (const State& s : states(100)) {
    const Mat24 fd =
        central_jacobian<2, 4>([&](const Vec4& q) { return Vec2(calc_constraint_jacobian(p, q) * s.dq); }, s.q, kH);
    EXPECT_TRUE(matrices_near(calc_constraint_jacobian_dot(p, calc_joint_trig(s.q), s.dq), fd, 9.0 * kTol));
  }
}

TEST(Constraint, BiasPositionJacobianMatchesFiniteDifferences) {
  const Parameters p;
  for (const State& s : states(100)) {
    const Mat24 fd = central_jacobian<2, 4>([&](const Vec4& q) { return calc_constraint_bias(p, q, s.dq); }, s.q, kH);
    // gamma up to ~4 * 0.46 * 36 ~ 70 m/s^2: scale the tolerance by 70.
    EXPECT_TRUE(matrices_near(calc_constraint_bias_jacobian_q(p, calc_joint_trig(s.q), s.dq), fd, 70.0 * kTol));
  }
}

TEST(Constraint, ResidualIsDifferenceOfTheTwoArmEnds) {
  const Parameters p;
  for (const State& s : states(50)) {
    const Vec2 gap = calc_effector_position(p, s.q, Arm::a) - calc_effector_position(p, s.q, Arm::b);
    EXPECT_TRUE(matrices_near(calc_constraint(p, s.q), gap, 1e-15));
  }
}

}  // namespace
}  // namespace fivebar::model
