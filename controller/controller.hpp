#pragma once
/// The controller interface every plant closes its loop with (docs/architecture.md).
///
/// A controller has a state xi in R^n (n = state_size(), possibly 0), sees the
/// measured actuated angles y = q = (q1, q2) and, only when it declares
/// reads_velocity(), the actuated velocities dq as well. A continuous-time
/// controller's state is integrated by the plant's own solver, in the same
/// system as the plant:
///
///     dxi/dt = derivative(t, xi, y),   u = torque(t, xi, y).
///
/// Implementations must be deterministic and allocation-free in derivative()
/// and torque(): the integrators call them inside residuals and right-hand
/// sides. One controller type, two instances: each plant owns a clone().

#include <memory>
#include <optional>
#include <span>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "model/types.hpp"

namespace fivebar::model {
struct Parameters;
struct ReducedTerms;
}  // namespace fivebar::model

namespace fivebar::controller {

/// A controller that cannot go on (a user's controller raising an error, a
/// Python controller's exception): both plants stop at once, without the
/// retries a model error gets, and run_scenario rethrows it to the caller.
class ControllerError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// What a controller may measure at one instant.
struct Measurement {
  /// q = (q1, q2), actuated joint angles [rad]
  Vec2 q = Vec2::Zero();
  /// dq = (dq1, dq2), actuated joint velocities [rad/s]; zero (not measured)
  /// unless the controller's reads_velocity() is true
  Vec2 dq = Vec2::Zero();
  /// Not a measurement: a plant that has just evaluated its own reduced
  /// model at this q (the ODE plant's right-hand side) points here at those
  /// terms and the parameters they were computed with. A model-based
  /// controller whose own model equals plant_params exactly may read D(q)
  /// and g(q) from plant_terms instead of evaluating them again: the same
  /// numbers bit for bit, since D and g do not depend on dq. Any other
  /// controller ignores them (docs/controller.md, "Model terms from the plant").
  const model::ReducedTerms* plant_terms = nullptr;
  const model::Parameters* plant_params = nullptr;
};

class Controller {
 public:
  virtual ~Controller() = default;

  /// Short type name as used in scenario files, e.g. "pd_gravity".
  virtual std::string name() const = 0;
  /// n, the dimension of the controller state xi (0 for a static law).
  virtual int state_size() const { return 0; }
  /// Name of state component i, for output columns (e.g. "z1hat_1").
  virtual std::string state_name(int i) const { return "xi" + std::to_string(i + 1); }
  /// Its parameters by name (gains, time constants), for summary.json and
  /// the report when it runs as a user's controller; none by default.
  virtual std::vector<std::pair<std::string, double>> parameters() const { return {}; }
  /// Whether torque() and derivative() read Measurement::dq (state feedback).
  virtual bool reads_velocity() const { return false; }
  /// Whether torque() and derivative() ignore t. A plant may then skip
  /// differentiating in time (the ODE plant's df/dt). False unless declared.
  virtual bool time_invariant() const { return false; }
  /// xi(0) from the first measurement; xi.size() == state_size().
  virtual void initial_state(const Measurement& y0, std::span<double> xi) const;
  /// dxi/dt at (t, xi, y) into dxi; sizes == state_size().
  virtual void derivative(double t, std::span<const double> xi, const Measurement& y,
                          std::span<double> dxi) const;
  /// u = (u1, u2), motor torques at joints 1 and 2 [N m].
  virtual Vec2 torque(double t, std::span<const double> xi, const Measurement& y) const = 0;
  /// The derivatives both plants' Jacobians need, from the controller's own
  /// formulas: with z = (q1, q2, dq1, dq2, xi), du/dz into du_dz (2 x (4 + n))
  /// and dxi'/dz into df_dz (n x (4 + n)) at (t, xi, y); returns
  /// torque(t, xi, y). The dq columns must be zero unless reads_velocity().
  /// The default returns nothing, and the plant differences torque() and
  /// derivative() instead (controller::Sensitivities); d/dt is always
  /// differenced. Allocation-free, like torque().
  virtual std::optional<Vec2> jacobian(double t, std::span<const double> xi, const Measurement& y,
                                       Eigen::Ref<Eigen::MatrixXd> du_dz, Eigen::Ref<Eigen::MatrixXd> df_dz) const;
  /// An independent instance with the same configuration and no shared state.
  virtual std::unique_ptr<Controller> clone() const = 0;

 protected:
  Controller() = default;
  Controller(const Controller&) = default;
  Controller& operator=(const Controller&) = default;
};

}  // namespace fivebar::controller
