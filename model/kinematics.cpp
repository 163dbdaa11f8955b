#include "model/kinematics.hpp"

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>

#include <Eigen/LU>

#include "model/constraint.hpp"
#include "model/errors.hpp"
#include "model/fault_injection.hpp"

namespace fivebar::model {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

/// The 2x2 block d phi / d(q3, q4) of the constraint Jacobian.
Mat2 distal_block(const Mat24& jacobian) { return jacobian.rightCols<2>(); }

/// Builds rho = [I; -Phi_d^{-1} Phi_i] and returns Phi_d^{-1} through *phi_d_inv.
Mat42 rho_from_jacobian(const Mat24& jacobian, Mat2* phi_d_inv) {
  *phi_d_inv = distal_block(jacobian).inverse();
  Mat42 rho;
  rho.topRows<2>().setIdentity();
  rho.bottomRows<2>() = -(*phi_d_inv) * jacobian.leftCols<2>();
  if (fault::on(fault::Fault::rho_sign)) rho(3, 0) = -rho(3, 0);
  return rho;
}

}  // namespace

Assembly try_assemble(const Parameters& p, const Vec2& q, PassiveAngles angles) noexcept {
  const double a1 = p.links[0].length;
  const double a2 = p.links[1].length;
  const double a3 = p.links[2].length;
  const double a4 = p.links[3].length;
  const double c1 = std::cos(q(0)), s1 = std::sin(q(0));
  const double c2 = std::cos(q(1)), s2 = std::sin(q(1));
  const Vec2 e1(a1 * c1, a1 * s1);
  const Vec2 e2(p.base_distance + a2 * c2, a2 * s2);
  const Vec2 e12 = e2 - e1;

  Assembly out;
  out.elbow_distance = e12.norm();
  const double d = out.elbow_distance;
  if (!std::isfinite(d) || d > a3 + a4) {
    out.status = AssemblyStatus::too_far;
    return out;
  }
  // Coincident elbows with a3 = a4 leave P anywhere on a circle: refuse them
  // at a relative scale far below any physical configuration.
  if (d < std::abs(a3 - a4) || d <= 1e-12 * (a3 + a4)) {
    out.status = AssemblyStatus::too_close;
    return out;
  }
  // P = E1 + x e + h n, with e the unit vector E1 -> E2 and n = e turned +90
  // deg, which puts P to the left of E1 -> E2 (the assembly mode of docs/model.md).
  const Vec2 e = e12 / d;
  const Vec2 n(-e(1), e(0));
  const double x = (d * d + a3 * a3 - a4 * a4) / (2.0 * d);
  const double h = std::sqrt(std::max(0.0, a3 * a3 - x * x));
  const Vec2 effector = e1 + x * e + h * n;
  const Vec2 r3 = effector - e1;  // along link 3, length a3
  const Vec2 r4 = effector - e2;  // along link 4, length a4

  JointTrig& t = out.trig;
  t.c1 = c1, t.s1 = s1, t.c2 = c2, t.s2 = s2;
  t.c13 = r3(0) / a3, t.s13 = r3(1) / a3;
  t.c24 = r4(0) / a4, t.s24 = r4(1) / a4;
  // relative angles q3 = (q1 + q3) - q1 by the subtraction theorem
  t.c3 = t.c13 * c1 + t.s13 * s1, t.s3 = t.s13 * c1 - t.c13 * s1;
  t.c4 = t.c24 * c2 + t.s24 * s2, t.s4 = t.s24 * c2 - t.c24 * s2;
  if (angles == PassiveAngles::computed) {
    out.q_full << q(0), q(1), std::atan2(t.s3, t.c3), std::atan2(t.s4, t.c4);
  } else {
    constexpr double nan = std::numeric_limits<double>::quiet_NaN();
    out.q_full << q(0), q(1), nan, nan;
  }
  out.p_world_effector = effector;
  return out;
}

Vec4 calc_sigma(const Parameters& p, const Vec2& q) {
  const Assembly a = try_assemble(p, q);
  if (a.status == AssemblyStatus::ok) return a.q_full;
  const double lo = std::abs(p.links[2].length - p.links[3].length);
  const double hi = p.links[2].length + p.links[3].length;
  std::ostringstream os;
  os << "cannot assemble the five-bar at q = (" << q(0) * kRadToDeg << ", " << q(1) * kRadToDeg
     << ") deg: elbow distance |E1 - E2| = " << a.elbow_distance << " m ";
  if (a.status == AssemblyStatus::too_far) {
    os << "exceeds a3 + a4 = " << hi << " m (links 3 and 4 cannot reach each other)";
  } else {
    os << "is below |a3 - a4| = " << lo << " m (the elbows are too close to close the loop)";
  }
  throw AssemblyError(os.str(), a.elbow_distance, lo, hi);
}

