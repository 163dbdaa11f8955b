// The user's PID against fivebar's two plants (the constrained DAE and the
// reduced ODE), judged by fivebar's checks and matchers.
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include <numbers>

#include "model/reduced_dynamics.hpp"        // fivebar::model::calc_reduced_gravity
#include "validation/controller_types.hpp"   // register_controller_type
#include "validation/runner.hpp"             // fivebar::validation::run_scenario
#include "validation/testing/matchers.hpp"   // Passes, ModelsAgreeWithin, ...

#include "pid_controller.hpp"

namespace {

using fivebar::Vec2;
namespace validation = fivebar::validation;
namespace matchers = fivebar::validation::testing;

constexpr double kDeg = std::numbers::pi / 180.0;

// the move of the paper's Fig. 3, a scenario built in code: robot (Table I
// by default), start, target and duration; every threshold takes its
// default from the solver tolerances (rtol 1e-8)
validation::Scenario pid_move() {
  validation::Scenario s;
  s.name = "example-pid";
  s.q0 = Vec2(90.0, 100.0) * kDeg;
  s.target = Vec2(150.0, 160.0) * kDeg;
  s.t_end = 3.0;
  s.requirements.settle_within = 2.5;
  s.requirements.final_error = 1e-4;
  return s;
}

TEST(PidController, PassesOnBothPlants) {
  const validation::Scenario s = pid_move();
  const example::PidController pid(s.target, example::PidGains{});
  const validation::Result r = validation::run_scenario(s, pid);
  EXPECT_THAT(r, matchers::Passes());
  EXPECT_EQ(r.scenario.controller.name, "example_pid");
  // the defaults at rtol 1e-8: drift 10 rtol [m], disagreement 1e3 rtol [rad]
  EXPECT_THAT(r, matchers::ConstraintDriftBelow(1e-7));
  EXPECT_THAT(r, matchers::ModelsAgreeWithin(1e-5));
  EXPECT_THAT(r, matchers::SettlesWithin(2.5));
}

// At rest the integral alone holds the arm against gravity: -Ki z = g(qd),
// with g from fivebar's reduced model (18), a route the PID never used. The
// residual motion after 3 s (final error <= 1e-4 rad, so Kp e <= 2e-3 N m)
// bounds the mismatch; it is checked at 5e-3 N m.
TEST(PidController, IntegralCarriesTheGravityLoadAtRest) {
  const validation::Scenario s = pid_move();
  const example::PidGains gains;
  const validation::Result r = validation::run_scenario(s, example::PidController(s.target, gains));
  ASSERT_TRUE(r.complete);
  const Vec2 g = fivebar::model::calc_reduced_gravity(s.robot, s.target);
  ASSERT_EQ(r.dae.rows.back().xi.size(), 2U);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(-gains.ki * r.dae.rows.back().xi[i], g[static_cast<Eigen::Index>(i)], 5e-3) << "joint " << i + 1;
  }
}

// Too weak a derivative gain against the integral: the loop J s^3 + Kd s^2 +
// Kp s + Ki is unstable when Kd Kp < J Ki (Routh), and the verdict must say
// the controller fails, while the simulation itself stays trustworthy.
TEST(PidController, AnUnstableTuningFailsTheControllerVerdict) {
  validation::Scenario s = pid_move();
  const example::PidController pid(s.target, example::PidGains{.kp = 0.5, .ki = 200.0, .kd = 0.0});
  s.t_end = 1.0;
  const validation::Result r = validation::run_scenario(s, pid);
  EXPECT_THAT(r, ::testing::Not(matchers::Passes()));
  EXPECT_EQ(r.controller_verdict, "fail");
}

// Registered as a controller type, the PID can be named by a scenario file
// (controller: {type: example_pid, kp: ..., ki: ..., kd: ...}) and run
// without code, as the built-in types are.
TEST(PidController, RegisteredAsATypeAScenarioFileNamesIt) {
  validation::ControllerType type;
  type.name = "example_pid";
  type.keys = {"kp", "ki", "kd"};
  type.parse = [](const validation::ControllerParams& p, validation::ControllerSpec*) {
    for (const char* k : {"kp", "ki", "kd"}) {
      if (p.has(k)) p.nonnegative(k);
    }
  };
  type.make = [](const validation::Scenario& s) -> std::unique_ptr<fivebar::controller::Controller> {
    const nlohmann::json& c = s.controller.params;
    const example::PidGains g{.kp = c.value("kp", 20.0), .ki = c.value("ki", 60.0), .kd = c.value("kd", 2.0)};
    return std::make_unique<example::PidController>(s.target, g);
  };
  validation::register_controller_type(type);
  const validation::Scenario s = validation::parse_scenario_text(R"(name: pid-from-file
initial: {q_deg: [90, 100]}
target: {q_deg: [150, 160]}
controller: {type: example_pid, kp: 20, ki: 60, kd: 2}
simulation: {t_end: 3.0}
requirements: {settle_within: 2.5, final_error: 1.0e-4}
)", "pid.yaml");
  const validation::Result r = validation::run_scenario(s);
  EXPECT_THAT(r, matchers::Passes());
  EXPECT_EQ(r.scenario.controller.type, "example_pid");
  // the same run as the object handed to run_scenario
  const validation::Result direct = validation::run_scenario(pid_move(), example::PidController(s.target, {}));
  EXPECT_EQ(r.dae.rows.back().q, direct.dae.rows.back().q);
  EXPECT_THROW(validation::parse_scenario_text("name: x\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [150, 160]}\n"
                                               "controller: {type: example_pid, kp: -1}\n", "bad.yaml"),
               validation::ScenarioError);
}

}  // namespace
