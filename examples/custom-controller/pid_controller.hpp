#pragma once
// A PID position controller for the five-bar's two motors, written outside
// fivebar against its Controller interface:
//
//   u = -Kp e - Ki z - Kd dq,   e = q - qd,   z' = e,
//
// with no model of the robot: the integral z takes up the gravity load, so
// at rest -Ki z = g(qd), the reduced gravity torque at the set point.

#include "controller/controller.hpp"  // fivebar::controller

namespace example {

struct PidGains {
  double kp = 20.0;   // [N m/rad]
  double ki = 60.0;   // [N m/(rad s)]
  double kd = 2.0;    // [N m s/rad]
};

class PidController final : public fivebar::controller::Controller {
 public:
  PidController(const fivebar::Vec2& qd, const PidGains& gains);

  std::string name() const override { return "example_pid"; }
  int state_size() const override { return 2; }
  std::string state_name(int i) const override { return i == 0 ? "z_1" : "z_2"; }
  bool reads_velocity() const override { return true; }
  bool time_invariant() const override { return true; }
  void initial_state(const fivebar::controller::Measurement& y0, std::span<double> xi) const override;
  void derivative(double t, std::span<const double> xi, const fivebar::controller::Measurement& y,
                  std::span<double> dxi) const override;
  fivebar::Vec2 torque(double t, std::span<const double> xi, const fivebar::controller::Measurement& y) const override;
  std::unique_ptr<fivebar::controller::Controller> clone() const override {
    return std::make_unique<PidController>(*this);
  }

 private:
  fivebar::Vec2 qd_;
  PidGains gains_;
};

}  // namespace example
