#pragma once
/// Torque saturation |u_i| <= u_max_i, for any controller.

#include "controller/controller.hpp"

namespace fivebar::controller {

/// Throws std::invalid_argument unless both limits are finite and > 0.
void validate_torque_limit(const Vec2& limit);

/// u clamped component-wise to [-limit, limit] [N m].
Vec2 saturate(const Vec2& u, const Vec2& limit);

/// Wraps a controller and clamps its torque. State, derivative and
/// measurement are the inner controller's: the inner controller does not
/// see the clamp (see ObserverInput for the compensator's choice).
class SaturatedController final : public Controller {
 public:
  SaturatedController(std::unique_ptr<Controller> inner, const Vec2& limit);
  SaturatedController(const SaturatedController& other);
  std::string name() const override { return inner_->name(); }
  int state_size() const override { return inner_->state_size(); }
  std::string state_name(int i) const override { return inner_->state_name(i); }
  bool reads_velocity() const override { return inner_->reads_velocity(); }
  bool time_invariant() const override { return inner_->time_invariant(); }
  void initial_state(const Measurement& y0, std::span<double> xi) const override { inner_->initial_state(y0, xi); }
  void derivative(double t, std::span<const double> xi, const Measurement& y, std::span<double> dxi) const override {
    inner_->derivative(t, xi, y, dxi);
  }
  Vec2 torque(double t, std::span<const double> xi, const Measurement& y) const override {
    return saturate(inner_->torque(t, xi, y), limit_);
  }
  std::unique_ptr<Controller> clone() const override { return std::make_unique<SaturatedController>(*this); }
  const Vec2& limit() const { return limit_; }

 private:
  std::unique_ptr<Controller> inner_;
  Vec2 limit_;
};

}  // namespace fivebar::controller
