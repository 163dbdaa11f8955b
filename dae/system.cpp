#include "dae/system.hpp"

#include <cmath>
#include <limits>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include "model/fault_injection.hpp"
#include "model/constraint.hpp"
#include "model/kinematics.hpp"
#include "model/serial_dynamics.hpp"
#include "model/trig.hpp"

namespace fivebar::dae {
namespace {

using controller::Measurement;
using CMap4 = Eigen::Map<const Vec4>;
using CMap2 = Eigen::Map<const Vec2>;

Vec4 actuated(const Vec2& u) { return Vec4(u(0), u(1), 0.0, 0.0); }

}  // namespace

Layout::Layout(Formulation f, int controller_states) : formulation(f), n_xi(controller_states) {
  int next = 10;
  if (f == Formulation::ggl) {
    mu = next;
    next += 2;
  }
  xi = next;
  work = xi + n_xi;
  size = work + 1;
}

DaeSystem::DaeSystem(const model::Parameters& p, const DaeOptions& options, const controller::Controller& c)
    : params_(p),
      options_(options),
      controller_(c),
      layout_(options.formulation, c.state_size()),
      sensitivities_(c.state_size(), false) {
  params_.validate();
  options_.validate();
}

Measurement DaeSystem::measure(const double* y) const {
  Measurement m;
  m.q = CMap2(y + layout_.q);
  if (controller_.reads_velocity()) m.dq = CMap2(y + layout_.v);
  return m;
}

Vec2 DaeSystem::torque(double t, const double* y) const {
  return controller_.torque(t, {y + layout_.xi, static_cast<std::size_t>(layout_.n_xi)}, measure(y));
}

double DaeSystem::singularity_margin(const double* y) const {
  return model::calc_singularity_margin(model::calc_joint_trig(CMap4(y + layout_.q)));
}

void DaeSystem::residual(double t, const double* y, const double* yp, double* r) const {
  const Layout& l = layout_;
  const CMap4 q(y + l.q), v(y + l.v), qd(yp + l.q), vd(yp + l.v);
  const CMap2 lambda(y + l.lambda);
  const model::JointTrig tr = model::calc_joint_trig(q);
  const Mat24 phi_q = model::calc_constraint_jacobian(params_, tr);
  const Measurement m = measure(y);
  const auto n = static_cast<std::size_t>(l.n_xi);
  const std::span<const double> xi(y + l.xi, n);
  const Vec2 u = controller_.torque(t, xi, m);

  Eigen::Map<Vec4> r_q(r + l.q), r_v(r + l.v);
  Eigen::Map<Vec2> r_lambda(r + l.lambda);
  r_q = qd - v;
  if (l.mu >= 0) r_q.noalias() += phi_q.transpose() * CMap2(y + l.mu);
  r_v.noalias() = model::calc_serial_mass_matrix(params_, tr) * vd;
  r_v += model::calc_serial_coriolis_torque(params_, tr, v) + model::calc_serial_gravity(params_, tr) -
         actuated(u);
  r_v.noalias() -= phi_q.transpose() * lambda;
  if (fault::on(fault::Fault::dae_multiplier_rows)) r_v.tail<2>() += (phi_q.transpose() * lambda).tail<2>();

  switch (l.formulation) {
    case Formulation::ggl:
      r_lambda = model::calc_constraint(params_, tr);
      Eigen::Map<Vec2>(r + l.mu).noalias() = phi_q * v;
      break;
    case Formulation::index1:
      r_lambda.noalias() = phi_q * vd;
      r_lambda += model::calc_constraint_bias(params_, tr, v);
      r_lambda.noalias() += (2.0 * options_.baumgarte_alpha) * (phi_q * v);
      r_lambda += options_.baumgarte_beta * options_.baumgarte_beta * model::calc_constraint(params_, tr);
      break;
    case Formulation::index3:
      r_lambda = model::calc_constraint(params_, tr);
      break;
  }

  if (n > 0) {
    const std::span<double> r_xi(r + l.xi, n);
    controller_.derivative(t, xi, m, r_xi);
    for (std::size_t i = 0; i < n; ++i) r_xi[i] = yp[static_cast<std::size_t>(l.xi) + i] - r_xi[i];
  }
  r[l.work] = yp[l.work] - u.dot(v.head<2>());
  if (fault::on(fault::Fault::dae_work_integrand)) r[l.work] = yp[l.work] - u(0) * v(0) - u(1) * v(0);
}

void DaeSystem::jacobian(double t, double cj, const double* y, const double* yp, MatMap jac) const {
  const Layout& l = layout_;
  const CMap4 q(y + l.q), v(y + l.v), vd(yp + l.v);
  const model::JointTrig tr = model::calc_joint_trig(q);
  const Mat24 phi_q = model::calc_constraint_jacobian(params_, tr);
  const Mat24 phi_q_dot = model::calc_constraint_jacobian_dot(params_, tr, v);
  jac.setZero();

  // q' rows: q'dot - v' (+ Phi_q^T mu)
  jac.block<4, 4>(l.q, l.q).diagonal().setConstant(cj);
  jac.block<4, 4>(l.q, l.v).diagonal().setConstant(-1.0);
  if (l.mu >= 0) {
    jac.block<4, 4>(l.q, l.q) += model::calc_constraint_hessian(params_, tr, CMap2(y + l.mu));
    jac.block<4, 2>(l.q, l.mu) = phi_q.transpose();
  }
  // v' rows: D' v'dot + C' v' + g' - u' - Phi_q^T lambda
  jac.block<4, 4>(l.v, l.q) = model::calc_serial_dynamics_jacobian_q(params_, tr, v, vd) -
                              model::calc_constraint_hessian(params_, tr, CMap2(y + l.lambda));
  jac.block<4, 4>(l.v, l.v) = model::calc_serial_coriolis_jacobian_v(params_, tr, v) +
                              cj * model::calc_serial_mass_matrix(params_, tr);
  if (fault::on(fault::Fault::dae_jacobian_mass)) jac.block<4, 4>(l.v, l.v) += 0.2 * cj * model::calc_serial_mass_matrix(params_, tr);
  jac.block<4, 2>(l.v, l.lambda) = -phi_q.transpose();
  // constraint rows
  switch (l.formulation) {
    case Formulation::ggl:
      jac.block<2, 4>(l.lambda, l.q) = phi_q;
      jac.block<2, 4>(l.mu, l.q) = phi_q_dot;
      jac.block<2, 4>(l.mu, l.v) = phi_q;
      break;
    case Formulation::index1: {
      const double alpha = options_.baumgarte_alpha;
      const double beta_sq = options_.baumgarte_beta * options_.baumgarte_beta;
      jac.block<2, 4>(l.lambda, l.q) = model::calc_constraint_jacobian_dot(params_, tr, vd) +
                                       model::calc_constraint_bias_jacobian_q(params_, tr, v) +
                                       2.0 * alpha * phi_q_dot + beta_sq * phi_q;
      jac.block<2, 4>(l.lambda, l.v) = 2.0 * phi_q_dot + 2.0 * alpha * phi_q + cj * phi_q;
      break;
    }
    case Formulation::index3:
      jac.block<2, 4>(l.lambda, l.q) = phi_q;
      break;
  }
  // controller and work rows
  for (int i = 0; i < l.n_xi; ++i) jac(l.xi + i, l.xi + i) = cj;
  jac(l.work, l.work) = cj;
  const Vec2 u = sensitivities_.evaluate(controller_, t, {y + l.xi, static_cast<std::size_t>(l.n_xi)}, measure(y));
  const Eigen::MatrixXd& du_dz = sensitivities_.du_dz();
  const Eigen::MatrixXd& df_dz = sensitivities_.df_dz();
  const Vec2 v_a = v.head<2>();
  for (int j = 0; j < sensitivities_.inputs(); ++j) {
    const int col = j < 2 ? l.q + j : j < 4 ? l.v + j - 2 : l.xi + j - 4;
    jac.block<2, 1>(l.v, col) -= du_dz.col(j);
    if (l.n_xi > 0) jac.block(l.xi, col, l.n_xi, 1) -= df_dz.col(j);
    jac(l.work, col) -= du_dz.col(j).dot(v_a);
  }
  jac(l.work, l.v + 0) -= u(0);
  jac(l.work, l.v + 1) -= u(1);
}

double DaeSystem::index3_step_floor(const double* y) const {
  const model::JointTrig tr = model::calc_joint_trig(CMap4(y + layout_.q));
  const Mat24 phi_q = model::calc_constraint_jacobian(params_, tr);
  const Mat4 d = model::calc_serial_mass_matrix(params_, tr);
  const Mat2 s = phi_q * d.llt().solve(phi_q.transpose());
  // ||S^-1||_2 = 1 / smallest eigenvalue of the symmetric positive S
  const double s_inv = 1.0 / Eigen::SelfAdjointEigenSolver<Mat2>(s, Eigen::EigenvaluesOnly).eigenvalues()(0);
  double length = 0.0;
  for (const model::Link& link : params_.links) length += link.length;
  double tol = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 2; ++i) {
    tol = std::min(tol, options_.rtol * std::abs(y[layout_.lambda + i]) + options_.algebraic_atol);
  }
  return std::sqrt(s_inv * std::numeric_limits<double>::epsilon() * length / tol);
}

