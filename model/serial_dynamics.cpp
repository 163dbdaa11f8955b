#include "model/serial_dynamics.hpp"

#include <cmath>

namespace fivebar::model {
namespace {

/// Index of each arm's coordinates and links in q' and Parameters::links.
struct ArmIndex {
  int proximal;  // q' index and link index of the proximal link (q1 or q2)
  int distal;    // q' index and link index of the distal link (q3 or q4)
};
constexpr ArmIndex kArms[2] = {{0, 2}, {1, 3}};

const Link& link_at(const Parameters& p, int i) { return p.links[static_cast<std::size_t>(i)]; }

/// 2x2 inertia matrix of one serial arm in its own (theta, alpha) coordinates.
Mat2 arm_mass_matrix(const Link& lp, const Link& ld, double alpha) {
  const double k = ld.mass * lp.length * ld.com * std::cos(alpha);
  const double m22 = ld.mass * ld.com * ld.com + ld.inertia;
  Mat2 m;
  m(0, 0) = lp.mass * lp.com * lp.com + lp.inertia + ld.mass * lp.length * lp.length + m22 + 2.0 * k;
  m(0, 1) = m22 + k;
  m(1, 0) = m(0, 1);
  m(1, 1) = m22;
  return m;
}

/// h = -m_d a_p l_d sin(alpha), the one Coriolis coefficient of a two-link arm.
double arm_coriolis_coefficient(const Link& lp, const Link& ld, double alpha) {
  return -ld.mass * lp.length * ld.com * std::sin(alpha);
}

}  // namespace

Mat4 calc_serial_mass_matrix(const Parameters& p, const Vec4& q_full) {
  Mat4 d = Mat4::Zero();
  for (const ArmIndex& arm : kArms) {
    const Mat2 m = arm_mass_matrix(link_at(p, arm.proximal), link_at(p, arm.distal), q_full(arm.distal));
    d(arm.proximal, arm.proximal) = m(0, 0);
    d(arm.proximal, arm.distal) = m(0, 1);
    d(arm.distal, arm.proximal) = m(1, 0);
    d(arm.distal, arm.distal) = m(1, 1);
  }
  return d;
}

Mat4 calc_serial_coriolis_matrix(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  Mat4 c = Mat4::Zero();
  for (const ArmIndex& arm : kArms) {
    const double h = arm_coriolis_coefficient(link_at(p, arm.proximal), link_at(p, arm.distal),
                                              q_full(arm.distal));
    const double dtheta = dq_full(arm.proximal);
    const double dalpha = dq_full(arm.distal);
    c(arm.proximal, arm.proximal) = h * dalpha;
    c(arm.proximal, arm.distal) = h * (dtheta + dalpha);
    c(arm.distal, arm.proximal) = -h * dtheta;
  }
  return c;
}

Vec4 calc_serial_coriolis_torque(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  Vec4 tau;
  for (const ArmIndex& arm : kArms) {
    const double h = arm_coriolis_coefficient(link_at(p, arm.proximal), link_at(p, arm.distal),
                                              q_full(arm.distal));
    const double dtheta = dq_full(arm.proximal);
    const double dalpha = dq_full(arm.distal);
    tau(arm.proximal) = h * dalpha * (2.0 * dtheta + dalpha);
    tau(arm.distal) = -h * dtheta * dtheta;
  }
  return tau;
}

Vec4 calc_serial_gravity(const Parameters& p, const Vec4& q_full) {
  Vec4 g;
  for (const ArmIndex& arm : kArms) {
    const Link& lp = link_at(p, arm.proximal);
    const Link& ld = link_at(p, arm.distal);
    const double theta = q_full(arm.proximal);
    const double distal = p.gravity * ld.mass * ld.com * std::cos(theta + q_full(arm.distal));
    g(arm.proximal) = p.gravity * (lp.mass * lp.com + ld.mass * lp.length) * std::cos(theta) + distal;
    g(arm.distal) = distal;
  }
  return g;
}

double calc_kinetic_energy(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  return 0.5 * dq_full.dot(calc_serial_mass_matrix(p, q_full) * dq_full);
}

double calc_potential_energy(const Parameters& p, const Vec4& q_full) {
  double v = 0.0;
  for (const ArmIndex& arm : kArms) {
    const Link& lp = link_at(p, arm.proximal);
    const Link& ld = link_at(p, arm.distal);
    const double theta = q_full(arm.proximal);
    const double y_proximal = lp.com * std::sin(theta);
    const double y_distal = lp.length * std::sin(theta) + ld.com * std::sin(theta + q_full(arm.distal));
    v += p.gravity * (lp.mass * y_proximal + ld.mass * y_distal);
  }
  return v;
}

double calc_total_energy(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  return calc_kinetic_energy(p, q_full, dq_full) + calc_potential_energy(p, q_full);
}

}  // namespace fivebar::model
