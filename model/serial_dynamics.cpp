#include "model/serial_dynamics.hpp"

#include "model/fault_injection.hpp"

#include <cmath>

namespace fivebar::model {
namespace {

/// One serial arm: its links and the trigonometry of its two joints.
struct ArmView {
  int proximal;  ///< q' index and link index of the proximal link (q1 or q2)
  int distal;    ///< q' index and link index of the distal link (q3 or q4)
  const Link& lp;
  const Link& ld;
  double c_theta, s_theta;  ///< cos, sin of the proximal angle
  double c_alpha, s_alpha;  ///< cos, sin of the relative distal angle
  double c_sum, s_sum;      ///< cos, sin of the absolute distal angle
};

ArmView arm_a(const Parameters& p, const JointTrig& t) {
  return {0, 2, p.links[0], p.links[2], t.c1, t.s1, t.c3, t.s3, t.c13, t.s13};
}
ArmView arm_b(const Parameters& p, const JointTrig& t) {
  return {1, 3, p.links[1], p.links[3], t.c2, t.s2, t.c4, t.s4, t.c24, t.s24};
}

/// K = m_d a_p l_d, the coupling coefficient of a two-link arm [kg m^2].
double coupling(const ArmView& arm) { return arm.ld.mass * arm.lp.length * arm.ld.com; }

/// h = -m_d a_p l_d sin(alpha), the one Coriolis coefficient of a two-link arm.
double coriolis_coefficient(const ArmView& arm) {
  return -arm.ld.mass * arm.lp.length * arm.ld.com * arm.s_alpha;
}

void add_arm_mass(const ArmView& arm, Mat4* d) {
  const double k = arm.ld.mass * arm.lp.length * arm.ld.com * arm.c_alpha;
  const double m22 = arm.ld.mass * arm.ld.com * arm.ld.com + arm.ld.inertia;
  (*d)(arm.proximal, arm.proximal) = arm.lp.mass * arm.lp.com * arm.lp.com + arm.lp.inertia +
                                     arm.ld.mass * arm.lp.length * arm.lp.length + m22 + 2.0 * k;
  if (fault::on(fault::Fault::mass_coupling_factor) && arm.proximal == 1) (*d)(1, 1) -= k;
  if (fault::on(fault::Fault::inertia_about_joint) && arm.proximal == 0) (*d)(0, 0) += arm.lp.mass * arm.lp.com * arm.lp.com;
  (*d)(arm.proximal, arm.distal) = m22 + k;
  (*d)(arm.distal, arm.proximal) = m22 + k;
  (*d)(arm.distal, arm.distal) = m22;
}

void add_arm_coriolis_torque(const ArmView& arm, const Vec4& dq, Vec4* tau) {
  const double h = coriolis_coefficient(arm);
  const double dtheta = dq(arm.proximal);
  const double dalpha = dq(arm.distal);
  (*tau)(arm.proximal) = h * dalpha * (2.0 * dtheta + dalpha);
  (*tau)(arm.distal) = -h * dtheta * dtheta;
  if (fault::on(fault::Fault::coriolis_sign) && arm.distal == 2) (*tau)(2) = -(*tau)(2);
}

void add_arm_gravity(const ArmView& arm, double g0, Vec4* g) {
  double distal = g0 * arm.ld.mass * arm.ld.com * arm.c_sum;
  if (fault::on(fault::Fault::gravity_distal_angle) && arm.distal == 3) distal = g0 * arm.ld.mass * arm.ld.com * arm.c_alpha;
  const double lever = fault::on(fault::Fault::gravity_lever_arm) && arm.proximal == 0 ? arm.lp.length : arm.lp.com;
  (*g)(arm.proximal) = g0 * (arm.lp.mass * lever + arm.ld.mass * arm.lp.length) * arm.c_theta + distal;
  (*g)(arm.distal) = distal;
}

}  // namespace

Mat4 calc_serial_mass_matrix(const Parameters& p, const JointTrig& t) {
  Mat4 d = Mat4::Zero();
  add_arm_mass(arm_a(p, t), &d);
  add_arm_mass(arm_b(p, t), &d);
  return d;
}

Mat4 calc_serial_mass_matrix(const Parameters& p, const Vec4& q_full) {
  return calc_serial_mass_matrix(p, calc_joint_trig(q_full));
}

Mat4 calc_serial_coriolis_matrix(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  const JointTrig t = calc_joint_trig(q_full);
  Mat4 c = Mat4::Zero();
  for (const ArmView& arm : {arm_a(p, t), arm_b(p, t)}) {
    const double h = coriolis_coefficient(arm);
    const double dtheta = dq_full(arm.proximal);
    const double dalpha = dq_full(arm.distal);
    c(arm.proximal, arm.proximal) = h * dalpha;
    c(arm.proximal, arm.distal) = h * (dtheta + dalpha);
    c(arm.distal, arm.proximal) = -h * dtheta;
  }
  return c;
}

Vec4 calc_serial_coriolis_torque(const Parameters& p, const JointTrig& t, const Vec4& dq_full) {
  Vec4 tau;
  add_arm_coriolis_torque(arm_a(p, t), dq_full, &tau);
  add_arm_coriolis_torque(arm_b(p, t), dq_full, &tau);
  return tau;
}

Vec4 calc_serial_coriolis_torque(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  return calc_serial_coriolis_torque(p, calc_joint_trig(q_full), dq_full);
}

Vec4 calc_serial_gravity(const Parameters& p, const JointTrig& t) {
  Vec4 g;
  add_arm_gravity(arm_a(p, t), p.gravity, &g);
  add_arm_gravity(arm_b(p, t), p.gravity, &g);
  return g;
}

Vec4 calc_serial_gravity(const Parameters& p, const Vec4& q_full) {
  return calc_serial_gravity(p, calc_joint_trig(q_full));
}

Mat4 calc_serial_dynamics_jacobian_q(const Parameters& p, const JointTrig& t, const Vec4& v, const Vec4& a) {
  Mat4 j = Mat4::Zero();
  for (const ArmView& arm : {arm_a(p, t), arm_b(p, t)}) {
    const int i = arm.proximal;
    const int k = arm.distal;
    const double kk = coupling(arm);
    const double b = p.gravity * arm.ld.mass * arm.ld.com;
    const double g_prox = p.gravity * (arm.lp.mass * arm.lp.com + arm.ld.mass * arm.lp.length);
    // D' a depends on alpha through cos alpha only
    j(i, k) += -kk * arm.s_alpha * (2.0 * a(i) + a(k));
    j(k, k) += -kk * arm.s_alpha * a(i);
    // C' v v through h = -K sin alpha, dh/dalpha = -K cos alpha
    j(i, k) += -kk * arm.c_alpha * v(k) * (2.0 * v(i) + v(k));
    j(k, k) += kk * arm.c_alpha * v(i) * v(i);
    // g'
    j(i, i) += -g_prox * arm.s_theta - b * arm.s_sum;
    j(i, k) += -b * arm.s_sum;
    j(k, i) += -b * arm.s_sum;
    j(k, k) += -b * arm.s_sum;
  }
  return j;
}

Mat4 calc_serial_coriolis_jacobian_v(const Parameters& p, const JointTrig& t, const Vec4& v) {
  Mat4 j = Mat4::Zero();
  for (const ArmView& arm : {arm_a(p, t), arm_b(p, t)}) {
    const int i = arm.proximal;
    const int k = arm.distal;
    const double h = coriolis_coefficient(arm);
    j(i, i) = 2.0 * h * v(k);
    j(i, k) = 2.0 * h * (v(i) + v(k));
    j(k, i) = -2.0 * h * v(i);
  }
  return j;
}

double calc_kinetic_energy(const Parameters& p, const JointTrig& t, const Vec4& dq_full) {
  double e = 0.5 * dq_full.dot(calc_serial_mass_matrix(p, t) * dq_full);
  if (fault::on(fault::Fault::kinetic_inertia_dropped)) e -= 0.5 * p.links[2].inertia * (dq_full(0) + dq_full(2)) * (dq_full(0) + dq_full(2));
  return e;
}

double calc_kinetic_energy(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  return calc_kinetic_energy(p, calc_joint_trig(q_full), dq_full);
}

double calc_potential_energy(const Parameters& p, const JointTrig& t) {
  const Link& l1 = p.links[0];
  const Link& l2 = p.links[1];
  const Link& l3 = p.links[2];
  const Link& l4 = p.links[3];
  const double y = l1.mass * l1.com * t.s1 + l2.mass * l2.com * t.s2 +
                   l3.mass * (l1.length * t.s1 + (fault::on(fault::Fault::potential_com) ? l3.length : l3.com) * t.s13) +
                   l4.mass * (l2.length * t.s2 + l4.com * t.s24);
  return p.gravity * y;
}

double calc_potential_energy(const Parameters& p, const Vec4& q_full) { return calc_potential_energy(p, calc_joint_trig(q_full)); }

double calc_total_energy(const Parameters& p, const JointTrig& t, const Vec4& dq_full) {
  return calc_kinetic_energy(p, t, dq_full) + calc_potential_energy(p, t);
}

double calc_total_energy(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  return calc_total_energy(p, calc_joint_trig(q_full), dq_full);
}

}  // namespace fivebar::model
