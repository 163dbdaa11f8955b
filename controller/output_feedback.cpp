#include "controller/output_feedback.hpp"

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
  const double l = gains_.L;
  const double d1 = gains_.d1();
  const double k2 = l * l + l * gains_.d2() + gains_.c1;
  if (options_.law == ControlLaw::printed_second_line || fault::on(fault::Fault::observer_printed_line)) return l * d1 * (l * d1 - 1.0) * z1hat - k2 * z2hat;
  const Vec2 xi2 = z2hat + l * d1 * z1hat;
  return l * l * d1 * d1 * z1hat - k2 * xi2;
}

Vec2 OutputFeedback::torque(double /*t*/, std::span<const double> xi, const Measurement& y) const {
  model::ReducedTerms terms;
  model::calc_reduced_terms(params_, y.q, Vec2::Zero(), &terms, model::PassiveAngles::skipped);  // D and g at the measured q
  return terms.mass * calc_v(head(xi), tail(xi)) + terms.gravity;
}

void OutputFeedback::derivative(double /*t*/, std::span<const double> xi, const Measurement& y,
                                std::span<double> dxi) const {
  const Vec2 z1hat = head(xi);
  const Vec2 z2hat = tail(xi);
  const Vec2 innovation = fault::on(fault::Fault::observer_innovation_sign) ? Vec2(z1hat - (y.q - qd_)) : Vec2((y.q - qd_) - z1hat);
  Vec2 v = calc_v(z1hat, z2hat);
  if (options_.observer_input == ObserverInput::applied) {
    model::ReducedTerms terms;
    model::calc_reduced_terms(params_, y.q, Vec2::Zero(), &terms, model::PassiveAngles::skipped);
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
