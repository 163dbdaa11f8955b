#include "model/reduced_dynamics.hpp"

#include <Eigen/Cholesky>

#include "model/errors.hpp"
#include "model/fault_injection.hpp"
#include "model/serial_dynamics.hpp"

namespace fivebar::model {

void calc_reduced_terms(const Parameters& p, const Vec2& q, const Vec2& dq, ReducedTerms* terms, PassiveAngles angles) {
  FIVEBAR_DEMAND(terms != nullptr, "calc_reduced_terms needs an output");
  ChainState& chain = terms->chain;
  calc_chain_state(p, q, dq, &chain, angles);
  const Mat4 d_serial = calc_serial_mass_matrix(p, chain.trig);
  const Mat42 d_rho = d_serial * chain.rho;
  terms->mass.noalias() = chain.rho.transpose() * d_rho;
  // C dq = rho^T C' dq' + rho^T D' (rho_dot dq), the product form of (17).
  const Vec4 serial_torque =
      calc_serial_coriolis_torque(p, chain.trig, chain.dq_full) + d_serial * chain.rho_dot_dq;
  terms->coriolis_torque.noalias() = chain.rho.transpose() * serial_torque;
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

double calc_reduced_energy(const Parameters& p, const Vec2& q, const Vec2& dq) {
  const Vec4 q_full = calc_sigma(p, q);
  return calc_total_energy(p, q_full, calc_rho(p, q_full) * dq);
}

}  // namespace fivebar::model
