#include "controller/baselines.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

#include "model/reduced_dynamics.hpp"

namespace fivebar::controller {
namespace {

void require_nonnegative(const char* field, const Vec2& v) {
  for (int i = 0; i < 2; ++i) {
    if (std::isfinite(v(i)) && v(i) >= 0.0) continue;
    std::ostringstream os;
    os << "PdGravityGains::" << field << "[" << i << "] = " << v(i) << ": must be finite and >= 0";
    throw std::invalid_argument(os.str());
  }
}

/// u = -Kp (q - qd) - Kd v + g(q), with v the measured or estimated velocity.
Vec2 pd_plus_gravity(const model::Parameters& p, const Vec2& qd, const PdGravityGains& gains, const Vec2& q,
                     const Vec2& v) {
  return -gains.kp.cwiseProduct(q - qd) - gains.kd.cwiseProduct(v) + model::calc_reduced_gravity(p, q);
}

}  // namespace

Vec2 NoTorque::torque(double /*t*/, std::span<const double> /*xi*/, const Measurement& /*y*/) const {
  return Vec2::Zero();
}

ConstantTorque::ConstantTorque(const Vec2& u) : u_(u) {
  if (!u.allFinite()) throw std::invalid_argument("ConstantTorque: torque must be finite");
}

Vec2 ConstantTorque::torque(double /*t*/, std::span<const double> /*xi*/, const Measurement& /*y*/) const {
  return u_;
}

void PdGravityGains::validate() const {
  require_nonnegative("kp", kp);
  require_nonnegative("kd", kd);
}

PdGravity::PdGravity(const model::Parameters& p, const Vec2& qd, const PdGravityGains& gains)
    : params_(p), qd_(qd), gains_(gains) {
  params_.validate();
  gains_.validate();
  if (!qd.allFinite()) throw std::invalid_argument("PdGravity: set point must be finite");
  // g(q) past the robot's threshold, as the compensator evaluates D and g
  // (docs/controller.md): the row where a plant stops needs the torque
  params_ = model::with_relaxed_threshold(params_);
}

Vec2 PdGravity::torque(double /*t*/, std::span<const double> /*xi*/, const Measurement& y) const {
  return pd_plus_gravity(params_, qd_, gains_, y.q, y.dq);
}

PdFiltered::PdFiltered(const model::Parameters& p, const Vec2& qd, const PdGravityGains& gains, double tau)
    : params_(p), qd_(qd), gains_(gains), tau_(tau) {
  params_.validate();
  gains_.validate();
  if (!qd.allFinite()) throw std::invalid_argument("PdFiltered: set point must be finite");
  if (!std::isfinite(tau) || tau <= 0.0) {
    throw std::invalid_argument("PdFiltered: filter time constant tau = " + std::to_string(tau) + ": must be > 0 [s]");
  }
  params_ = model::with_relaxed_threshold(params_);  // as PdGravity
}

void PdFiltered::initial_state(const Measurement& y0, std::span<double> xi) const {
  xi[0] = y0.q(0);
  xi[1] = y0.q(1);
}

void PdFiltered::derivative(double /*t*/, std::span<const double> xi, const Measurement& y,
                            std::span<double> dxi) const {
  dxi[0] = (y.q(0) - xi[0]) / tau_;
  dxi[1] = (y.q(1) - xi[1]) / tau_;
}

Vec2 PdFiltered::torque(double /*t*/, std::span<const double> xi, const Measurement& y) const {
  return pd_plus_gravity(params_, qd_, gains_, y.q, (y.q - Vec2(xi[0], xi[1])) / tau_);
}

}  // namespace fivebar::controller
