#include "controller/output_feedback.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include <Eigen/Cholesky>

#include "controller/saturation.hpp"
#include "model/fault_injection.hpp"
#include "model/errors.hpp"
#include "model/reduced_dynamics.hpp"

namespace fivebar::controller {
namespace {

Vec2 head(std::span<const double> xi) { return {xi[0], xi[1]}; }
Vec2 tail(std::span<const double> xi) { return {xi[2], xi[3]}; }

}  // namespace

void OutputFeedbackGains::validate() const {
  require_field("OutputFeedbackGains", std::isfinite(L) && L > 1.0, "L", L, "finite and > 1 (the proof's L > 1)");
  require_field("OutputFeedbackGains", std::isfinite(a) && a > 0.0, "a", a, "finite and > 0");
  require_field("OutputFeedbackGains", std::isfinite(b) && b > 0.0, "b", b, "finite and > 0");
  require_field("OutputFeedbackGains", std::isfinite(c1) && c1 > 0.0, "c1", c1, "finite and > 0");
}

OutputFeedback::OutputFeedback(const model::Parameters& p, const Vec2& qd, const OutputFeedbackGains& gains,
                               const OutputFeedbackOptions& options)
    : params_(p), qd_(qd), gains_(gains), options_(options) {
  params_.validate();
  // the plants guard the singularity; the law evaluates D and g wherever the
  // chain assembles (a plant's stop at the crossing may lie a rounding
  // error past the threshold)
  params_ = model::with_relaxed_threshold(params_);
  gains_.validate();
  if (!qd.allFinite()) throw std::invalid_argument("OutputFeedback: set point must be finite");
  if (options_.observer_input == ObserverInput::applied && !options_.torque_limit) {
    throw std::invalid_argument("OutputFeedbackOptions::observer_input = applied needs torque_limit");
  }
  if (options_.torque_limit) validate_torque_limit(*options_.torque_limit);
}

std::string OutputFeedback::state_name(int i) const {
  static const char* names[] = {"z1hat_1", "z1hat_2", "z2hat_1", "z2hat_2"};
  return names[i];
}

void OutputFeedback::initial_state(const Measurement& y0, std::span<double> xi) const {
  const Vec2 z1hat = options_.initial_z1hat.value_or(Vec2(y0.q - qd_));
  xi[0] = z1hat(0);
  xi[1] = z1hat(1);
  xi[2] = options_.initial_z2hat(0);
  xi[3] = options_.initial_z2hat(1);
}

Vec2 OutputFeedback::calc_v(const Vec2& z1hat, const Vec2& z2hat) const {
  if (!uses_printed_line()) {
    Vec2 v;
    calc_compensator_v(gains_, z1hat, z2hat, &v);
    return v;
  }
  const double l = gains_.L;
  const double d1 = gains_.d1();
  return l * d1 * (l * d1 - 1.0) * z1hat - gains_.k2() * z2hat;
}

bool OutputFeedback::uses_printed_line() const {
  return options_.law == ControlLaw::printed_second_line || fault::on(fault::Fault::observer_printed_line);
}

bool OutputFeedback::plant_terms_usable(const Measurement& y) const {
  // the plant's terms only when they are of this model and of this very q
  // (a wrapper that changes y.q, e.g. differences, must not reuse them)
  return y.plant_terms && y.plant_params && *y.plant_params == params_ && y.plant_terms->chain.q_full.head<2>() == y.q;
}

OutputFeedback::AtRest OutputFeedback::model_at(const Measurement& y) const {
  if (plant_terms_usable(y)) return {y.plant_terms->mass, y.plant_terms->gravity};
  model::ReducedTerms terms;
  model::calc_reduced_terms(params_, y.q, Vec2::Zero(), &terms, model::PassiveAngles::skipped);  // D and g at the measured q
  return {terms.mass, terms.gravity};
}

Vec2 OutputFeedback::torque(double /*t*/, std::span<const double> xi, const Measurement& y) const {
  const AtRest m = model_at(y);
  return m.mass * calc_v(head(xi), tail(xi)) + m.gravity;
}

std::optional<Vec2> OutputFeedback::jacobian(double /*t*/, std::span<const double> xi, const Measurement& y,
                                             Eigen::Ref<Eigen::MatrixXd> du_dz, Eigen::Ref<Eigen::MatrixXd> df_dz) const {
  if (options_.observer_input == ObserverInput::applied) return std::nullopt;
  const double l = gains_.L;
  const double d1 = gains_.d1();
  const double k2 = gains_.k2();
  // v = k_z1 z1hat - k2 z2hat, as calc_v computes it
  const double k_z1 = uses_printed_line() ? l * d1 * (l * d1 - 1.0) : gains_.k_z1();
  // the innovation z1 - z1hat enters xi' with this sign
  const double s = fault::on(fault::Fault::observer_innovation_sign) ? -1.0 : 1.0;
  const Vec2 v = calc_v(head(xi), tail(xi));
  // the model at (y.q, 0): the plant's terms at rest when they are this
  // model's at this q (as model_at decides), else computed
  model::ReducedTerms terms;
  if (plant_terms_usable(y)) {
    terms = model::at_rest(*y.plant_terms);
  } else {
    model::calc_reduced_terms(params_, y.q, Vec2::Zero(), &terms, model::PassiveAngles::skipped);
  }
  const Vec2 u = terms.mass * v + terms.gravity;
  du_dz.setZero();
  df_dz.setZero();
  // At fixed v, u(q) = D(q) v + g(q) is the inverse dynamics at rest:
  // ddq(q, 0, u(q)) = v for every q, so d ddq/dq + D^{-1} du/dq = 0.
  model::ReducedAccelerationJacobian at_rest;
  model::calc_reduced_acceleration_jacobian(params_, terms, u, &at_rest);
  du_dz.leftCols<2>().noalias() = -terms.mass * at_rest.d_q;
  du_dz.middleCols<2>(4) = k_z1 * terms.mass;
  du_dz.middleCols<2>(6) = -k2 * terms.mass;
  const Mat2 identity = Mat2::Identity();
  // z1hat' = z2hat + L a s (q - qd - z1hat)
  df_dz.block<2, 2>(0, 0) = l * gains_.a * s * identity;
  df_dz.block<2, 2>(0, 4) = -l * gains_.a * s * identity;
  df_dz.block<2, 2>(0, 6) = identity;
  // z2hat' = v + L^2 b s (q - qd - z1hat)
  df_dz.block<2, 2>(2, 0) = l * l * gains_.b * s * identity;
  df_dz.block<2, 2>(2, 4) = (k_z1 - l * l * gains_.b * s) * identity;
  df_dz.block<2, 2>(2, 6) = -k2 * identity;
  return u;
}

void OutputFeedback::derivative(double /*t*/, std::span<const double> xi, const Measurement& y,
                                std::span<double> dxi) const {
  const Vec2 z1hat = head(xi);
  const Vec2 z2hat = tail(xi);
  const Vec2 innovation = fault::on(fault::Fault::observer_innovation_sign) ? Vec2(z1hat - (y.q - qd_)) : Vec2((y.q - qd_) - z1hat);
  Vec2 v = calc_v(z1hat, z2hat);
  if (options_.observer_input == ObserverInput::applied) {
    const AtRest terms = model_at(y);
    const Vec2 u = saturate(terms.mass * v + terms.gravity, *options_.torque_limit);
    v = terms.mass.llt().solve(u - terms.gravity);
  }
  const double l = gains_.L;
  const Vec2 dz1hat = z2hat + l * gains_.a * innovation;
  const Vec2 dz2hat = v + l * l * gains_.b * innovation;
  dxi[0] = dz1hat(0);
  dxi[1] = dz1hat(1);
  dxi[2] = dz2hat(0);
  dxi[3] = dz2hat(1);
}

}  // namespace fivebar::controller
