#include "controller/saturation.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace fivebar::controller {

void validate_torque_limit(const Vec2& limit) {
  for (int i = 0; i < 2; ++i) {
    if (std::isfinite(limit(i)) && limit(i) > 0.0) continue;
    std::ostringstream os;
    os << "torque_limit[" << i << "] = " << limit(i) << ": must be finite and > 0 [N m]";
    throw std::invalid_argument(os.str());
  }
}

Vec2 saturate(const Vec2& u, const Vec2& limit) { return u.cwiseMax(-limit).cwiseMin(limit); }

SaturatedController::SaturatedController(std::unique_ptr<Controller> inner, const Vec2& limit)
    : inner_(std::move(inner)), limit_(limit) {
  if (!inner_) throw std::invalid_argument("SaturatedController: no inner controller");
  validate_torque_limit(limit_);
}

SaturatedController::SaturatedController(const SaturatedController& other)
    : Controller(other), inner_(other.inner_->clone()), limit_(other.limit_) {}

}  // namespace fivebar::controller
