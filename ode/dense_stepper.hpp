#pragma once
/// A dense-output stepper of Boost.Odeint behind a plain interface.
///
/// Why a separate translation unit: Boost 1.74's uBLAS, which odeint's
/// rosenbrock4 requires for its state and Jacobian, calls
/// std::allocator::construct, removed in C++20. dense_stepper.cpp is
/// therefore compiled as C++17 (ode/CMakeLists.txt), and this header uses
/// nothing newer, so that the rest of fivebar stays C++20.

#include <memory>
#include <stdexcept>
#include <string>

namespace fivebar::ode {

/// The system the stepper integrates, x' = f(t, x).
class OdeFunctions {
 public:
  virtual ~OdeFunctions() = default;
  /// f(t, x) into dxdt.
  virtual void rhs(double t, const double* x, double* dxdt) const = 0;
  /// df/dx (row-major, size x size) and df/dt; used by rosenbrock4 only.
  virtual void jacobian(double t, const double* x, double* jac, double* dfdt) const = 0;
};

/// Which stepper: see OdeOptions::stepper.
enum class DenseStepperKind { rosenbrock4, dopri5 };

/// "rosenbrock4", "dopri5".
inline std::string to_string(DenseStepperKind k) { return k == DenseStepperKind::rosenbrock4 ? "rosenbrock4" : "dopri5"; }

/// Inverse of to_string; std::invalid_argument naming the valid names otherwise.
inline DenseStepperKind parse_dense_stepper(const std::string& name) {
  if (name == "rosenbrock4") return DenseStepperKind::rosenbrock4;
  if (name == "dopri5") return DenseStepperKind::dopri5;
  throw std::invalid_argument("unknown ODE stepper '" + name + "': expected dopri5 or rosenbrock4");
}

class DenseStepper {
 public:
  /// A controlled dense-output stepper with odeint's error checker
  /// (atol, rtol) for a system of `size` unknowns. `functions` must outlive it.
  static std::unique_ptr<DenseStepper> make(DenseStepperKind kind, double atol, double rtol, int size,
                                            const OdeFunctions* functions);
  virtual ~DenseStepper() = default;
  /// Restarts at (x, t) with trial step dt.
  virtual void initialize(const double* x, double t, double dt) = 0;
  /// One accepted step (odeint retries rejected ones internally; it throws
  /// std::runtime_error after its own limit of failed attempts).
  virtual void do_step() = 0;
  /// Dense-output state at t within the last step, into x.
  virtual void calc_state(double t, double* x) = 0;
  /// State at current_time().
  virtual const double* current_state() const = 0;
  virtual double current_time() const = 0;
  virtual double current_time_step() const = 0;
};

}  // namespace fivebar::ode