Vec2 calc_effector_position(const Parameters& p, const Vec4& q_full, Arm arm) {
  if (arm == Arm::a) {
    const double t13 = q_full(0) + q_full(2);
    return {p.links[0].length * std::cos(q_full(0)) + p.links[2].length * std::cos(t13),
            p.links[0].length * std::sin(q_full(0)) + p.links[2].length * std::sin(t13)};
  }
  const double t24 = q_full(1) + q_full(3);
  return {p.base_distance + p.links[1].length * std::cos(q_full(1)) + p.links[3].length * std::cos(t24),
          p.links[1].length * std::sin(q_full(1)) + p.links[3].length * std::sin(t24)};
}

double calc_singularity_margin(const JointTrig& t) { return std::abs(t.s13 * t.c24 - t.c13 * t.s24); }

double calc_singularity_margin(const Parameters& /*p*/, const Vec4& q_full) {
  return std::abs(std::sin(q_full(0) + q_full(2) - q_full(1) - q_full(3)));
}

void check_singularity(const Parameters& p, const Vec4& q_full) {
  const double margin = calc_singularity_margin(p, q_full);
  if (margin >= p.singularity_threshold) return;
  std::ostringstream os;
  os << "five-bar at the parallel singularity: q' = (" << q_full(0) * kRadToDeg << ", "
     << q_full(1) * kRadToDeg << ", " << q_full(2) * kRadToDeg << ", " << q_full(3) * kRadToDeg
     << ") deg has margin |sin(q1 + q3 - q2 - q4)| = " << margin
     << " below Parameters::singularity_threshold = " << p.singularity_threshold
     << " (links 3 and 4 nearly collinear; rho(q) does not exist there)";
  throw SingularityError(os.str(), margin, p.singularity_threshold);
}

Mat42 calc_rho(const Parameters& p, const Vec4& q_full) {
  check_singularity(p, q_full);
  Mat2 phi_d_inv;
  return rho_from_jacobian(calc_constraint_jacobian(p, q_full), &phi_d_inv);
}

Mat42 calc_rho_dot(const Parameters& p, const Vec4& q_full, const Vec2& dq) {
  check_singularity(p, q_full);
  Mat2 phi_d_inv;
  const Mat42 rho = rho_from_jacobian(calc_constraint_jacobian(p, q_full), &phi_d_inv);
  const Vec4 dq_full = rho * dq;
  // Differentiating Phi_q rho = 0 gives Phi_q rho_dot = -Phi_q_dot rho; the top
  // rows of rho are constant, so only the bottom rows move (eq. (20)).
  Mat42 rho_dot = Mat42::Zero();
  rho_dot.bottomRows<2>() = -phi_d_inv * (calc_constraint_jacobian_dot(p, q_full, dq_full) * rho);
  return rho_dot;
}

void calc_chain_state(const Parameters& p, const Vec2& q, const Vec2& dq, ChainState* state, PassiveAngles angles) {
  FIVEBAR_DEMAND(state != nullptr, "calc_chain_state needs an output");
  const Assembly a = try_assemble(p, q, angles);
  if (a.status != AssemblyStatus::ok) calc_sigma(p, q);  // throws the detailed AssemblyError
  state->q_full = a.q_full;
  state->trig = a.trig;
  state->margin = calc_singularity_margin(a.trig);
  if (state->margin < p.singularity_threshold) check_singularity(p, calc_sigma(p, q));  // the message names q
  state->jacobian = calc_constraint_jacobian(p, state->trig);
  Mat2 phi_d_inv;
  state->rho = rho_from_jacobian(state->jacobian, &phi_d_inv);
  state->rho_dot_dq.topRows<2>().setZero();
  if (dq(0) == 0.0 && dq(1) == 0.0) {  // at rest (a controller's D(q), g(q)): both are zero
    state->dq_full.setZero();
    state->rho_dot_dq.bottomRows<2>().setZero();
  } else {
    state->dq_full = state->rho * dq;
    // rho_dot dq = [0; -Phi_d^{-1} (Phi_q_dot dq')]: the bias gamma is exactly
    // Phi_q_dot dq', so no 2x4 matrix product is needed here.
    state->rho_dot_dq.bottomRows<2>() = -phi_d_inv * calc_constraint_bias(p, state->trig, state->dq_full);
  }
  if (fault::on(fault::Fault::rho_dot_sign)) state->rho_dot_dq = -state->rho_dot_dq;
}

}  // namespace fivebar::model
