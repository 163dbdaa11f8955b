#include "controller/controller.hpp"

#include <algorithm>

namespace fivebar::controller {

void Controller::initial_state(const Measurement& /*y0*/, std::span<double> xi) const {
  std::fill(xi.begin(), xi.end(), 0.0);
}

void Controller::derivative(double /*t*/, std::span<const double> /*xi*/, const Measurement& /*y*/,
                            std::span<double> dxi) const {
  std::fill(dxi.begin(), dxi.end(), 0.0);
}

std::optional<Vec2> Controller::jacobian(double /*t*/, std::span<const double> /*xi*/, const Measurement& /*y*/,
                                         Eigen::Ref<Eigen::MatrixXd> /*du_dz*/, Eigen::Ref<Eigen::MatrixXd> /*df_dz*/) const {
  return std::nullopt;
}

}  // namespace fivebar::controller
