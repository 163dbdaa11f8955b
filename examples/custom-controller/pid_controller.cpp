#include "pid_controller.hpp"

namespace example {

PidController::PidController(const fivebar::Vec2& qd, const PidGains& gains) : qd_(qd), gains_(gains) {}

void PidController::initial_state(const fivebar::controller::Measurement&, std::span<double> xi) const {
  xi[0] = 0.0;
  xi[1] = 0.0;
}

void PidController::derivative(double, std::span<const double>, const fivebar::controller::Measurement& y,
                               std::span<double> dxi) const {
  dxi[0] = y.q[0] - qd_[0];
  dxi[1] = y.q[1] - qd_[1];
}

fivebar::Vec2 PidController::torque(double, std::span<const double> xi,
                                    const fivebar::controller::Measurement& y) const {
  fivebar::Vec2 u;
  for (int i = 0; i < 2; ++i) {
    u[i] = -gains_.kp * (y.q[i] - qd_[i]) - gains_.ki * xi[static_cast<std::size_t>(i)] - gains_.kd * y.dq[i];
  }
  return u;
}

}  // namespace example
