#include "model/serial_dynamics.hpp"

#include <cmath>
#include <random>
#include <vector>

#include <Eigen/Eigenvalues>
#include <gtest/gtest.h>

#include "support/eigen_compare.hpp"
#include "support/finite_difference.hpp"

namespace fivebar::model {
namespace {

using fivebar::testing::central_jacobian;
using fivebar::testing::matrices_near;

struct SerialState {
  Vec4 q;
  Vec4 dq;
};

/// Arbitrary serial-arm states: the open arms take any q', so sample all of
/// [-pi, pi]^4 and dq' in [-3, 3]^4 (seeded).
std::vector<SerialState> serial_states(int count) {
  std::mt19937 rng(7u);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  std::uniform_real_distribution<double> rate(-3.0, 3.0);
  std::vector<SerialState> out;
  for (int i = 0; i < count; ++i) {
    SerialState s;
    for (int k = 0; k < 4; ++k) {
      s.q(k) = angle(rng);
      s.dq(k) = rate(rng);
    }
    out.push_back(s);
  }
  return out;
}

/// Independent route to D': assemble sum_i m_i Jv_i^T Jv_i + I_i Jw_i^T Jw_i
/// from each link's centre-of-mass and angular-velocity Jacobians, written
/// from the geometry, not from the closed-form arm formula.
Mat4 mass_matrix_from_link_jacobians(const Parameters& p, const Vec4& q) {
  const double t1 = q(0), t2 = q(1), t13 = q(0) + q(2), t24 = q(1) + q(3);
  const double a1 = p.links[0].length, a2 = p.links[1].length;
  Eigen::Matrix<double, 2, 4> jv[4];
  Eigen::Matrix<double, 1, 4> jw[4];
  for (auto& j : jv) j.setZero();
  for (auto& j : jw) j.setZero();
  // link 1: com at l1 (cos q1, sin q1)
  jv[0].col(0) << -p.links[0].com * std::sin(t1), p.links[0].com * std::cos(t1);
  jw[0] << 1, 0, 0, 0;
  // link 2: com at O2 + l2 (cos q2, sin q2)
  jv[1].col(1) << -p.links[1].com * std::sin(t2), p.links[1].com * std::cos(t2);
  jw[1] << 0, 1, 0, 0;
  // link 3: com at E1 + l3 (cos(q1+q3), sin(q1+q3))
  const double l3 = p.links[2].com;
  jv[2].col(0) << -a1 * std::sin(t1) - l3 * std::sin(t13), a1 * std::cos(t1) + l3 * std::cos(t13);
  jv[2].col(2) << -l3 * std::sin(t13), l3 * std::cos(t13);
  jw[2] << 1, 0, 1, 0;
  // link 4: com at E2 + l4 (cos(q2+q4), sin(q2+q4))
  const double l4 = p.links[3].com;
  jv[3].col(1) << -a2 * std::sin(t2) - l4 * std::sin(t24), a2 * std::cos(t2) + l4 * std::cos(t24);
  jv[3].col(3) << -l4 * std::sin(t24), l4 * std::cos(t24);
  jw[3] << 0, 1, 0, 1;
  Mat4 d = Mat4::Zero();
  for (std::size_t i = 0; i < 4; ++i) {
    const int k = static_cast<int>(i);
    d += p.links[i].mass * jv[k].transpose() * jv[k] + p.links[i].inertia * jw[k].transpose() * jw[k];
  }
  return d;
}

/// dD'/dq'_i by central differences, step h.
Mat4 mass_matrix_partial(const Parameters& p, const Vec4& q, int i, double h) {
  Vec4 qp = q, qm = q;
  qp(i) += h;
  qm(i) -= h;
  return (calc_serial_mass_matrix(p, qp) - calc_serial_mass_matrix(p, qm)) / (2.0 * h);
}

// Central differences with h = 1e-5 on entries of size ~0.2 kg m^2 and unit
// angular scale: truncation ~ h^2/6 * |D'''| ~ 3e-12, round-off ~ eps |D| / h
// ~ 5e-12. 1e-9 bounds both with margin.
constexpr double kFdStep = 1e-5;
constexpr double kFdTol = 1e-9;

TEST(SerialDynamics, MassMatrixIsSymmetricPositiveDefinite) {
  const Parameters p;
  for (const SerialState& s : serial_states(200)) {
    const Mat4 d = calc_serial_mass_matrix(p, s.q);
    EXPECT_TRUE(matrices_near(d, d.transpose(), 0.0));
    const Eigen::SelfAdjointEigenSolver<Mat4> eig(d);
    EXPECT_GT(eig.eigenvalues().minCoeff(), 0.0);
  }
}

TEST(SerialDynamics, MassMatrixEqualsAssemblyFromLinkJacobians) {
  const Parameters p;
  // Two evaluations of the same sums in a different order: ~10 eps * |D'|.
  for (const SerialState& s : serial_states(200)) {
    EXPECT_TRUE(matrices_near(calc_serial_mass_matrix(p, s.q), mass_matrix_from_link_jacobians(p, s.q), 1e-12));
  }
}

TEST(SerialDynamics, CoriolisMatrixIsChristoffelFormOfMassMatrix) {
  const Parameters p;
  for (const SerialState& s : serial_states(50)) {
    Mat4 partial[4];
    for (int i = 0; i < 4; ++i) partial[i] = mass_matrix_partial(p, s.q, i, kFdStep);
    // C'_kj = sum_i 1/2 (dD_kj/dq_i + dD_ki/dq_j - dD_ij/dq_k) dq_i
    Mat4 c = Mat4::Zero();
    for (int k = 0; k < 4; ++k)
      for (int j = 0; j < 4; ++j)
        for (int i = 0; i < 4; ++i)
          c(k, j) += 0.5 * (partial[i](k, j) + partial[j](k, i) - partial[k](i, j)) * s.dq(i);
    // dq' entries up to 3 rad/s and four terms: scale the FD tolerance by 12.
    EXPECT_TRUE(matrices_near(calc_serial_coriolis_matrix(p, s.q, s.dq), c, 12.0 * kFdTol));
  }
}

TEST(SerialDynamics, MassMatrixRateMinusTwiceCoriolisIsSkewSymmetric) {
  const Parameters p;
  for (const SerialState& s : serial_states(50)) {
    Mat4 d_dot = Mat4::Zero();
    for (int i = 0; i < 4; ++i) d_dot += mass_matrix_partial(p, s.q, i, kFdStep) * s.dq(i);
    const Mat4 n = d_dot - 2.0 * calc_serial_coriolis_matrix(p, s.q, s.dq);
    EXPECT_TRUE(matrices_near(n, -n.transpose(), 12.0 * kFdTol));
  }
}

TEST(SerialDynamics, CoriolisTorqueIsMatrixTimesVelocity) {
  const Parameters p;
  // Same products in a different order: ~10 eps * |C'| |dq'|.
  for (const SerialState& s : serial_states(100)) {
    const Vec4 product = calc_serial_coriolis_matrix(p, s.q, s.dq) * s.dq;
    EXPECT_TRUE(matrices_near(calc_serial_coriolis_torque(p, s.q, s.dq), product, 1e-13));
  }
}

TEST(SerialDynamics, GravityIsGradientOfPotential) {
  const Parameters p;
  // V ~ 2 J; central differences at h = 1e-5: truncation ~ h^2 |V'''| / 6 ~
  // 3e-11, round-off ~ eps |V| / h ~ 4e-11, so 1e-9.
  for (const SerialState& s : serial_states(100)) {
    const Eigen::Matrix<double, 1, 4> grad = central_jacobian<1, 4>(
        [&](const Vec4& q) { return Eigen::Matrix<double, 1, 1>(calc_potential_energy(p, q)); }, s.q, kFdStep);
    EXPECT_TRUE(matrices_near(calc_serial_gravity(p, s.q), grad.transpose(), kFdTol));
  }
}

/// D'(q') a + C'(q', v) v + g'(q'), the serial dynamics at fixed a and v.
Vec4 serial_dynamics(const Parameters& p, const Vec4& q, const Vec4& v, const Vec4& a) {
  return calc_serial_mass_matrix(p, q) * a + calc_serial_coriolis_torque(p, q, v) + calc_serial_gravity(p, q);
}

TEST(SerialDynamics, PositionJacobianMatchesFiniteDifferences) {
  const Parameters p;
  const std::vector<SerialState> states = serial_states(60);
  for (std::size_t n = 0; n + 1 < states.size(); ++n) {
    const Vec4& q = states[n].q;
    const Vec4& v = states[n].dq;
    const Vec4 a = 10.0 * states[n + 1].dq;  // accelerations up to 30 rad/s^2
    const Mat4 fd = central_jacobian<4, 4>([&](const Vec4& x) { return serial_dynamics(p, x, v, a); }, q, kFdStep);
    // terms up to ~10 N m: scale the FD tolerance by 10.
    EXPECT_TRUE(matrices_near(calc_serial_dynamics_jacobian_q(p, calc_joint_trig(q), v, a), fd, 10.0 * kFdTol));
  }
}

TEST(SerialDynamics, VelocityJacobianOfCoriolisTorqueMatchesFiniteDifferences) {
  const Parameters p;
  for (const SerialState& s : serial_states(60)) {
    const Mat4 fd = central_jacobian<4, 4>([&](const Vec4& v) { return calc_serial_coriolis_torque(p, s.q, v); }, s.dq,
                                           kFdStep);
    // quadratic in v: central differences are exact up to round-off.
    EXPECT_TRUE(matrices_near(calc_serial_coriolis_jacobian_v(p, calc_joint_trig(s.q), s.dq), fd, kFdTol));
  }
}

TEST(SerialDynamics, KineticEnergyOfAPureRotationIsHalfInertiaAboutTheJoint) {
  // Limiting case: arm A rigid (dq3 = 0) spinning about O1 at w. Then
  // T = 1/2 w^2 (I1 + m1 l1^2 + I3 + m3 |O1 - com3|^2) by the parallel-axis theorem.
  const Parameters p;
  const Vec4 q(0.3, 1.0, -0.7, 0.2);
  const Vec4 dq(2.0, 0.0, 0.0, 0.0);
  const double a1 = p.links[0].length, l3 = p.links[2].com;
  const double r3_sq = a1 * a1 + l3 * l3 + 2.0 * a1 * l3 * std::cos(q(2));
  const double j = p.links[0].inertia + p.links[0].mass * p.links[0].com * p.links[0].com +
                   p.links[2].inertia + p.links[2].mass * r3_sq;
  EXPECT_NEAR(calc_kinetic_energy(p, q, dq), 0.5 * j * 4.0, 1e-14);
}

TEST(SerialDynamics, PotentialEnergyIsZeroWithArmsHorizontalAndStraight) {
  // Limiting case: every centre of mass on the base line y = 0.
  const Parameters p;
  EXPECT_NEAR(calc_potential_energy(p, Vec4(0.0, M_PI, 0.0, 0.0)), 0.0, 1e-15);
}

}  // namespace
}  // namespace fivebar::model
