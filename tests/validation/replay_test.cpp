/// The replay's held torque history (a sampled controller's run) on the ODE
/// plant, as the runner drives it: one DAE row at a time, the plant stopped
/// and restarted at each row.

#include "validation/replay.hpp"

#include <cmath>
#include <cstdio>
#include <memory>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "model/parameters.hpp"
#include "ode/ode_plant.hpp"
#include "support/configurations.hpp"

namespace fivebar::validation {
namespace {

/// The replay's own input, but saying it reads t: the route before the
/// held history declared itself time-invariant (b3dd095).
class ReadsT final : public controller::Controller {
 public:
  explicit ReadsT(std::unique_ptr<controller::Controller> inner) : inner_(std::move(inner)) {}
  std::string name() const override { return "replay"; }
  bool time_invariant() const override { return false; }
  Vec2 torque(double t, std::span<const double> xi, const controller::Measurement& y) const override { return inner_->torque(t, xi, y); }
  std::unique_ptr<controller::Controller> clone() const override { return std::make_unique<ReadsT>(inner_->clone()); }

 private:
  std::unique_ptr<controller::Controller> inner_;
};

struct Replayed {
  Vec4 q;
  long steps;
};

/// 200 rows 1 ms apart whose torque jumps at every row, held in between.
Replayed replay(ode::Stepper stepper, double rtol, bool declared) {
  std::vector<std::pair<double, Vec2>> history;
  const auto torque_at = [](long k) { return Vec2(0.3 * std::sin(0.7 * static_cast<double>(k)), -0.2 * std::cos(1.3 * static_cast<double>(k))); };
  history.emplace_back(0.0, torque_at(0));
  ode::OdeOptions o;
  o.stepper = stepper;
  o.rtol = rtol;
  o.atol = rtol / 100;
  std::unique_ptr<controller::Controller> c = std::make_unique<TorqueReplay>(&history, true);
  if (!declared) c = std::make_unique<ReadsT>(std::move(c));
  ode::OdePlant plant(model::Parameters{}, o, std::move(c));
  plant.reset(testing::paper_initial(), Vec2::Zero());
  for (long k = 1; k <= 200; ++k) {
    const double t = 1e-3 * static_cast<double>(k);
    history.emplace_back(t, torque_at(k));  // the runner's order: the DAE row first, then the replay to it
    if (history.size() > 2) history.erase(history.begin());
    EXPECT_EQ(plant.advance_to(t, true), plant::Status::ok);
  }
  return {plant.sample().q, plant.stats().steps};
}

// Held, the torque is constant on each interval and the plant restarts at
// each row: df/dt = 0 is exact. rosenbrock4 then agrees with dopri5 (which
// needs no df/dt) at rtol 1e-10 to 1e-7 rad, a hundred times what two
// integrations at that tolerance leave on this 0.2 s open-loop motion
// (measured 1.4e-9 rad). Said to read t, the same input is differenced in
// t, and a difference taken within sqrt(eps) t of the next row reads the
// jump there as a derivative of jump / sqrt(eps): the steps that cross a row
// are rejected over again. Measured at rtol 1e-10: 5975 steps held, 10941
// differenced, dopri5 5342; the held replay must take fewer (with the
// declaration removed both take the same).
TEST(Replay, AHeldHistoryIsTimeInvariantBetweenRows) {
  const Replayed reference = replay(ode::Stepper::dopri5, 1e-10, true);
  const Replayed held = replay(ode::Stepper::rosenbrock4, 1e-10, true);
  const Replayed differenced = replay(ode::Stepper::rosenbrock4, 1e-10, false);
  const double gap = (held.q - reference.q).cwiseAbs().maxCoeff();
  std::printf("held: %.2e rad from dopri5 in %ld steps; differenced in t: %ld steps (dopri5: %ld)\n", gap, held.steps,
              differenced.steps, reference.steps);
  EXPECT_LT(gap, 1e-7);
  EXPECT_LT(held.steps, differenced.steps);
}

}  // namespace
}  // namespace fivebar::validation
