#include "ode/system.hpp"

#include "plant/plant.hpp"

#include <cmath>
#include <limits>

#include "model/fault_injection.hpp"
#include "model/kinematics.hpp"
#include "model/reduced_dynamics.hpp"
#include "model/types.hpp"

namespace fivebar::ode {
namespace {
using CMap2 = Eigen::Map<const Vec2>;
}  // namespace

Layout::Layout(int controller_states)
    : xi(4), work(4 + controller_states), n_xi(controller_states), size(5 + controller_states) {}

OdeSystem::OdeSystem(const model::Parameters& p, const controller::Controller& c, double rhs_singularity_threshold,
                     Jacobian jacobian)
    : params_(p),
      rhs_params_(p),
      controller_(c),
      layout_(c.state_size()),
      jacobian_kind_(jacobian),
      sensitivities_(c.state_size()),
      du_dz_scratch_(2, 4 + c.state_size()),
      dacc_dz_scratch_(2, 4 + c.state_size()),
      dw_dz_scratch_(1, 4 + c.state_size()),
      x_scratch_(static_cast<std::size_t>(layout_.size)),
      f0_scratch_(static_cast<std::size_t>(layout_.size)),
      f1_scratch_(static_cast<std::size_t>(layout_.size)) {
  params_.validate();
  rhs_params_.singularity_threshold = std::min(rhs_singularity_threshold, p.singularity_threshold);
  rhs_params_.validate();
}

controller::Measurement OdeSystem::measure(const double* x, const model::ReducedTerms* terms) const {
  controller::Measurement m;
  if (terms) {
    m.plant_terms = terms;
    m.plant_params = &rhs_params_;
  }
  m.q = CMap2(x + layout_.q);
  if (controller_.reads_velocity()) m.dq = CMap2(x + layout_.dq);
  return m;
}

Vec2 OdeSystem::torque(double t, const double* x) const {
  return controller_.torque(t, {x + layout_.xi, static_cast<std::size_t>(layout_.n_xi)}, measure(x));
}

Vec2 OdeSystem::torque(double t, const double* x, const model::ReducedTerms& terms) const {
  return controller_.torque(t, {x + layout_.xi, static_cast<std::size_t>(layout_.n_xi)}, measure(x, &terms));
}

void OdeSystem::rhs(double t, const double* x, double* dxdt) const {
  ++rhs_evals_;
  const Layout& l = layout_;
  const CMap2 q(x + l.q), dq(x + l.dq);
  model::ReducedTerms terms;
  model::calc_reduced_terms(rhs_params_, q, dq, &terms, model::PassiveAngles::skipped);
  const auto n = static_cast<std::size_t>(l.n_xi);
  const std::span<const double> xi(x + l.xi, n);
  const controller::Measurement m = measure(x, &terms);  // D and g at this q, for a controller with the same model
  Vec2 u = controller_.torque(t, xi, m);
  if (fault::on(fault::Fault::ode_torque_swapped)) u = Vec2(u(1), u(0));
  Eigen::Map<Vec2>(dxdt + l.q) = dq;
  Eigen::Map<Vec2>(dxdt + l.dq) = model::calc_reduced_acceleration(terms, u);
  if (n > 0) controller_.derivative(t, xi, m, {dxdt + l.xi, n});
  dxdt[l.work] = u.dot(dq);
  if (const int bad = plant::first_nonfinite(dxdt, l.size); bad >= 0 && plant::first_nonfinite(x, l.size) < 0) {
    throw plant::NonFiniteError(plant::describe_nonfinite(t, u(0), u(1), "right-hand side component", bad));
  }
  last_rhs_.remember(t, x, dxdt, static_cast<std::size_t>(l.size));
}

void OdeSystem::jacobian(double t, const double* x, double* jac, double* dfdt) const {
  ++jacobian_evals_;
  if (jacobian_kind_ == Jacobian::analytic) {
    analytic_jacobian(t, x, jac, dfdt);
  } else {
    difference_jacobian(t, x, jac, dfdt);
  }
}

void OdeSystem::analytic_jacobian(double t, const double* x, double* jac, double* dfdt) const {
  const Layout& l = layout_;
  const auto size = static_cast<Eigen::Index>(l.size);
  const auto n = static_cast<std::size_t>(l.n_xi);
  Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> j(jac, size, size);
  j.setZero();
  const std::span<const double> xi(x + l.xi, n);
  const Vec2 dq = CMap2(x + l.dq);
  // the reduced terms once, for the model's derivatives and the controller's
  model::ReducedTerms terms;
  model::calc_reduced_terms(rhs_params_, CMap2(x + l.q), dq, &terms, model::PassiveAngles::skipped);
  const controller::Measurement m = measure(x, &terms);
  Vec2 u = sensitivities_.evaluate(controller_, t, xi, m);
  Eigen::MatrixXd& du_dz = du_dz_scratch_;  // sized once: no allocation here
  du_dz = sensitivities_.du_dz();
  if (fault::on(fault::Fault::ode_torque_swapped)) {  // the Jacobian of the faulty rhs
    u = Vec2(u(1), u(0));
    du_dz.row(0).swap(du_dz.row(1));
  }
  model::ReducedAccelerationJacobian a;
  model::calc_reduced_acceleration_jacobian(rhs_params_, terms, u, &a);
  const Eigen::Index nz = sensitivities_.inputs();  // z = (q, dq, xi)
  // q' = dq
  j(l.q, l.dq) = 1.0;
  j(l.q + 1, l.dq + 1) = 1.0;
  // dq' = ddq(q, dq, u(z))
  Eigen::MatrixXd& dacc_dz = dacc_dz_scratch_;
  dacc_dz.noalias() = a.d_u * du_dz;
  j.block<2, 2>(l.dq, l.q) = a.d_q + dacc_dz.leftCols<2>();
  j.block<2, 2>(l.dq, l.dq) = a.d_dq + dacc_dz.middleCols<2>(2);
  // xi' = f(z)
  if (n > 0) {
    const Eigen::MatrixXd& df_dz = sensitivities_.df_dz();
    j.block(l.xi, l.q, l.n_xi, 2) = df_dz.leftCols<2>();
    j.block(l.xi, l.dq, l.n_xi, 2) = df_dz.middleCols<2>(2);
    j.block(l.xi, l.xi, l.n_xi, l.n_xi) = df_dz.rightCols(nz - 4);
    j.block(l.dq, l.xi, 2, l.n_xi) = dacc_dz.rightCols(nz - 4);
  }
  // W' = u . dq
  Eigen::MatrixXd& dw_dz = dw_dz_scratch_;
  dw_dz.noalias() = dq.transpose() * du_dz;
  j.block<1, 2>(l.work, l.q) = dw_dz.leftCols<2>();
  j.block<1, 2>(l.work, l.dq) = dw_dz.middleCols<2>(2) + u.transpose();
  if (n > 0) j.block(l.work, l.xi, 1, l.n_xi) = dw_dz.rightCols(nz - 4);

  if (controller_.time_invariant()) {  // the plant itself is autonomous
    std::fill(dfdt, dfdt + l.size, 0.0);
    return;
  }
  sensitivities_.evaluate_time(controller_, t, xi, m);
  Vec2 du_dt = sensitivities_.du_dt();
  if (fault::on(fault::Fault::ode_torque_swapped)) du_dt = Vec2(du_dt(1), du_dt(0));
  dfdt[l.q] = dfdt[l.q + 1] = 0.0;
  Eigen::Map<Vec2>(dfdt + l.dq) = a.d_u * du_dt;
  for (std::size_t i = 0; i < n; ++i) dfdt[static_cast<std::size_t>(l.xi) + i] = sensitivities_.df_dt()[i];
  dfdt[l.work] = dq.dot(du_dt);
}

void OdeSystem::difference_jacobian(double t, const double* x, double* jac, double* dfdt) const {
  const auto size = static_cast<std::size_t>(layout_.size);
  const auto work = static_cast<std::size_t>(layout_.work);
  std::copy(x, x + layout_.size, x_scratch_.begin());
  if (const double* f = last_rhs_.at(t, x, size)) {
    f0_scratch_.assign(f, f + size);  // the stepper evaluated f here just before
  } else {
    rhs(t, x_scratch_.data(), f0_scratch_.data());
  }
  const double sqrt_eps = std::sqrt(std::numeric_limits<double>::epsilon());
  for (std::size_t j = 0; j < size; ++j) {
    if (j == work) {  // f never reads W: its column is zero, no evaluation needed
      for (std::size_t i = 0; i < size; ++i) jac[i * size + j] = 0.0;
      continue;
    }
    const double saved = x_scratch_[j];
    const double h = sqrt_eps * std::max(1.0, std::abs(saved));
    x_scratch_[j] = saved + h;
    rhs(t, x_scratch_.data(), f1_scratch_.data());
    x_scratch_[j] = saved;
    for (std::size_t i = 0; i < size; ++i) jac[i * size + j] = (f1_scratch_[i] - f0_scratch_[i]) / h;
  }
  if (controller_.time_invariant()) {  // the plant itself is autonomous
    std::fill(dfdt, dfdt + layout_.size, 0.0);
    return;
  }
  const double ht = sqrt_eps * std::max(1.0, std::abs(t));
  rhs(t + ht, x_scratch_.data(), f1_scratch_.data());
  for (std::size_t i = 0; i < size; ++i) dfdt[i] = (f1_scratch_[i] - f0_scratch_[i]) / ht;
}

void OdeSystem::initial_state(const Vec2& q, const Vec2& dq, double* x) const {
  const Layout& l = layout_;
  std::fill(x, x + l.size, 0.0);
  model::calc_rho(params_, model::calc_sigma(params_, q));  // refuses an unassemblable or singular start
  Eigen::Map<Vec2>(x + l.q) = q;
  Eigen::Map<Vec2>(x + l.dq) = dq;
  controller_.initial_state(measure(x), {x + l.xi, static_cast<std::size_t>(l.n_xi)});
}

void OdeSystem::reduced_terms(const double* x, model::ReducedTerms* terms) const {
  model::calc_reduced_terms(rhs_params_, CMap2(x + layout_.q), CMap2(x + layout_.dq), terms);
}

double OdeSystem::singularity_margin(const double* x) const {
  const model::Assembly a = model::try_assemble(params_, CMap2(x + layout_.q));
  if (a.status != model::AssemblyStatus::ok) return 0.0;
  return model::calc_singularity_margin(a.trig);
}

}  // namespace fivebar::ode
