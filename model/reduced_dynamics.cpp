#include "model/reduced_dynamics.hpp"

#include <Eigen/Cholesky>
#include <Eigen/LU>

#include "model/errors.hpp"
#include "model/fault_injection.hpp"
#include "model/constraint.hpp"
#include "model/serial_dynamics.hpp"

namespace fivebar::model {

void calc_reduced_terms(const Parameters& p, const Vec2& q, const Vec2& dq, ReducedTerms* terms, PassiveAngles angles) {
  FIVEBAR_DEMAND(terms != nullptr, "calc_reduced_terms needs an output");
  ChainState& chain = terms->chain;
  calc_chain_state(p, q, dq, &chain, angles);
  const Mat4 d_serial = calc_serial_mass_matrix(p, chain.trig);
  const Mat42 d_rho = d_serial * chain.rho;
  terms->mass.noalias() = chain.rho.transpose() * d_rho;
  // C dq = rho^T C' dq' + rho^T D' (rho_dot dq), the product form of (17);
  // quadratic in dq, so zero at rest without evaluating it
  if (dq(0) == 0.0 && dq(1) == 0.0) {
    terms->coriolis_torque.setZero();
  } else {
    const Vec4 serial_torque =
        calc_serial_coriolis_torque(p, chain.trig, chain.dq_full) + d_serial * chain.rho_dot_dq;
    terms->coriolis_torque.noalias() = chain.rho.transpose() * serial_torque;
  }
  terms->gravity.noalias() = chain.rho.transpose() * calc_serial_gravity(p, chain.trig);
  if (fault::on(fault::Fault::reduced_gravity_top_rows)) terms->gravity = calc_serial_gravity(p, chain.trig).head<2>();
}

Mat2 calc_reduced_mass_matrix(const Parameters& p, const Vec2& q) {
  ReducedTerms terms;
  calc_reduced_terms(p, q, Vec2::Zero(), &terms);
  return terms.mass;
}

Mat2 calc_reduced_coriolis_matrix(const Parameters& p, const Vec2& q, const Vec2& dq) {
  const Vec4 q_full = calc_sigma(p, q);
  const Mat42 rho = calc_rho(p, q_full);
  const Mat42 rho_dot = calc_rho_dot(p, q_full, dq);
  const Mat4 d_serial = calc_serial_mass_matrix(p, q_full);
  const Mat4 c_serial = calc_serial_coriolis_matrix(p, q_full, rho * dq);
  return rho.transpose() * c_serial * rho + rho.transpose() * d_serial * rho_dot;
}

Vec2 calc_reduced_gravity(const Parameters& p, const Vec2& q) {
  // Controllers call this in every right-hand side: one chain state (trig from
  // the geometry, no second sigma) keeps it cheap.
  ChainState chain;
  calc_chain_state(p, q, Vec2::Zero(), &chain, PassiveAngles::skipped);
  return chain.rho.transpose() * calc_serial_gravity(p, chain.trig);
}

Vec2 calc_reduced_acceleration(const ReducedTerms& terms, const Vec2& u) {
  // D is symmetric positive definite away from the singularity; LLT is the
  // cheapest stable solve for it.
  return terms.mass.llt().solve(u - terms.coriolis_torque - terms.gravity);
}

Vec2 calc_reduced_acceleration(const Parameters& p, const Vec2& q, const Vec2& dq, const Vec2& u) {
  ReducedTerms terms;
  calc_reduced_terms(p, q, dq, &terms, PassiveAngles::skipped);
  return calc_reduced_acceleration(terms, u);
}

void calc_reduced_acceleration_jacobian(const Parameters& p, const Vec2& q, const Vec2& dq, const Vec2& u,
                                        ReducedAccelerationJacobian* out) {
  ReducedTerms terms;
  calc_reduced_terms(p, q, dq, &terms, PassiveAngles::skipped);
  calc_reduced_acceleration_jacobian(p, terms, u, out);
}

ReducedTerms at_rest(const ReducedTerms& terms) {
  ReducedTerms t = terms;
  t.chain.dq_full.setZero();
  t.chain.rho_dot_dq.setZero();
  t.coriolis_torque.setZero();
  return t;
}

void calc_reduced_acceleration_jacobian(const Parameters& p, const ReducedTerms& terms, const Vec2& u,
                                        ReducedAccelerationJacobian* out) {
  FIVEBAR_DEMAND(out != nullptr, "calc_reduced_acceleration_jacobian needs an output");
  const ChainState& c = terms.chain;
  const JointTrig& tr = c.trig;
  // dq' = rho dq, whose first two rows are dq itself
  const bool at_rest = c.dq_full.isZero(0.0);
  const Eigen::LLT<Mat2> mass(terms.mass);
  out->acceleration = mass.solve(u - terms.coriolis_torque - terms.gravity);
  out->d_u = mass.solve(Mat2::Identity());

  // the full acceleration and the multipliers of the constrained model
  const Vec4 a = c.rho * out->acceleration + c.rho_dot_dq;
  const Mat4 d_serial = calc_serial_mass_matrix(p, tr);
  const Vec4 actuated(u(0), u(1), 0.0, 0.0);
  // (the Coriolis torque, zero at rest, in the sum's own place otherwise)
  const Vec4 r = at_rest ? Vec4(d_serial * a + calc_serial_gravity(p, tr) - actuated)
                         : Vec4(d_serial * a + calc_serial_coriolis_torque(p, tr, c.dq_full) + calc_serial_gravity(p, tr) - actuated);
  const Mat2 phi_d_inv = c.jacobian.rightCols<2>().inverse();
  const Vec2 lambda = phi_d_inv.transpose() * r.tail<2>();  // Phi_q^T lambda = r, read off its distal rows

  // residual derivatives with respect to q' and v' (at rest the v' ones vanish:
  // every one of them is linear or quadratic in v')
  const Mat4 a_q = calc_serial_dynamics_jacobian_q(p, tr, c.dq_full, a) - calc_constraint_hessian(p, tr, lambda);
  const Mat24 b_q = at_rest ? calc_constraint_jacobian_dot(p, tr, a)
                            : Mat24(calc_constraint_jacobian_dot(p, tr, a) + calc_constraint_bias_jacobian_q(p, tr, c.dq_full));

  // S r2 = (0, 0, -Phi_d^{-1} r2): the particular solution of Phi_q s = -r2
  auto lift = [&](const Eigen::Matrix<double, 2, 2>& r2) {
    Mat42 out_s = Mat42::Zero();
    out_s.bottomRows<2>() = -phi_d_inv * r2;
    return out_s;
  };
  if (at_rest) {
    out->d_q = -mass.solve(c.rho.transpose() * (a_q * c.rho + d_serial * lift(b_q * c.rho)));
    out->d_dq.setZero();
    return;
  }
  const Mat4 a_v = calc_serial_coriolis_jacobian_v(p, tr, c.dq_full);
  const Mat24 jdot_v = calc_constraint_jacobian_dot(p, tr, c.dq_full);  // d(Phi_q v')/dq'
  const Mat24 b_v = 2.0 * jdot_v;  // gamma is quadratic in v'
  const Mat42 dv_dq = lift(jdot_v * c.rho);  // d v' / dq at fixed dq
  auto move = [&](const Mat42& dqf, const Mat42& dvf) -> Mat2 {
    const Mat42 r1 = a_q * dqf + a_v * dvf;
    const Mat42 s2 = lift(b_q * dqf + b_v * dvf);
    return -mass.solve(c.rho.transpose() * (r1 + d_serial * s2));
  };
  out->d_q = move(c.rho, dv_dq);
  out->d_dq = move(Mat42::Zero(), c.rho);
}

double calc_reduced_energy(const Parameters& p, const Vec2& q, const Vec2& dq) {
  const Vec4 q_full = calc_sigma(p, q);
  return calc_total_energy(p, q_full, calc_rho(p, q_full) * dq);
}

}  // namespace fivebar::model
