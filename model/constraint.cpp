#include "model/constraint.hpp"

#include "model/fault_injection.hpp"

namespace fivebar::model {
namespace {

struct Lengths {
  double a1, a2, a3, a4;
};
Lengths lengths(const Parameters& p) {
  return {p.links[0].length, p.links[1].length, p.links[2].length, p.links[3].length};
}

/// Absolute angular rates of the four links: q1, q2, q1+q3, q2+q4 [rad/s].
struct Rates {
  double w1, w2, w13, w24;
};
Rates rates(const Vec4& dq) { return {dq(0), dq(1), dq(0) + dq(2), dq(1) + dq(3)}; }

/// a_i times the squared absolute rate of each link: the magnitudes of the
/// centripetal terms in gamma and in its position Jacobian [m/s^2].
struct Centripetal {
  double k1, k2, k3, k4;
};
Centripetal centripetal(const Parameters& p, const Vec4& dq) {
  const Lengths a = lengths(p);
  const Rates w = rates(dq);
  return {a.a1 * w.w1 * w.w1, a.a2 * w.w2 * w.w2, a.a3 * w.w13 * w.w13, a.a4 * w.w24 * w.w24};
}

}  // namespace

Vec2 calc_constraint(const Parameters& p, const JointTrig& t) {
  const Lengths a = lengths(p);
  const double s13 = fault::on(fault::Fault::constraint_relative_angle) ? t.s3 : t.s13;
  return {a.a1 * t.c1 + a.a3 * t.c13 - p.base_distance - a.a2 * t.c2 - a.a4 * t.c24,
          a.a1 * t.s1 + a.a3 * s13 - a.a2 * t.s2 - a.a4 * t.s24};
}

Vec2 calc_constraint(const Parameters& p, const Vec4& q_full) {
  return calc_constraint(p, calc_joint_trig(q_full));
}

Mat24 calc_constraint_jacobian(const Parameters& p, const JointTrig& t) {
  const Lengths a = lengths(p);
  Mat24 j;
  j << -a.a1 * t.s1 - a.a3 * t.s13, a.a2 * t.s2 + a.a4 * t.s24, -a.a3 * t.s13, a.a4 * t.s24,
      a.a1 * t.c1 + a.a3 * t.c13, -a.a2 * t.c2 - a.a4 * t.c24, a.a3 * t.c13, -a.a4 * t.c24;
  if (fault::on(fault::Fault::jacobian_absolute_angle)) j(1, 2) = a.a3 * t.c1;
  return j;
}

Mat24 calc_constraint_jacobian(const Parameters& p, const Vec4& q_full) {
  return calc_constraint_jacobian(p, calc_joint_trig(q_full));
}

Mat24 calc_constraint_jacobian_dot(const Parameters& p, const JointTrig& t, const Vec4& dq_full) {
  const Lengths a = lengths(p);
  const Rates w = rates(dq_full);
  Mat24 jd;
  jd << -a.a1 * t.c1 * w.w1 - a.a3 * t.c13 * w.w13, a.a2 * t.c2 * w.w2 + a.a4 * t.c24 * w.w24,
      -a.a3 * t.c13 * w.w13, a.a4 * t.c24 * w.w24,
      -a.a1 * t.s1 * w.w1 - a.a3 * t.s13 * w.w13, a.a2 * t.s2 * w.w2 + a.a4 * t.s24 * w.w24,
      -a.a3 * t.s13 * w.w13, a.a4 * t.s24 * w.w24;
  return jd;
}

Mat24 calc_constraint_jacobian_dot(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  return calc_constraint_jacobian_dot(p, calc_joint_trig(q_full), dq_full);
}

Mat4 calc_constraint_hessian(const Parameters& p, const JointTrig& t, const Vec2& w) {
  // Each arm's block of d^2 phi / dq'^2 is [[x_p + x_d, x_d], [x_d, x_d]]
  // with x = -(position of the link's far end relative to its joint),
  // signed + for arm A and - for arm B (phi = end of arm A - end of arm B).
  const Lengths a = lengths(p);
  const double xa1 = -(w(0) * a.a1 * t.c1 + w(1) * a.a1 * t.s1);
  const double xa3 = -(w(0) * a.a3 * t.c13 + w(1) * a.a3 * t.s13);
  const double xb2 = w(0) * a.a2 * t.c2 + w(1) * a.a2 * t.s2;
  const double xb4 = w(0) * a.a4 * t.c24 + w(1) * a.a4 * t.s24;
  Mat4 h = Mat4::Zero();
  h(0, 0) = xa1 + xa3;
  h(0, 2) = h(2, 0) = h(2, 2) = xa3;
  h(1, 1) = xb2 + xb4;
  h(1, 3) = h(3, 1) = h(3, 3) = xb4;
  return h;
}

Mat24 calc_constraint_bias_jacobian_q(const Parameters& p, const JointTrig& t, const Vec4& dq_full) {
  const auto [k1, k2, k3, k4] = centripetal(p, dq_full);
  Mat24 j;
  j << k1 * t.s1 + k3 * t.s13, -k2 * t.s2 - k4 * t.s24, k3 * t.s13, -k4 * t.s24,
      -k1 * t.c1 - k3 * t.c13, k2 * t.c2 + k4 * t.c24, -k3 * t.c13, k4 * t.c24;
  return j;
}

Vec2 calc_constraint_bias(const Parameters& p, const JointTrig& t, const Vec4& dq_full) {
  const auto [k1, k2, k3, k4] = centripetal(p, dq_full);
  const double k3x = fault::on(fault::Fault::bias_term_dropped) ? 0.0 : k3;
  return {-k1 * t.c1 - k3x * t.c13 + k2 * t.c2 + k4 * t.c24,
          -k1 * t.s1 - k3 * t.s13 + k2 * t.s2 + k4 * t.s24};
}

Vec2 calc_constraint_bias(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  return calc_constraint_bias(p, calc_joint_trig(q_full), dq_full);
}

}  // namespace fivebar::model
