#pragma once
/// Baseline controllers for comparison with the paper's compensator, and the
/// open-loop inputs the plant tests use.

#include "controller/controller.hpp"
#include "model/parameters.hpp"

namespace fivebar::controller {

/// `none`: u = 0, free motion under gravity.
class NoTorque final : public Controller {
 public:
  std::string name() const override { return "none"; }
  bool time_invariant() const override { return true; }
  Vec2 torque(double t, std::span<const double> xi, const Measurement& y) const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<NoTorque>(*this); }
};

/// `constant`: fixed motor torques u [N m].
class ConstantTorque final : public Controller {
 public:
  /// u, the torques applied at joints 1 and 2 for all t [N m]; must be finite
  explicit ConstantTorque(const Vec2& u);
  std::string name() const override { return "constant"; }
  bool time_invariant() const override { return true; }
  Vec2 torque(double t, std::span<const double> xi, const Measurement& y) const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<ConstantTorque>(*this); }

 private:
  Vec2 u_;
};

/// Gains of the PD-plus-gravity law.
struct PdGravityGains {
  /// Kp, proportional gain per joint [N m/rad]; >= 0
  Vec2 kp = Vec2(20.0, 20.0);
  /// Kd, derivative gain per joint [N m s/rad]; >= 0
  Vec2 kd = Vec2(2.0, 2.0);
  /// Throws std::invalid_argument naming the field ("PdGravityGains::kp[1] = -1: must be >= 0").
  void validate() const;
};

/// `pd_gravity`: u = -Kp (q - qd) - Kd dq + g(q), PD plus gravity compensation
/// with the reduced gravity g of (18), the state-feedback law of the paper's
/// reference [10]. Reads velocities.
class PdGravity final : public Controller {
 public:
  /// p: the robot whose gravity is compensated; qd: set point [rad]
  PdGravity(const model::Parameters& p, const Vec2& qd, const PdGravityGains& gains);
  std::string name() const override { return "pd_gravity"; }
  bool time_invariant() const override { return true; }
  bool reads_velocity() const override { return true; }
  Vec2 torque(double t, std::span<const double> xi, const Measurement& y) const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<PdGravity>(*this); }

 private:
  model::Parameters params_;
  Vec2 qd_;
  PdGravityGains gains_;
};

/// `pd_filtered`: PD plus gravity with the velocity taken from a first-order
/// filtered derivative of the measured angles, the practice the paper argues
/// against. State w (2), a low-pass copy of y:
///   w' = (y - w) / tau,  dq_est = (y - w) / tau  (= s / (tau s + 1) y),
///   u = -Kp (y - qd) - Kd dq_est + g(y).
/// Output feedback: reads no velocity. w(0) = y(0), so dq_est(0) = 0.
class PdFiltered final : public Controller {
 public:
  /// tau: filter time constant [s], > 0
  PdFiltered(const model::Parameters& p, const Vec2& qd, const PdGravityGains& gains, double tau);
  std::string name() const override { return "pd_filtered"; }
  int state_size() const override { return 2; }
  std::string state_name(int i) const override { return i == 0 ? "w_1" : "w_2"; }
  bool time_invariant() const override { return true; }
  void initial_state(const Measurement& y0, std::span<double> xi) const override;
  void derivative(double t, std::span<const double> xi, const Measurement& y, std::span<double> dxi) const override;
  Vec2 torque(double t, std::span<const double> xi, const Measurement& y) const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<PdFiltered>(*this); }

 private:
  model::Parameters params_;
  Vec2 qd_;
  PdGravityGains gains_;
  double tau_;
};

}  // namespace fivebar::controller
