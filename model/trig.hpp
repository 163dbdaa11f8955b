#pragma once
/// Sines and cosines of the joint angles of q', computed once per model
/// evaluation and shared by every term (D', C', g', phi, Phi_q, gamma).
/// Sharing them is what keeps a residual's model part within its budget
/// (docs/benchmarks.md): trigonometry is most of the cost of these terms.

#include <cmath>

#include "model/types.hpp"

namespace fivebar::model {

/// cos/sin of q1, q2, q3, q4 and of the absolute distal angles q1+q3, q2+q4.
struct JointTrig {
  double c1 = 1, s1 = 0, c2 = 1, s2 = 0;      ///< of q1 and q2
  double c3 = 1, s3 = 0, c4 = 1, s4 = 0;      ///< of q3 and q4 (relative angles)
  double c13 = 1, s13 = 0, c24 = 1, s24 = 0;  ///< of q1+q3 and q2+q4 (absolute angles)
};

/// JointTrig of q' [rad]: four sine-cosine pairs, the sums by the addition theorem.
inline JointTrig calc_joint_trig(const Vec4& q_full) {
  JointTrig t;
  t.c1 = std::cos(q_full(0));
  t.s1 = std::sin(q_full(0));
  t.c2 = std::cos(q_full(1));
  t.s2 = std::sin(q_full(1));
  t.c3 = std::cos(q_full(2));
  t.s3 = std::sin(q_full(2));
  t.c4 = std::cos(q_full(3));
  t.s4 = std::sin(q_full(3));
  t.c13 = t.c1 * t.c3 - t.s1 * t.s3;
  t.s13 = t.s1 * t.c3 + t.c1 * t.s3;
  t.c24 = t.c2 * t.c4 - t.s2 * t.s4;
  t.s24 = t.s2 * t.c4 + t.c2 * t.s4;
  return t;
}

}  // namespace fivebar::model