void DaeSystem::consistent_initial_values(double t0, const Vec2& q, const Vec2& dq, double* y,
                                          double* yp) const {
  const Layout& l = layout_;
  std::fill(y, y + l.size, 0.0);
  const Vec4 q_full = model::calc_sigma(params_, q);
  const Vec4 v = model::calc_rho(params_, q_full) * dq;  // throws near the singularity
  Eigen::Map<Vec4>(y + l.q) = q_full;
  Eigen::Map<Vec4>(y + l.v) = v;
  controller_.initial_state(measure(y), {y + l.xi, static_cast<std::size_t>(l.n_xi)});
  complete_consistent_values(t0, y, yp);
}

void DaeSystem::complete_consistent_values(double t, double* y, double* yp) const {
  const Layout& l = layout_;
  const CMap4 q_full(y + l.q), v(y + l.v);
  if (l.mu >= 0) Eigen::Map<Vec2>(y + l.mu).setZero();
  const auto n = static_cast<std::size_t>(l.n_xi);
  const Vec2 u = torque(t, y);
  const model::JointTrig tr = model::calc_joint_trig(q_full);
  const Mat24 phi_q = model::calc_constraint_jacobian(params_, tr);
  Eigen::Matrix<double, 6, 6> kkt = Eigen::Matrix<double, 6, 6>::Zero();
  kkt.topLeftCorner<4, 4>() = model::calc_serial_mass_matrix(params_, tr);
  kkt.topRightCorner<4, 2>() = -phi_q.transpose();
  kkt.bottomLeftCorner<2, 4>() = phi_q;
  Eigen::Matrix<double, 6, 1> rhs;
  rhs.head<4>() = actuated(u) - model::calc_serial_coriolis_torque(params_, tr, v) -
                  model::calc_serial_gravity(params_, tr);
  rhs.tail<2>() = -model::calc_constraint_bias(params_, tr, v);
  if (l.formulation == Formulation::index1) {
    // the Baumgarte terms vanish on the manifold; keep them so F = 0 exactly
    rhs.tail<2>() -= 2.0 * options_.baumgarte_alpha * (phi_q * v) +
                     options_.baumgarte_beta * options_.baumgarte_beta * model::calc_constraint(params_, tr);
  }
  const Eigen::Matrix<double, 6, 1> sol = kkt.partialPivLu().solve(rhs);

  Eigen::Map<Vec2>(y + l.lambda) = sol.tail<2>();
  std::fill(yp, yp + l.size, 0.0);
  Eigen::Map<Vec4>(yp + l.q) = v;  // mu = 0
  Eigen::Map<Vec4>(yp + l.v) = sol.head<4>();
  if (n > 0) controller_.derivative(t, {y + l.xi, n}, measure(y), {yp + l.xi, n});
  yp[l.work] = u.dot(v.head<2>());
}

}  // namespace fivebar::dae
