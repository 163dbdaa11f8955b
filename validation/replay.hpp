#pragma once
/// The replay diagnostic's input (docs/validation.md, "The replay"): the
/// DAE run's torques played open loop into an ODE plant.

#include <memory>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "controller/controller.hpp"
#include "model/types.hpp"

namespace fivebar::validation {

/// The DAE run's torque history as an open-loop input, known one row at a
/// time: linear between the last two DAE rows, or held (zero-order) for a
/// sampled controller; before the first and after the last row, the
/// nearest row's torque.
class TorqueReplay final : public controller::Controller {
 public:
  /// history: the DAE rows so far (the replay reads the last two)
  TorqueReplay(const std::vector<std::pair<double, Vec2>>* history, bool hold) : history_(history), hold_(hold) {}
  std::string name() const override { return "replay"; }
  /// Held, the torque is constant between the DAE rows, where the replay
  /// restarts (as a sampled controller's): no df/dt. A difference in t
  /// would straddle the next row's jump near its end and read it as a
  /// derivative of (jump) / sqrt(eps).
  bool time_invariant() const override { return hold_; }
  Vec2 torque(double t, std::span<const double> /*xi*/, const controller::Measurement& /*y*/) const override {
    const std::vector<std::pair<double, Vec2>>& h = *history_;
    if (h.size() == 1 || t >= h.back().first) return h.back().second;
    const auto& a = h[h.size() - 2];
    const auto& b = h.back();
    if (t <= a.first) return a.second;
    if (hold_) return a.second;
    const double w = (t - a.first) / (b.first - a.first);
    return (1.0 - w) * a.second + w * b.second;
  }
  std::unique_ptr<controller::Controller> clone() const override { return std::make_unique<TorqueReplay>(*this); }

 private:
  const std::vector<std::pair<double, Vec2>>* history_;
  bool hold_;
};

}  // namespace fivebar::validation
