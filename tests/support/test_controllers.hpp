#pragma once
/// Small controllers for plant tests: they exercise every path of the
/// controller interface (own state, velocity feedback) with simple laws.

#include <cmath>

#include "controller/controller.hpp"

namespace fivebar::testing {

/// A nonlinear dynamic controller that reads velocities, state size 2:
///   xi' = -3 xi + sin(q - q0) + 0.1 dq,   u = -0.5 xi - 0.2 dq + 0.3 cos(q).
/// Not meant to control anything; meant to make every Jacobian block non-zero.
class DynamicTestController final : public controller::Controller {
 public:
  std::string name() const override { return "dynamic_test"; }
  int state_size() const override { return 2; }
  bool reads_velocity() const override { return true; }
  void initial_state(const controller::Measurement& /*y0*/, std::span<double> xi) const override {
    xi[0] = 0.05;
    xi[1] = -0.02;
  }
  void derivative(double /*t*/, std::span<const double> xi, const controller::Measurement& y,
                  std::span<double> dxi) const override {
    for (std::size_t i = 0; i < 2; ++i) {
      const auto k = static_cast<Eigen::Index>(i);
      dxi[i] = -3.0 * xi[i] + std::sin(y.q(k) - 1.7) + 0.1 * y.dq(k);
    }
  }
  Vec2 torque(double /*t*/, std::span<const double> xi, const controller::Measurement& y) const override {
    return Vec2(-0.5 * xi[0] - 0.2 * y.dq(0) + 0.3 * std::cos(y.q(0)),
                -0.5 * xi[1] - 0.2 * y.dq(1) + 0.3 * std::cos(y.q(1)));
  }
  std::unique_ptr<controller::Controller> clone() const override {
    return std::make_unique<DynamicTestController>(*this);
  }
};

}  // namespace fivebar::testing
