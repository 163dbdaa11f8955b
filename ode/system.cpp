#include "ode/system.hpp"

#include "plant/plant.hpp"

#include <cmath>
#include <limits>

#include "model/fault_injection.hpp"
#include "model/kinematics.hpp"
#include "model/reduced_dynamics.hpp"

namespace fivebar::ode {
namespace {
using CMap2 = Eigen::Map<const Vec2>;
}  // namespace

Layout::Layout(int controller_states)
    : xi(4), work(4 + controller_states), n_xi(controller_states), size(5 + controller_states) {}

OdeSystem::OdeSystem(const model::Parameters& p, const controller::Controller& c, double rhs_singularity_threshold)
    : params_(p),
      rhs_params_(p),
      controller_(c),
      layout_(c.state_size()),
      x_scratch_(static_cast<std::size_t>(layout_.size)),
      f0_scratch_(static_cast<std::size_t>(layout_.size)),
      f1_scratch_(static_cast<std::size_t>(layout_.size)) {
  params_.validate();
  rhs_params_.singularity_threshold = std::min(rhs_singularity_threshold, p.singularity_threshold);
  rhs_params_.validate();
}

controller::Measurement OdeSystem::measure(const double* x) const {
  controller::Measurement m;
  m.q = CMap2(x + layout_.q);
  if (controller_.reads_velocity()) m.dq = CMap2(x + layout_.dq);
  return m;
}

Vec2 OdeSystem::torque(double t, const double* x) const {
  return controller_.torque(t, {x + layout_.xi, static_cast<std::size_t>(layout_.n_xi)}, measure(x));
}

void OdeSystem::rhs(double t, const double* x, double* dxdt) const {
  ++rhs_evals_;
  const Layout& l = layout_;
  const CMap2 q(x + l.q), dq(x + l.dq);
  model::ReducedTerms terms;
  model::calc_reduced_terms(rhs_params_, q, dq, &terms, model::PassiveAngles::skipped);
  const auto n = static_cast<std::size_t>(l.n_xi);
  const std::span<const double> xi(x + l.xi, n);
  const controller::Measurement m = measure(x);
  Vec2 u = controller_.torque(t, xi, m);
  if (fault::on(fault::Fault::ode_torque_swapped)) u = Vec2(u(1), u(0));
  Eigen::Map<Vec2>(dxdt + l.q) = dq;
  Eigen::Map<Vec2>(dxdt + l.dq) = model::calc_reduced_acceleration(terms, u);
  if (n > 0) controller_.derivative(t, xi, m, {dxdt + l.xi, n});
  dxdt[l.work] = u.dot(dq);
  if (const int bad = plant::first_nonfinite(dxdt, l.size); bad >= 0 && plant::first_nonfinite(x, l.size) < 0) {
    throw plant::NonFiniteError(plant::describe_nonfinite(t, u(0), u(1), "right-hand side component", bad));
  }
  const auto size = static_cast<std::size_t>(l.size);
  last_x_.assign(x, x + size);
  last_f_.assign(dxdt, dxdt + size);
  last_t_ = t;
  last_valid_ = true;
}

void OdeSystem::jacobian(double t, const double* x, double* jac, double* dfdt) const {
  ++jacobian_evals_;
  const auto size = static_cast<std::size_t>(layout_.size);
  const auto work = static_cast<std::size_t>(layout_.work);
  std::copy(x, x + layout_.size, x_scratch_.begin());
  if (last_valid_ && last_t_ == t && std::equal(x, x + layout_.size, last_x_.begin())) {
    f0_scratch_ = last_f_;  // the stepper evaluated f here just before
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

void OdeSystem::chain_state(const double* x, model::ChainState* chain) const {
  model::calc_chain_state(rhs_params_, CMap2(x + layout_.q), CMap2(x + layout_.dq), chain);
}

double OdeSystem::singularity_margin(const double* x) const {
  const model::Assembly a = model::try_assemble(params_, CMap2(x + layout_.q));
  if (a.status != model::AssemblyStatus::ok) return 0.0;
  return model::calc_singularity_margin(a.trig);
}

}  // namespace fivebar::ode
