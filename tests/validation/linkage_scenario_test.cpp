// Scenarios on a linkage (validation/linkage_scenario.hpp): the shipped ones
// read and run, a mechanism given inline, a tree without loops, and bad
// files refused with file, line and key path.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "model/kinematics.hpp"
#include "validation/linkage_scenario.hpp"
#include "validation/mechanism_run.hpp"
#include "validation/scenario.hpp"

namespace fivebar::validation {
namespace {

using model::VecX;

std::string linkages(const std::string& name) { return std::string(FIVEBAR_SCENARIO_DIR) + "/linkages/" + name; }

std::string write_temp(const std::string& name, const std::string& text) {
  const std::filesystem::path p = std::filesystem::temp_directory_path() / ("fivebar-linkage-scenario-" + name);
  std::ofstream(p) << text;
  return p.string();
}

TEST(LinkageScenario, EveryShippedOneIsALinkageScenarioAndPassesWithItsController) {
  int seen = 0;
  for (const auto& e : std::filesystem::directory_iterator(std::string(FIVEBAR_SCENARIO_DIR) + "/linkages")) {
    const std::string path = e.path().string();
    ASSERT_TRUE(is_linkage_scenario(path)) << path;
    const LinkageScenario s = parse_linkage_scenario_file(path);
    EXPECT_EQ(s.name + ".yaml", e.path().filename().string());
    EXPECT_TRUE(s.options.requirements.any()) << path;  // each states what its controller must do
    const MechanismRunResult r = run_mechanism(s.mechanism, s.options, [](const std::string&, const Row&) {});
    EXPECT_EQ(r.verdict, "pass") << path;
    EXPECT_EQ(r.controller_verdict, "pass") << path;
    ++seen;
  }
  EXPECT_GE(seen, 3);
  // the five-bar's own scenarios are not linkage scenarios
  EXPECT_FALSE(is_linkage_scenario(std::string(FIVEBAR_SCENARIO_DIR) + "/paper-fig3.yaml"));
}

TEST(LinkageScenario, AnInlinePendulumHoldsItsTargetWithItsStaticLoad) {
  // a tree (nc = 0: no closure, no dependent coordinate): PD plus the static
  // load ends at rest on 45 deg, where the input is the load of a uniform
  // bar, m g (l / 2) cos(45 deg), to 1e-9 (the transient has decayed by 3 s)
  const LinkageScenario s = parse_linkage_scenario_file(linkages("pendulum-inline.yaml"));
  ASSERT_EQ(s.mechanism.mechanism->nc(), 0);
  Row last;
  const MechanismRunResult r = run_mechanism(s.mechanism, s.options, [&](const std::string& plant, const Row& row) {
    if (plant == "dae") last = row;
  });
  ASSERT_EQ(r.verdict, "pass");
  const double load = 1.0 * 9.81 * 0.25 * std::cos(std::numbers::pi / 4.0);
  EXPECT_NEAR(last.u(0), load, 1e-9 * load);
  EXPECT_NEAR(last.q(0), std::numbers::pi / 4.0, 1e-9);
}

TEST(LinkageScenario, TheMetricsPeakRateAndLeastMarginAreTheRowsOwn) {
  // the paper's move on the five-bar linkage for 0.3 s: peak_velocity is the
  // largest |(q1', q2')| of the rows handed out, min_margin the smallest
  // five-bar margin |sin(q1 + q3 - q2 - q4)| (docs/model.md) over them
  LinkageScenario s = parse_linkage_scenario_file(linkages("five-bar-compensator.yaml"));
  s.options.t_end = 0.3;
  s.options.requirements = {};  // it would not settle in 0.3 s
  double peak[2] = {0.0, 0.0}, least[2] = {1.0, 1.0};
  const MechanismRunResult r = run_mechanism(s.mechanism, s.options, [&](const std::string& plant, const Row& row) {
    const int k = plant == "dae" ? 0 : 1;
    peak[k] = std::max(peak[k], std::hypot(row.dq(0), row.dq(1)));
    least[k] = std::min(least[k], std::abs(std::sin(row.q(0) + row.q(2) - row.q(1) - row.q(3))));
  });
  ASSERT_EQ(r.verdict, "pass");
  EXPECT_NEAR(r.dae_metrics.peak_velocity, peak[0], 1e-12 * peak[0]);
  EXPECT_NEAR(r.ode_metrics.peak_velocity, peak[1], 1e-12 * peak[1]);
  EXPECT_NEAR(r.dae_metrics.min_margin, least[0], 1e-12);
  EXPECT_NEAR(r.ode_metrics.min_margin, least[1], 1e-12);
  EXPECT_GT(peak[0], 1.0);      // the move is under way
  EXPECT_LT(least[0], 0.9);     // and the margin moved from its start
}

TEST(LinkageScenario, AStartFarFromTheFilesConfigurationStaysOnItsBranch) {
  // Newton from robots/five-bar.yaml's configuration (90, 100) deg straight
  // to (110, 70) deg lands on another branch; continuation from the file's
  // configuration keeps the closed form's (docs/model.md: P above the elbows)
  for (const auto& [q1, q2] : {std::pair{110.0, 70.0}, {60.0, 130.0}, {120.0, 130.0}}) {
    const std::string text = "name: far\nrobot: {kind: linkage, file: " + std::string(FIVEBAR_SCENARIO_DIR) +
                             "/robots/five-bar.yaml}\ninitial: {q_deg: [" + std::to_string(q1) + ", " + std::to_string(q2) +
                             "]}\nsimulation: {t_end: 0.1}\n";
    const LinkageScenario s = parse_linkage_scenario_file(write_temp("far.yaml", text));
    const Vec4 closed = model::calc_sigma(model::Parameters{}, Vec2(q1, q2) * (std::numbers::pi / 180.0));
    for (int i = 0; i < 4; ++i) {
      EXPECT_NEAR(std::remainder(s.mechanism.configuration(i) - closed(i), 2.0 * std::numbers::pi), 0.0, 1e-12) << q1 << ", " << q2 << " q" << i + 1;
    }
  }
  // a path through the parallel singularity has no branch to follow
  const std::string through = "name: through\nrobot:\n  kind: linkage\n  file: " + std::string(FIVEBAR_SCENARIO_DIR) +
                              "/robots/five-bar.yaml\ninitial: {q_deg: [10, 150]}\nsimulation: {t_end: 0.1}\n";
  try {
    parse_linkage_scenario_file(write_temp("through.yaml", through));
    ADD_FAILURE() << "accepted a start across the singularity";
  } catch (const InfeasibleStartError& e) {
    EXPECT_THAT(e.what(), ::testing::HasSubstr("initial: the straight path from the file's configuration to this start passes a singular configuration"));
  }
}

TEST(LinkageScenario, AControllerModelOfItsOwnIsAssembledAtTheStart) {
  // the compensator on the five-bar file's own model from (100, 110) deg:
  // the model (the same file here) is taken to the scenario's start by
  // continuation from its configuration, and closes there
  const std::string robot = std::string(FIVEBAR_SCENARIO_DIR) + "/robots/five-bar.yaml";
  const std::string text = "name: own\nrobot: {kind: linkage, file: " + robot + "}\ninitial: {q_deg: [100, 110]}\ntarget: {q_deg: [150, 160]}\n"
                           "controller: {type: output_feedback, L: 20, model: " + robot + "}\nsimulation: {t_end: 0.1}\n";
  const LinkageScenario s = parse_linkage_scenario_file(write_temp("own.yaml", text));
  ASSERT_TRUE(s.controller_model && s.options.controller_model);
  EXPECT_EQ(s.options.controller_model, s.controller_model->mechanism);
  const VecX& q = s.controller_model->configuration;
  EXPECT_EQ(q(0), s.mechanism.configuration(0));
  EXPECT_EQ(q(1), s.mechanism.configuration(1));
  auto d = s.controller_model->mechanism->make_data();
  s.controller_model->mechanism->calc_constraint(q, *d);
  EXPECT_LT(d->phi.cwiseAbs().maxCoeff(), 1e-12);
  // the same robot as its model: the run is the one without a model of its own, row for row
  LinkageScenario plain = s;
  plain.options.controller_model.reset();
  std::vector<VecX> a, b;
  run_mechanism(s.mechanism, s.options, [&](const std::string&, const Row& r) { a.push_back(r.u); });
  run_mechanism(plain.mechanism, plain.options, [&](const std::string&, const Row& r) { b.push_back(r.u); });
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) EXPECT_EQ(a[k], b[k]) << k;
}

TEST(LinkageScenario, RefusesBadFilesWithLineAndKeyPath) {
  const std::string head = "name: x\nrobot:\n  kind: linkage\n";
  const std::string pendulum = "  joints:\n    - {name: t, parent: ground, child: bar}\n  actuated: [t]\n  configuration: {q: [0]}\n";
  struct Case {
    std::string text, message;
  };
  const Case cases[] = {
      {head + "  bodies:\n    - {name: bar, mas: 1, inertia: 0.1}\n" + pendulum + "simulation: {t_end: 1}\n",
       "bad.yaml:5:19: robot.bodies[0].mas: unknown key 'mas' (did you mean 'mass'?)"},
      {head + "  bodies:\n    - {name: bar, mass: 1, inertia: 0.1}\n" + pendulum + "controller: {type: pd, kp: [1], kd: [1]}\nsimulation: {t_end: 1}\n",
       "controller: a pd controller needs 'target'"},
      {head + "  bodies:\n    - {name: bar, mass: 1, inertia: 0.1}\n" + pendulum +
           "target: {q: [1, 2]}\ncontroller: {type: pd, kp: [1], kd: [1]}\nsimulation: {t_end: 1}\n",
       "target.q: expected a list of 1 numbers, one per actuated coordinate"},
      {head + "  bodies:\n    - {name: bar, mass: 1, inertia: 0.1}\n" + pendulum + "simulation: {dt: 1}\n",
       "simulation.dt: unknown key 'dt'"},
      {head + "  bodies:\n    - {name: bar, mass: 1, inertia: 0.1}\n" + pendulum + "simulation: {t_end: 1, stepper: auto}\n",
       "simulation.stepper: unknown ODE stepper 'auto': expected dopri5 or rosenbrock4"},
      {head + "  bodies:\n    - {name: bar, mass: 1, inertia: 0.1}\n" + pendulum + "simulation: {t_end: 1}\nrequirements: {max_torque: 1}\n",
       "requirements.max_torque: unknown key 'max_torque': a linkage's inputs are torques or forces: the key is max_input"},
      {head + "  bodies:\n    - {name: bar, mass: 1, inertia: 0.1}\n" + pendulum + "simulation: {t_end: 1}\nrequirements: {final_error: 1}\n",
       "need a target"},
      // a model of its own is for the model-based laws, and has the robot's joints
      {head + "  bodies:\n    - {name: bar, mass: 1, inertia: 0.1}\n" + pendulum +
           "target: {q: [1]}\ncontroller: {type: pd, kp: [1], kd: [1], model: " + std::string(FIVEBAR_SCENARIO_DIR) +
           "/robots/four-bar.yaml}\nsimulation: {t_end: 1}\n",
       "controller.model: only a model-based law (pd_gravity, the compensator) has a model of its own"},
      {head + "  bodies:\n    - {name: bar, mass: 1, inertia: 0.1}\n" + pendulum +
           "target: {q: [1]}\ncontroller: {type: pd_gravity, kp: [1], kd: [1], model: " + std::string(FIVEBAR_SCENARIO_DIR) +
           "/robots/four-bar.yaml}\nsimulation: {t_end: 1}\n",
       "controller.model: the controller's model must have the robot's joints, closures and actuators"},
      {head + "  bodies:\n    - {name: bar, mass: 1, inertia: 0.1}\n" + pendulum +
           "target: {q: [1]}\ncontroller: {type: pd_gravity, kp: [1], kd: [1], model: missing.yaml}\nsimulation: {t_end: 1}\n",
       "controller.model: "},
  };
  for (const Case& c : cases) {
    const std::string path = write_temp("bad.yaml", c.text);
    ASSERT_TRUE(is_linkage_scenario(path));
    EXPECT_THAT([&] { parse_linkage_scenario_file(path); }, ::testing::ThrowsMessage<ScenarioError>(::testing::HasSubstr(c.message)))
        << c.text;
  }
}

// A stiff law on a linkage: PD with kd = 1000 N m s on the four-bar's crank
// puts a pole near kd / (the reduced inertia) into the loop, and dopri5's
// stability interval (about 3.3 / h) then holds its step near 1e-5 s
// whatever the tolerance: it spends a budget of 20000 steps by t = 0.2 s
// (measured 0.195 s). rosenbrock4, L-stable, finishes the 0.5 s move within
// it and agrees with the DAE plant (the run passes its checks). The
// scenario's `simulation.stepper` names the stepper; without it the ODE
// plant runs dopri5 for a PD law.
TEST(LinkageScenario, AStiffLawRunsOnRosenbrock4WhenTheScenarioNamesIt) {
  const std::string text = "name: stiff\nrobot: {kind: linkage, file: " + std::string(FIVEBAR_SCENARIO_DIR) +
                           "/robots/four-bar.yaml}\ntarget: {q_deg: [70]}\n"
                           "controller: {type: pd_gravity, kp: [100], kd: [1000]}\n";
  const std::string sim = "simulation: {t_end: 0.5, max_steps: 20000";
  const LinkageScenario named = parse_linkage_scenario_file(write_temp("stiff.yaml", text + sim + ", stepper: rosenbrock4}\n"));
  ASSERT_TRUE(named.options.ode_stepper.has_value());
  EXPECT_EQ(*named.options.ode_stepper, ode::DenseStepperKind::rosenbrock4);
  const LinkageScenario plain = parse_linkage_scenario_file(write_temp("stiff.yaml", text + sim + "}\n"));
  EXPECT_FALSE(plain.options.ode_stepper.has_value());
  EXPECT_EQ(ode_stepper_of(plain.options), ode::DenseStepperKind::dopri5);
  const auto no_rows = [](const std::string&, const Row&) {};
  const MechanismRunResult stiff = run_mechanism(named.mechanism, named.options, no_rows);
  EXPECT_EQ(stiff.ode_status, "complete") << stiff.ode_reason;
  EXPECT_EQ(stiff.verdict, "pass");
  const MechanismRunResult explicit_run = run_mechanism(plain.mechanism, plain.options, no_rows);
  EXPECT_EQ(explicit_run.ode_status, "step_limit") << explicit_run.ode_reason;
  EXPECT_LT(explicit_run.ode_t, 0.25);
}

}  // namespace
}  // namespace fivebar::validation
