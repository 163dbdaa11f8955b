#include "ode/options.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fivebar::ode {
namespace {

template <typename T>
void require(bool ok, const char* field, T value, const char* condition) {
  if (ok) return;
  std::ostringstream os;
  os << "OdeOptions::" << field << " = " << value << ": must be " << condition;
  throw std::invalid_argument(os.str());
}

}  // namespace

std::string to_string(Stepper s) {
  switch (s) {
    case Stepper::rosenbrock4: return "rosenbrock4";
    case Stepper::dopri5: return "dopri5";
  }
  return "unknown";
}

Stepper parse_stepper(const std::string& name) {
  if (name == "rosenbrock4") return Stepper::rosenbrock4;
  if (name == "dopri5") return Stepper::dopri5;
  throw std::invalid_argument("unknown ODE stepper '" + name + "': expected rosenbrock4 or dopri5");
}

void OdeOptions::validate() const {
  require(std::isfinite(rtol) && rtol > 0.0 && rtol < 1.0, "rtol", rtol, "in (0, 1)");
  require(std::isfinite(atol) && atol > 0.0, "atol", atol, "finite and > 0");
  require(std::isfinite(initial_dt) && initial_dt > 0.0, "initial_dt", initial_dt, "finite and > 0");
  require(max_steps > 0, "max_steps", max_steps, "> 0");
}

}  // namespace fivebar::ode
