#include "model/constraint.hpp"

#include <cmath>

namespace fivebar::model {
namespace {

/// Link lengths and the four absolute link angles' sines and cosines.
struct Chain {
  double a1, a2, a3, a4;
  double c1, s1, c2, s2, c13, s13, c24, s24;
};

Chain make_chain(const Parameters& p, const Vec4& q) {
  const double t13 = q(0) + q(2);
  const double t24 = q(1) + q(3);
  return {p.links[0].length, p.links[1].length, p.links[2].length, p.links[3].length,
          std::cos(q(0)),    std::sin(q(0)),    std::cos(q(1)),    std::sin(q(1)),
          std::cos(t13),     std::sin(t13),     std::cos(t24),     std::sin(t24)};
}

}  // namespace

Vec2 calc_constraint(const Parameters& p, const Vec4& q_full) {
  const Chain k = make_chain(p, q_full);
  return {k.a1 * k.c1 + k.a3 * k.c13 - p.base_distance - k.a2 * k.c2 - k.a4 * k.c24,
          k.a1 * k.s1 + k.a3 * k.s13 - k.a2 * k.s2 - k.a4 * k.s24};
}

Mat24 calc_constraint_jacobian(const Parameters& p, const Vec4& q_full) {
  const Chain k = make_chain(p, q_full);
  Mat24 j;
  j << -k.a1 * k.s1 - k.a3 * k.s13, k.a2 * k.s2 + k.a4 * k.s24, -k.a3 * k.s13, k.a4 * k.s24,
      k.a1 * k.c1 + k.a3 * k.c13, -k.a2 * k.c2 - k.a4 * k.c24, k.a3 * k.c13, -k.a4 * k.c24;
  return j;
}

Mat24 calc_constraint_jacobian_dot(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  const Chain k = make_chain(p, q_full);
  const double w1 = dq_full(0);
  const double w2 = dq_full(1);
  const double w13 = dq_full(0) + dq_full(2);
  const double w24 = dq_full(1) + dq_full(3);
  Mat24 jd;
  jd << -k.a1 * k.c1 * w1 - k.a3 * k.c13 * w13, k.a2 * k.c2 * w2 + k.a4 * k.c24 * w24,
      -k.a3 * k.c13 * w13, k.a4 * k.c24 * w24,
      -k.a1 * k.s1 * w1 - k.a3 * k.s13 * w13, k.a2 * k.s2 * w2 + k.a4 * k.s24 * w24,
      -k.a3 * k.s13 * w13, k.a4 * k.s24 * w24;
  return jd;
}

Vec2 calc_constraint_bias(const Parameters& p, const Vec4& q_full, const Vec4& dq_full) {
  const Chain k = make_chain(p, q_full);
  const double w1 = dq_full(0);
  const double w2 = dq_full(1);
  const double w13 = dq_full(0) + dq_full(2);
  const double w24 = dq_full(1) + dq_full(3);
  return {-k.a1 * k.c1 * w1 * w1 - k.a3 * k.c13 * w13 * w13 + k.a2 * k.c2 * w2 * w2 +
              k.a4 * k.c24 * w24 * w24,
          -k.a1 * k.s1 * w1 * w1 - k.a3 * k.s13 * w13 * w13 + k.a2 * k.s2 * w2 * w2 +
              k.a4 * k.s24 * w24 * w24};
}

}  // namespace fivebar::model
