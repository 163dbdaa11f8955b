#include "controller/sensitivities.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

namespace fivebar::controller {
namespace {
const double kSqrtEps = std::sqrt(std::numeric_limits<double>::epsilon());
}  // namespace

Sensitivities::Sensitivities(int controller_states, bool use_controller_jacobian)
    : use_controller_jacobian_(use_controller_jacobian),
      xi_(static_cast<std::size_t>(controller_states)),
      f0_(xi_.size()),
      f1_(xi_.size()),
      df_dt_(xi_.size()),
      du_dz_(2, 4 + controller_states),
      df_dz_(controller_states, 4 + controller_states) {}

Vec2 Sensitivities::evaluate(const Controller& c, double t, std::span<const double> xi, const Measurement& y) {
  const std::size_t n = xi_.size();
  std::copy(xi.begin(), xi.end(), xi_.begin());
  if (const std::optional<Vec2> u = use_controller_jacobian_ ? c.jacobian(t, xi_, y, du_dz_, df_dz_) : std::nullopt) {
    u0_ = *u;
    if (n > 0 && !c.time_invariant()) c.derivative(t, xi_, y, f0_);  // evaluate_time's base
    return u0_;
  }
  Measurement m = y;
  // the differences move m.q: no model terms of the plant's q go with it
  m.plant_terms = nullptr;
  m.plant_params = nullptr;
  u0_ = c.torque(t, xi_, m);
  if (n > 0) c.derivative(t, xi_, m, f0_);
  for (int j = 0; j < inputs(); ++j) {
    if ((j == 2 || j == 3) && !c.reads_velocity()) {
      du_dz_.col(j).setZero();
      df_dz_.col(j).setZero();
      continue;
    }
    double* input = j < 2 ? &m.q(j) : j < 4 ? &m.dq(j - 2) : &xi_[static_cast<std::size_t>(j - 4)];
    const double saved = *input;
    const double h = kSqrtEps * std::max(1.0, std::abs(saved));
    *input = saved + h;
    du_dz_.col(j) = (c.torque(t, xi_, m) - u0_) / h;
    if (n > 0) {
      c.derivative(t, xi_, m, f1_);
      for (std::size_t i = 0; i < n; ++i) df_dz_(static_cast<Eigen::Index>(i), j) = (f1_[i] - f0_[i]) / h;
    }
    *input = saved;
  }
  return u0_;
}

void Sensitivities::evaluate_time(const Controller& c, double t, std::span<const double> xi, const Measurement& y) {
  const std::size_t n = xi_.size();
  if (c.time_invariant()) {
    du_dt_.setZero();
    std::fill(df_dt_.begin(), df_dt_.end(), 0.0);
    return;
  }
  std::copy(xi.begin(), xi.end(), xi_.begin());
  const double h = kSqrtEps * std::max(1.0, std::abs(t));
  du_dt_ = (c.torque(t + h, xi_, y) - u0_) / h;
  if (n > 0) {
    c.derivative(t + h, xi_, y, f1_);
    for (std::size_t i = 0; i < n; ++i) df_dt_[i] = (f1_[i] - f0_[i]) / h;
  }
}

}  // namespace fivebar::controller
