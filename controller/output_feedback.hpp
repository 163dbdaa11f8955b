#pragma once
/// The paper's linear output-feedback compensator (Section III): a linear
/// high-gain observer (27) of the error coordinates and the controller (31),
/// mapped to torques by (33).
///
///   z1 = q - qd (measured),  state xi = (z1hat, z2hat) in R^4
///   z1hat' = z2hat + L a (z1 - z1hat)
///   z2hat' = v     + L^2 b (z1 - z1hat)                      (27)
///   xi2 = z2hat + L d1 z1hat,  d1 = 2 + a^2 / 4              (30)
///   v = L^2 d1^2 z1hat - (L^2 + L d2 + c1) xi2,  d2 = (b + a d1)^2 + d1 + 1/4   (31, first line)
///   u = D(q') v + g(q'),  q' = sigma(y)                       (33)
///
/// The printed second line of (31) does not follow from the first
/// (docs/paper-erratum.md); it is available, for the erratum test only, as
/// ControlLaw::printed_second_line.

#include <algorithm>
#include <optional>

#include "controller/controller.hpp"
#include "model/parameters.hpp"

namespace fivebar::controller {

/// Which line of (31) computes v.
enum class ControlLaw {
  first_line,           ///< v = L^2 d1^2 z1hat - (L^2 + L d2 + c1) xi2 (the one the proof supports; default)
  printed_second_line,  ///< v = L d1 (L d1 - 1) z1hat - (L^2 + L d2 + c1) z2hat (as printed; wrong sign)
};

/// What the observer (27) is fed as v when the torque saturates.
enum class ObserverInput {
  commanded,  ///< the v of (31), as the paper writes the observer (default)
  applied,    ///< v = D^{-1} (u_sat - g), what the saturated torque really produces
};

/// The compensator's parameters.
struct OutputFeedbackGains {
  /// L > 1, observer (high) gain [1/s]; the paper's simulations use 800
  double L = 20.0;
  /// a > 0, observer polynomial s^2 + a s + b [-]; not given by the paper, 2 by default
  double a = 2.0;
  /// b > 0 [-]; not given by the paper, 1 by default (a = 2, b = 1: double root at -1)
  double b = 1.0;
  /// c1 > 0 of the proof [1/s]; not given by the paper, 1 by default
  double c1 = 1.0;

  /// d1 = 2 + a^2 / 4 of (30)
  double d1() const { return 2.0 + 0.25 * a * a; }
  /// d2 = (b + a d1)^2 + d1 + 1/4 of (31)
  double d2() const { const double k = b + a * d1(); return k * k + d1() + 0.25; }
  /// L* = max{c1 d1^2, 3 c1 / 2} of Remark 1: the theorem needs L > L*
  double l_star() const { return std::max(c1 * d1() * d1(), 1.5 * c1); }
  /// k2 = L^2 + L d2 + c1, xi2's gain in v of (31) [1/s^2]
  double k2() const { return L * L + L * d2() + c1; }
  /// k_z1 = L^2 d1^2 - k2 L d1, so that v of (31) is k_z1 z1hat - k2 z2hat [1/s^3]
  double k_z1() const { return L * L * d1() * d1() - k2() * L * d1(); }
  /// Throws std::invalid_argument naming the field ("OutputFeedbackGains::L = 0.5: must be > 1").
  void validate() const;
};

/// v of (31), first line, v = L^2 d1^2 z1hat - k2 xi2 with xi2 = z2hat + L d1
/// z1hat, for error coordinates of any size (the five-bar's two, or a
/// mechanism's independent ones) into *v (sized; one expression, no
/// temporary: allocation-free for dynamic sizes) [rad/s^2].
template <class Vector>
void calc_compensator_v(const OutputFeedbackGains& g, const Vector& z1hat, const Vector& z2hat, Vector* v) {
  const double l = g.L;
  const double d1 = g.d1();
  v->noalias() = l * l * d1 * d1 * z1hat - g.k2() * (z2hat + l * d1 * z1hat);
}

/// Everything else the compensator needs.
struct OutputFeedbackOptions {
  /// line of (31) in use
  ControlLaw law = ControlLaw::first_line;
  /// observer input under saturation
  ObserverInput observer_input = ObserverInput::commanded;
  /// |u_i| <= torque_limit_i [N m], used by ObserverInput::applied to know
  /// the applied torque; the saturation itself is SaturatedController's job
  std::optional<Vec2> torque_limit;
  /// z2hat(0) [rad/s]; the paper starts the observer at rest
  Vec2 initial_z2hat = Vec2::Zero();
  /// z1hat(0) [rad]; empty: z1(0) = y(0) - qd, the measured error
  std::optional<Vec2> initial_z1hat;
};

class OutputFeedback final : public Controller {
 public:
  /// p: the robot whose D and g the law uses; qd: set point [rad].
  OutputFeedback(const model::Parameters& p, const Vec2& qd, const OutputFeedbackGains& gains,
                 const OutputFeedbackOptions& options = {});
  std::string name() const override { return "output_feedback"; }
  int state_size() const override { return 4; }
  std::string state_name(int i) const override;
  bool time_invariant() const override { return true; }
  void initial_state(const Measurement& y0, std::span<double> xi) const override;
  void derivative(double t, std::span<const double> xi, const Measurement& y, std::span<double> dxi) const override;
  Vec2 torque(double t, std::span<const double> xi, const Measurement& y) const override;
  /// In closed form: u = D(q) v + g(q) and xi' are linear in xi
  /// (v = k_z1 z1hat - k2 z2hat), xi' is linear in q, and du/dq at fixed v
  /// is -D(q) d ddq/dq of the reduced model at rest (u is its inverse
  /// dynamics there: ddq(q, 0, u(q)) = v), from
  /// model::calc_reduced_acceleration_jacobian. Nothing (differences of the
  /// whole law) when the observer is fed the applied torque.
  std::optional<Vec2> jacobian(double t, std::span<const double> xi, const Measurement& y,
                               Eigen::Ref<Eigen::MatrixXd> du_dz, Eigen::Ref<Eigen::MatrixXd> df_dz) const override;
  std::unique_ptr<Controller> clone() const override { return std::make_unique<OutputFeedback>(*this); }

  /// v of (31) from the observer state (z1hat, z2hat) [rad/s^2].
  Vec2 calc_v(const Vec2& z1hat, const Vec2& z2hat) const;
  const OutputFeedbackGains& gains() const { return gains_; }
  const Vec2& set_point() const { return qd_; }

 private:
  struct AtRest {
    Mat2 mass;
    Vec2 gravity;
  };
  /// D and g of the controller's own model at y.q: the plant's when it
  /// passed them for this very model (Measurement::plant_terms), else computed
  AtRest model_at(const Measurement& y) const;
  bool plant_terms_usable(const Measurement& y) const;
  /// v by the printed second line of (31) (the erratum's test, or its fault)
  bool uses_printed_line() const;

  model::Parameters params_;
  Vec2 qd_;
  OutputFeedbackGains gains_;
  OutputFeedbackOptions options_;
};

}  // namespace fivebar::controller
