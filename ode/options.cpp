#include "ode/options.hpp"

#include <cmath>
#include <stdexcept>

#include "model/errors.hpp"

namespace fivebar::ode {

std::string to_string(Stepper s) {
  switch (s) {
    case Stepper::automatic: return "auto";
    case Stepper::rosenbrock4: return "rosenbrock4";
    case Stepper::dopri5: return "dopri5";
  }
  return "unknown";
}

Stepper parse_stepper(const std::string& name) {
  if (name == "auto") return Stepper::automatic;
  if (name == "rosenbrock4") return Stepper::rosenbrock4;
  if (name == "dopri5") return Stepper::dopri5;
  throw std::invalid_argument("unknown ODE stepper '" + name + "': expected auto, rosenbrock4 or dopri5");
}

std::string to_string(Jacobian j) {
  switch (j) {
    case Jacobian::analytic: return "analytic";
    case Jacobian::finite_difference: return "finite_difference";
  }
  return "unknown";
}

Jacobian parse_jacobian(const std::string& name) {
  if (name == "analytic") return Jacobian::analytic;
  if (name == "finite_difference") return Jacobian::finite_difference;
  throw std::invalid_argument("unknown ODE Jacobian '" + name + "': expected analytic or finite_difference");
}

void OdeOptions::validate() const {
  require_field("OdeOptions", std::isfinite(rtol) && rtol > 0.0 && rtol < 1.0, "rtol", rtol, "in (0, 1)");
  require_field("OdeOptions", std::isfinite(atol) && atol > 0.0, "atol", atol, "finite and > 0");
  require_field("OdeOptions", std::isfinite(initial_dt) && initial_dt > 0.0, "initial_dt", initial_dt, "finite and > 0");
  require_field("OdeOptions", max_steps > 0, "max_steps", max_steps, "> 0");
}

}  // namespace fivebar::ode
