#include "model/self_check.hpp"

#include <algorithm>
#include <cmath>

#include "model/constraint.hpp"
#include "model/kinematics.hpp"
#include "model/reduced_dynamics.hpp"
#include "model/serial_dynamics.hpp"

namespace fivebar::model {
namespace {

/// Central-difference step [rad] far from the singularity: truncation ~h^2
/// and round-off ~eps/h both near 1e-11 relative for terms of order one.
/// Near it the reduced terms' truncation error grows like h^2 / m^4 (m the
/// singularity margin; measured: 1.4e-8 at m = 0.31, 8.4e-7 at 0.115 with
/// h = 1e-5), so the step shrinks as step(m) = kFarStep min(1, (m / 0.3)^2),
/// which holds that error near 2e-8 down to the default m = 1e-2.
constexpr double kFarStep = 1e-5;

template <class A, class B>
double rel(const A& a, const B& b, double floor) {
  const double scale = std::max({a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff(), floor});
  return (a - b).cwiseAbs().maxCoeff() / scale;
}
double rel(double a, double b, double floor) { return std::abs(a - b) / std::max({std::abs(a), std::abs(b), floor}); }

/// The centres of mass of links 1..4, derived here from the link geometry
/// alone (docs/model.md conventions: O1 at the origin, O2 at (c, 0), y up).
std::array<Vec2, 4> centres(const Parameters& p, const Vec4& q) {
  const auto& l = p.links;
  const Vec2 o2(p.base_distance, 0.0);
  const Vec2 e1(std::cos(q(0)), std::sin(q(0))), e2(std::cos(q(1)), std::sin(q(1)));
  const Vec2 e3(std::cos(q(0) + q(2)), std::sin(q(0) + q(2))), e4(std::cos(q(1) + q(3)), std::sin(q(1) + q(3)));
  return {l[0].com * e1, o2 + l[1].com * e2, l[0].length * e1 + l[2].com * e3, o2 + l[1].length * e2 + l[3].com * e4};
}

double potential(const Parameters& p, const Vec4& q) {
  const std::array<Vec2, 4> c = centres(p, q);
  double v = 0.0;
  for (std::size_t i = 0; i < 4; ++i) v += p.links[i].mass * p.gravity * c[i](1);
  return v;
}

/// sum 1/2 m |centre velocity|^2 + 1/2 I spin^2, the velocities by central
/// differences of the centres along v.
double kinetic(const Parameters& p, const Vec4& q, const Vec4& v, double h) {
  const std::array<Vec2, 4> plus = centres(p, q + h * v), minus = centres(p, q - h * v);
  const double spin[4] = {v(0), v(1), v(0) + v(2), v(1) + v(3)};
  double t = 0.0;
  for (std::size_t i = 0; i < 4; ++i) {
    const Vec2 c_dot = (plus[i] - minus[i]) / (2.0 * h);
    t += 0.5 * p.links[i].mass * c_dot.squaredNorm() + 0.5 * p.links[i].inertia * spin[i] * spin[i];
  }
  return t;
}

/// The ten probes e_i and e_i + e_j (i < j) that determine a quadratic form.
std::array<Vec4, 10> probes() {
  std::array<Vec4, 10> out;
  std::size_t k = 0;
  for (int i = 0; i < 4; ++i) {
    for (int j = i; j < 4; ++j) {
      Vec4 e = Vec4::Zero();
      e(i) += 1.0;
      if (j != i) e(j) += 1.0;
      out[k++] = e;
    }
  }
  return out;
}

ReducedTerms reduced(const Parameters& p, const Vec2& q, const Vec2& dq) {
  ReducedTerms t;
  calc_reduced_terms(p, q, dq, &t);
  return t;
}

}  // namespace

const SelfCheckTerm& SelfCheck::worst() const {
  return *std::max_element(terms.begin(), terms.end(), [](const SelfCheckTerm& a, const SelfCheckTerm& b) { return a.mismatch < b.mismatch; });
}

SelfCheck calc_self_check(const Parameters& p, const Vec2& q, const Vec2& dq) {
  const ChainState chain = [&] {
    ChainState c;
    calc_chain_state(p, q, dq, &c);
    return c;
  }();
  const double step = kFarStep * std::min(1.0, (chain.margin / 0.3) * (chain.margin / 0.3));
  const Vec4& qf = chain.q_full;
  const Vec4& vf = chain.dq_full;
  // along a velocity the step is in time: no angle moves by more than `step`
  const double step_v = step / std::max(1.0, vf.cwiseAbs().maxCoeff());
  double length = 0.0, energy = 0.0;
  for (const Link& l : p.links) length = std::max(length, l.length), energy += l.mass * l.length * (p.gravity + 1.0);
  const double tiny = 1e-12 * energy;  // 0/0 guard [J, N m]
  SelfCheck out;
  std::size_t k = 0;
  auto put = [&](const char* name, double m) { out.terms[k++] = {name, m}; };

  put("phi(sigma(q)) = 0", calc_constraint(p, qf).cwiseAbs().maxCoeff() / length);

  Mat24 phi_q_fd;
  Vec4 grad_v;
  Vec4 dt_dq;  // d/dq' of 1/2 v'^T D'(q') v' at fixed v'
  for (int j = 0; j < 4; ++j) {
    Vec4 e = Vec4::Zero();
    e(j) = step;
    phi_q_fd.col(j) = (calc_constraint(p, Vec4(qf + e)) - calc_constraint(p, Vec4(qf - e))) / (2.0 * step);
    grad_v(j) = (potential(p, qf + e) - potential(p, qf - e)) / (2.0 * step);
    dt_dq(j) = 0.5 * (vf.dot(calc_serial_mass_matrix(p, Vec4(qf + e)) * vf) - vf.dot(calc_serial_mass_matrix(p, Vec4(qf - e)) * vf)) /
               (2.0 * step);
  }
  put("Phi_q", rel(calc_constraint_jacobian(p, qf), phi_q_fd, tiny));
  const Vec2 gamma_fd = (calc_constraint_jacobian(p, Vec4(qf + step_v * vf)) * vf - calc_constraint_jacobian(p, Vec4(qf - step_v * vf)) * vf) /
                        (2.0 * step_v);
  put("gamma", rel(calc_constraint_bias(p, qf, vf), gamma_fd, tiny));
  put("V", rel(calc_potential_energy(p, qf), potential(p, qf), energy));
  put("g'", rel(calc_serial_gravity(p, qf), grad_v, tiny));

  double d_worst = 0.0, t_worst = 0.0;
  const Mat4 d = calc_serial_mass_matrix(p, qf);
  for (const Vec4& e : probes()) {
    const double t = kinetic(p, qf, e, step);
    d_worst = std::max(d_worst, rel(0.5 * e.dot(d * e), t, tiny));
    t_worst = std::max(t_worst, rel(calc_kinetic_energy(p, qf, e), t, tiny));
  }
  put("D'", d_worst);
  put("T", t_worst);

  const Mat4 d_dot = (calc_serial_mass_matrix(p, Vec4(qf + step_v * vf)) - calc_serial_mass_matrix(p, Vec4(qf - step_v * vf))) / (2.0 * step_v);
  // Lagrange's C' v' is a difference of two larger terms: relative to them
  const Vec4 lagrange_parts = (d_dot * vf).cwiseAbs().cwiseMax(dt_dq.cwiseAbs());
  put("C' v'", rel(calc_serial_coriolis_torque(p, qf, vf), Vec4(d_dot * vf - dt_dq), std::max(tiny, lagrange_parts.maxCoeff())));

  Mat42 rho_fd;
  Vec2 grad_v_reduced;
  Vec2 dt_dq_reduced;
  for (int j = 0; j < 2; ++j) {
    Vec2 e = Vec2::Zero();
    e(j) = step;
    const Vec4 up = calc_sigma(p, Vec2(q + e)), down = calc_sigma(p, Vec2(q - e));
    rho_fd.col(j) = (up - down) / (2.0 * step);
    grad_v_reduced(j) = (potential(p, up) - potential(p, down)) / (2.0 * step);
    dt_dq_reduced(j) = 0.5 * (dq.dot(reduced(p, Vec2(q + e), dq).mass * dq) - dq.dot(reduced(p, Vec2(q - e), dq).mass * dq)) / (2.0 * step);
  }
  put("rho", rel(chain.rho, rho_fd, tiny));
  ChainState up, down;
  calc_chain_state(p, Vec2(q + step_v * dq), dq, &up);
  calc_chain_state(p, Vec2(q - step_v * dq), dq, &down);
  put("rho-dot dq", rel(chain.rho_dot_dq, Vec4((up.rho * dq - down.rho * dq) / (2.0 * step_v)), tiny));

  const ReducedTerms r = reduced(p, q, dq);
  double reduced_worst = rel(r.gravity, grad_v_reduced, tiny);
  for (const Vec2& e : {Vec2(1.0, 0.0), Vec2(0.0, 1.0), Vec2(1.0, 1.0)}) {
    reduced_worst = std::max(reduced_worst, rel(0.5 * e.dot(r.mass * e), kinetic(p, qf, Vec4(chain.rho * e), step), tiny));
  }
  put("D, g of (5)", reduced_worst);
  const Mat2 dd = (reduced(p, Vec2(q + step_v * dq), dq).mass - reduced(p, Vec2(q - step_v * dq), dq).mass) / (2.0 * step_v);
  const Vec2 reduced_parts = (dd * dq).cwiseAbs().cwiseMax(dt_dq_reduced.cwiseAbs());
  put("C dq of (5)", rel(r.coriolis_torque, Vec2(dd * dq - dt_dq_reduced), std::max(tiny, reduced_parts.maxCoeff())));
  return out;
}

}  // namespace fivebar::model
