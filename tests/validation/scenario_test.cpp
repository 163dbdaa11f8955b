#include "validation/scenario.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <string>

#include <sys/stat.h>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "validation/input_file.hpp"

namespace fivebar::validation {
namespace {

using ::testing::HasSubstr;

const char* const kValid = R"(name: t
initial: {q_deg: [90, 100]}
target: {q_deg: [150, 160]}
controller: {type: output_feedback, L: 20}
)";

TEST(Scenario, ReadsAMinimalFileWithDefaults) {
  const Scenario s = parse_scenario_text(kValid, "t.yaml");
  EXPECT_EQ(s.name, "t");
  EXPECT_NEAR(s.q0(0), M_PI / 2, 1e-15);
  EXPECT_NEAR(s.target(1), 160.0 * M_PI / 180.0, 1e-15);
  EXPECT_EQ(s.controller.type, "output_feedback");
  EXPECT_DOUBLE_EQ(s.controller.gains.L, 20.0);
  EXPECT_DOUBLE_EQ(s.controller.gains.a, 2.0);
  EXPECT_DOUBLE_EQ(s.t_end, 1.0);
  EXPECT_FALSE(s.checks.max_constraint_drift);  // no limit given: the defaults follow the tolerances
  const Limits l = limits_in_force(s);
  EXPECT_DOUBLE_EQ(l.max_constraint_drift, 10.0 * s.dae.rtol);
  EXPECT_DOUBLE_EQ(l.max_velocity_drift, 200.0 * s.dae.rtol);
  EXPECT_DOUBLE_EQ(l.max_model_disagreement, 1e3 * s.dae.rtol);
  EXPECT_DOUBLE_EQ(l.max_energy_balance_dae, 1e4 * s.dae.rtol);
  EXPECT_DOUBLE_EQ(l.max_energy_balance_ode, 1e2 * s.ode.rtol);
}

TEST(Scenario, ControllerModelIsTheRobotTheControllerIsDesignedForNotThePlants) {
  // Two routes to the same controller: a robot A with controller.model B,
  // and the robot B itself. Their torques must be identical; robot A's own
  // controller must differ (link 2's mass enters PD + gravity's g(q)).
  const std::string head = "name: m\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [120, 110]}\n";
  const std::string heavy = "{links: {1: {mass: 0.5}}}";
  const Scenario with_model =
      parse_scenario_text(head + "controller: {type: pd_gravity, model: " + heavy + "}\n", "a.yaml");
  const Scenario model_as_robot = parse_scenario_text(head + "robot: " + heavy + "\ncontroller: {type: pd_gravity}\n", "b.yaml");
  const Scenario nominal = parse_scenario_text(head + "controller: {type: pd_gravity}\n", "c.yaml");
  ASSERT_TRUE(with_model.controller.model);
  EXPECT_DOUBLE_EQ(with_model.controller.model->links[1].mass, 0.5);
  EXPECT_DOUBLE_EQ(with_model.robot.links[1].mass, model::Parameters{}.links[1].mass);  // the plants' robot is untouched
  controller::Measurement y;
  y.q = with_model.q0;
  auto torque = [&](const Scenario& s) { return make_controller(s)->torque(0.0, {}, y); };
  EXPECT_EQ(torque(with_model), torque(model_as_robot));
  EXPECT_GT((torque(with_model) - torque(nominal)).norm(), 1e-3);
  EXPECT_THAT([&] { parse_scenario_text(head + "controller: {type: pd_gravity, model: {links: {1: {mass: -1}}}}\n", "d.yaml"); },
              ::testing::ThrowsMessage<ScenarioError>(HasSubstr("d.yaml:4:58: controller.model.links[1].mass: must be > 0")));
}

TEST(Scenario, AnInputDelayIsWholeSamplePeriodsOfASampledController) {
  const std::string head = "name: d\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [120, 110]}\n";
  const Scenario s = parse_scenario_text(head + "controller: {type: pd_gravity, period: 0.001, delay: 3}\n", "a.yaml");
  EXPECT_EQ(s.controller.delay, 3);
  const auto c = make_controller(s);
  ASSERT_NE(dynamic_cast<const controller::SampledController*>(c.get()), nullptr);
  EXPECT_EQ(dynamic_cast<const controller::SampledController*>(c.get())->options().delay, 3);
  EXPECT_THAT([&] { parse_scenario_text(head + "controller: {type: pd_gravity, delay: 1}\n", "b.yaml"); },
              ::testing::ThrowsMessage<ScenarioError>(HasSubstr("controller.delay: an input delay needs a sampled controller")));
  EXPECT_THAT([&] { parse_scenario_text(head + "controller: {type: pd_gravity, period: 0.001, delay: 1.5}\n", "c.yaml"); },
              ::testing::ThrowsMessage<ScenarioError>(HasSubstr("controller.delay: must be a whole number of sample periods")));
}

TEST(Scenario, TheControllerSectionIsOptional) {
  const Scenario s = parse_scenario_text("name: t\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [150, 160]}\n", "t.yaml");
  EXPECT_EQ(s.controller.type, "none");
}

TEST(Scenario, OneFieldOfOneLinkOverridesTableI) {
  // by index (0..3 = the paper's links 1..4), or in the list with the rest left out
  for (const char* robot : {"robot: {links: {2: {mass: 0.3}}}\n", "robot: {links: [{}, {}, {mass: 0.3}, {}]}\n"}) {
    const Scenario s = parse_scenario_text(std::string(kValid) + robot, "t.yaml");
    const model::Parameters table1;
    EXPECT_DOUBLE_EQ(s.robot.links[2].mass, 0.3) << robot;
    EXPECT_DOUBLE_EQ(s.robot.links[2].inertia, table1.links[2].inertia) << robot;
    for (std::size_t i : {0u, 1u, 3u}) EXPECT_DOUBLE_EQ(s.robot.links[i].mass, table1.links[i].mass) << robot << " link " << i;
  }
}

TEST(Scenario, DefaultLimitsFollowToleranceChangedAfterParsing) {
  // `--rtol` sets the tolerances after the file is read: the defaults move, given limits stay
  Scenario s = parse_scenario_text(std::string(kValid) + "checks: {max_energy_balance_ode: 3e-5}\n", "t.yaml");
  s.dae.rtol = 1e-3;
  s.ode.rtol = 1e-4;
  const Limits l = limits_in_force(s);
  EXPECT_DOUBLE_EQ(l.max_constraint_drift, 10.0 * 1e-3);
  EXPECT_DOUBLE_EQ(l.max_model_disagreement, 1e3 * 1e-3);  // the larger rtol
  // 1e4 x 1e-3 = 10 could never fail a measure bounded by 1: the cap holds
  EXPECT_DOUBLE_EQ(l.max_energy_balance_dae, kEnergyBalanceCap);
  EXPECT_DOUBLE_EQ(l.max_energy_balance_ode, 3e-5);
  // and summary.json says where each one comes from
  EXPECT_EQ(limit_origin(s, "max_constraint_drift"), "default: 10 x DAE rtol 0.001");
  EXPECT_EQ(limit_origin(s, "max_model_disagreement"), "default: 1000 x the larger rtol 0.001");
  EXPECT_EQ(limit_origin(s, "max_energy_balance_dae"), "default: 10000 x DAE rtol 0.001, capped at 0.1");
  EXPECT_EQ(limit_origin(s, "max_energy_balance_ode"), "scenario");
  EXPECT_THROW(limit_origin(s, "max_nonsense"), std::invalid_argument);
}

TEST(Scenario, ReadsEverySection) {
  const Scenario s = parse_scenario_text(R"(name: full
robot:
  links:
    - {mass: 0.2, length: 0.46, com: 0.3, inertia: 0.005}
    - {mass: 0.2, length: 0.46, com: 0.3, inertia: 0.005}
    - {mass: 0.25, length: 0.46, com: 0.24, inertia: 0.009}
    - {mass: 0.25, length: 0.46, com: 0.24, inertia: 0.009}
  base_distance: 0.43
  gravity: 9.8
initial: {q: [1.6, 1.75], dq: [0.1, 0]}
target: {q_deg: [150, 160]}
controller: {type: pd_filtered, kp: [10, 12], kd: [1, 2], filter_tau: 0.02, torque_limit: [4, 5], period: 0.002, noise_std: 1e-4, seed: 9}
simulation:
  t_end: 2
  output_dt: 0.01
  dae: {formulation: index1, rtol: 1e-6, atol: 1e-8, baumgarte_alpha: 5, baumgarte_beta: 5, newton_coefficient: 0.1}
  ode: {stepper: dopri5, jacobian: finite_difference, rtol: 1e-7, atol: 1e-9}
checks: {max_constraint_drift: 1e-5, settle_tolerance: 1e-2}
)", "full.yaml");
  EXPECT_DOUBLE_EQ(s.robot.links[2].mass, 0.25);
  EXPECT_DOUBLE_EQ(s.robot.base_distance, 0.43);
  EXPECT_DOUBLE_EQ(s.dq0(0), 0.1);
  EXPECT_DOUBLE_EQ(s.controller.pd.kp(1), 12.0);
  EXPECT_DOUBLE_EQ(*s.controller.period, 0.002);
  EXPECT_EQ(s.controller.seed, 9u);
  EXPECT_EQ(s.dae.formulation, dae::Formulation::index1);
  EXPECT_DOUBLE_EQ(s.dae.newton_coefficient_in_force(), 0.1);
  EXPECT_EQ(s.ode.stepper, ode::Stepper::dopri5);
  EXPECT_EQ(s.ode.jacobian, ode::Jacobian::finite_difference);
  EXPECT_DOUBLE_EQ(limits_in_force(s).max_constraint_drift, 1e-5);
  EXPECT_DOUBLE_EQ(limits_in_force(s).max_model_disagreement, 1e3 * 1e-6);  // default from the larger rtol
}

struct Rejection {
  std::string text;      ///< the whole file
  std::string expected;  ///< substring of the one-line message
};

void PrintTo(const Rejection& r, std::ostream* os) { *os << '"' << r.expected << '"'; }

class ScenarioRejects : public ::testing::TestWithParam<Rejection> {};

TEST_P(ScenarioRejects, WithFileLineKeyAndReason) {
  try {
    parse_scenario_text(GetParam().text, "bad.yaml");
    FAIL() << "accepted: " << GetParam().text;
  } catch (const ScenarioError& e) {
    const std::string what = e.what();
    EXPECT_THAT(what, HasSubstr("bad.yaml"));
    EXPECT_THAT(what, HasSubstr(GetParam().expected));
    EXPECT_EQ(what.find('\n'), std::string::npos) << "not one line: " << what;
  }
}

std::string with(const std::string& controller_line, const std::string& extra = "") {
  return "name: t\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [150, 160]}\n" + controller_line + "\n" + extra;
}

INSTANTIATE_TEST_SUITE_P(
    EveryClass, ScenarioRejects,
    ::testing::Values(
        Rejection{"", "the file is empty"},
        Rejection{"name: [unclosed", "not valid YAML"},
        Rejection{"just a string", "expected a mapping"},
        Rejection{with("controller: {type: output_feedback}", "simulaton: {t_end: 1}"), "did you mean 'simulation'"},
        Rejection{with("controller: {type: output_feedback, LL: 3}"), "bad.yaml:4:"},
        Rejection{with("controller: {type: pd_gravity, L: 20}"), "controller.L: unknown key 'L'"},
        Rejection{with("controller: {type: bang_bang}"), "unknown controller type 'bang_bang'"},
        Rejection{with("controller: {L: 20}"), "missing 'type'"},
        Rejection{with("controller: {type: output_feedback, L: abc}"), "controller.L: expected a number, got 'abc'"},
        Rejection{with("controller: {type: output_feedback, L: .nan}"), "must be a finite number"},
        Rejection{with("controller: {type: output_feedback, L: .inf}"), "must be a finite number"},
        Rejection{with("controller: {type: output_feedback, L: 0.5}"), "controller.L: must be > 1"},
        Rejection{with("controller: {type: output_feedback, a: -2}"), "controller.a: must be > 0"},
        Rejection{with("controller: {type: output_feedback, c1: 1, velocity_bound: 2}"), "not both"},
        Rejection{with("controller: {type: constant, torque: [1, 2, 3]}"), "controller.torque: expected a list of 2 numbers"},
        Rejection{with("controller: {type: none, torque_limit: [5, 0]}"), "limits must be > 0"},
        Rejection{with("controller: {type: none, noise_std: 0.1}"), "needs a sampled controller"},
        Rejection{with("controller: {type: output_feedback, observer_input: applied}"), "needs a 'torque_limit'"},
        Rejection{"name: t\ninitial: {q_deg: [90, 100], q: [1, 2]}\ntarget: {q_deg: [1, 2]}\ncontroller: {type: none}\n",
                  "give either 'q' or 'q_deg', not both"},
        Rejection{"name: t\ninitial: {dq: [0, 0]}\ntarget: {q_deg: [1, 2]}\ncontroller: {type: none}\n",
                  "missing 'q' (radians) or 'q_deg'"},
        Rejection{"name: t\ninitial: {q_deg: [180, 0]}\ntarget: {q_deg: [1, 2]}\ncontroller: {type: none}\n",
                  "initial: cannot assemble the five-bar"},
        Rejection{"name: t\nrobot: {singularity_threshold: 0.9}\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [1, 2]}\ncontroller: {type: none}\n",
                  "initial: five-bar at the parallel singularity"},
        Rejection{with("controller: {type: none}", "simulation: {t_end: 1000, output_dt: 1e-5}"),
                  "exceeds the limit of 1e+07 (raise simulation.output_dt or lower simulation.t_end)"},
        Rejection{with("controller: {type: none}", "simulation: {t_end: 1, output_dt: 2}"), "must not exceed simulation.t_end"},
        Rejection{with("controller: {type: none}", "simulation: {dae: {rtol: -1}}"), "simulation.dae.rtol: must be > 0"},
        Rejection{with("controller: {type: none}", "simulation: {dae: {formulation: index2}}"), "unknown DAE formulation 'index2'"},
        Rejection{with("controller: {type: none}", "simulation: {dae: {newton_coefficient: 0}}"), "simulation.dae.newton_coefficient: must be > 0"},
        Rejection{with("controller: {type: none}", "simulation: {dae: {newton_coefficient: 2}}"),
                  "bad.yaml:5:40: simulation.dae.newton_coefficient: must be <= 1"},
        Rejection{with("controller: {type: none}", "simulation: {ode: {stepper: rk45}}"), "unknown ODE stepper 'rk45'"},
        Rejection{with("controller: {type: none}", "simulation: {ode: {jacobian: exact}}"), "unknown ODE Jacobian 'exact'"},
        Rejection{with("controller: {type: none}", "robot: {links: [{mass: 1, length: 1, com: 0.5, inertia: 1}]}"),
                  "robot.links: expected a list of 4 links"},
        Rejection{with("controller: {type: none}", "robot: {links: [{mass: 1, length: 0.46, com: 0.9, inertia: 1}, {mass: 1, length: 0.46, com: 0.3, inertia: 1}, {mass: 1, length: 0.46, com: 0.3, inertia: 1}, {mass: 1, length: 0.46, com: 0.3, inertia: 1}]}"),
                  "links[0].com = 0.9: must be within [0, length]"},
        Rejection{with("controller: {type: none}", "checks: {max_model_disagreement: 0}"), "checks.max_model_disagreement: must be > 0"},
        Rejection{with("controller: {type: output_feedback, kp: [1, 2]}"),
                  "controller.kp: unknown key 'kp': it belongs to controller type pd_gravity and pd_filtered, not output_feedback"},
        Rejection{with("controller: {type: pd_gravity, L: 20}"), "controller.L: unknown key 'L': it belongs to controller type output_feedback, not pd_gravity"},
        Rejection{"name: t\ninitial: {q_deg: [90, 100], dq_deg: [1, 0]}\ntarget: {q_deg: [150, 160]}\ncontroller: {type: none}\n",
                  "initial.dq_deg: unknown key 'dq_deg': the initial velocities are given in rad/s as 'dq'"},
        Rejection{with("controller: {type: none}", "robot: {links: {4: {mass: 1}}}"), "robot.links.4: unknown key '4'"},
        Rejection{with("controller: {type: none}", "robot: {links: {2: {mass: -1}}}"), "robot.links[2].mass: must be > 0"},
        Rejection{with("controller: {type: none}", "checks: {max_energy_balance: 1e-4}"),
                  "checks.max_energy_balance: the energy balance is judged per plant now"},
        // found by the fuzz target: a flow mapping whose key is a sequence
        Rejection{"name: t\ninitial: {q_deg, [90, 100]}\ntarget: {q_deg: [1, 2]}\ncontroller: {type: none}\n",
                  "keys must be plain names"},
        Rejection{"name: a/b\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [1, 2]}\ncontroller: {type: none}\n",
                  "name: must be a non-empty file name"},
        // a repeated key would be read as its first occurrence, the second ignored
        Rejection{with("controller: {type: none}", "simulation: {t_end: 1}\nsimulation: {t_end: 200}"),
                  "bad.yaml:6:1: simulation: duplicate key (first given at line 5)"},
        Rejection{with("controller: {type: none}", "simulation:\n  t_end: 1\n  t_end: 2"), "simulation.t_end: duplicate key (first given at line 6)"},
        Rejection{with("controller: {type: none}\ncontroller: {type: output_feedback}"), "controller: duplicate key"},
        Rejection{with("controller: {type: none}", "---\nname: other"), "bad.yaml:5:1: (top level): a second YAML document"},
        // integers from doubles: range-checked before the cast
        Rejection{with("controller: {type: none}", "simulation: {dae: {max_steps: 1e300}}"),
                  "simulation.dae.max_steps: must be a whole number from 1 to 1e+12, got 1e300"},
        Rejection{with("controller: {type: none}", "simulation: {ode: {max_steps: 2.5}}"), "simulation.ode.max_steps: must be a whole number"},
        Rejection{with("controller: {type: none}", "simulation: {max_steps: 0}"), "simulation.max_steps: must be a whole number"},
        // strings reach file names and summary.json: UTF-8 without NUL
        Rejection{"name: \"a\\0b\"\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [1, 2]}\ncontroller: {type: none}\n",
                  "name: contains a NUL character (at byte 1)"},
        Rejection{"name: \"a\xff\"\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [1, 2]}\ncontroller: {type: none}\n",
                  "name: is not valid UTF-8 (byte 1)"},
        // the target: finite, within a turn, assemblable, off the singularity
        Rejection{"name: t\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [180, 0]}\ncontroller: {type: none}\n",
                  "target: cannot assemble the five-bar"},
        Rejection{"name: t\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [1e300, 0]}\ncontroller: {type: none}\n",
                  "target: angles must lie within +-360 deg"},
        Rejection{"name: t\ninitial: {q_deg: [-361, 100]}\ntarget: {q_deg: [1, 2]}\ncontroller: {type: none}\n",
                  "initial: angles must lie within +-360 deg"},
        // requirements: typed, ranged, and the premise only for the compensator
        Rejection{with("controller: {type: pd_gravity}", "requirements: {premise: {v2_nonincreasing: true}}"),
                  "requirements.premise: the premise checks belong to the paper's compensator"},
        Rejection{with("controller: {type: output_feedback}", "requirements: {premise: {assumption1: yes please}}"),
                  "requirements.premise.assumption1: expected true or false"},
        Rejection{with("controller: {type: none}", "requirements: {min_singularity_margin: 2}"), "must be <= 1"},
        Rejection{with("controller: {type: none}", "requirements: {settle_within: -1}"), "requirements.settle_within: must be > 0"},
        Rejection{with("controller: {type: none}", "requirements: {settle_witin: 1}"), "did you mean 'settle_within'"},
        Rejection{with("controller: {type: none}", "checks: {settle_tolerance: 1e-3}\nrequirements: {settle_tolerance: 1e-2}"),
                  "also given as checks.settle_tolerance"},
        // a period so short that the run would never end
        Rejection{with("controller: {type: none, period: 1e-300}"),
                  "controller.period: t_end / period = 1e+300 samples exceeds the limit of 1e+07"}));

TEST(Scenario, RefusesATargetAtTheSingularity) {
  // With q1 = 150 deg, lowering q2 stretches links 3 and 4 until they line
  // up (margin 0) and then cannot close (|E1 - E2| > a3 + a4, at 80 deg).
  // Bisection on the parser's verdict between an accepted and a refused q2
  // finds the boundary; just past it the refusal must name the singularity,
  // because the margin reaches the threshold before assembly fails.
  double lo = 100.0, hi = 80.0;
  const auto margin_ok = [](double q2) {
    const std::string text = "name: t\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [150, " + std::to_string(q2) +
                             "]}\ncontroller: {type: none}\n";
    try {
      parse_scenario_text(text, "t.yaml");
      return true;
    } catch (const ScenarioError& e) {
      EXPECT_THAT(e.what(), ::testing::AnyOf(HasSubstr("target: five-bar at the parallel singularity"),
                                             HasSubstr("target: cannot assemble")));
      return false;
    }
  };
  ASSERT_TRUE(margin_ok(lo));
  ASSERT_FALSE(margin_ok(hi));
  // 15 halvings: 6e-4 deg wide, wider than to_string's rounding (5e-7 deg)
  for (int i = 0; i < 15; ++i) (margin_ok(0.5 * (lo + hi)) ? lo : hi) = 0.5 * (lo + hi);
  const std::string text = "name: t\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [150, " + std::to_string(hi) +
                           "]}\ncontroller: {type: none}\n";
  EXPECT_THAT([&] { parse_scenario_text(text, "t.yaml"); },
              ::testing::ThrowsMessage<ScenarioError>(HasSubstr("target: five-bar at the parallel singularity")));
}

TEST(Scenario, FuzzRegressionsAreRefusedPromptly) {
  // inputs the fuzz target found (tests/fuzz/regressions/): each must be
  // refused with a ScenarioError; the first made yaml-cpp's LoadAll loop for ever
  const std::filesystem::path dir = std::filesystem::path(FIVEBAR_SCENARIO_DIR) / ".." / "tests" / "fuzz" / "regressions";
  int seen = 0;
  for (const auto& e : std::filesystem::directory_iterator(dir)) {
    ++seen;
    EXPECT_THROW(parse_scenario_file(e.path().string()), ScenarioError) << e.path();
  }
  EXPECT_GE(seen, 1);
}

TEST(Scenario, RefusesAnOversizedText) {
  const std::string text = std::string(kValid) + "#" + std::string(kMaxScenarioBytes, 'x') + "\n";
  EXPECT_THAT([&] { parse_scenario_text(text, "big.yaml"); },
              ::testing::ThrowsMessage<ScenarioError>(HasSubstr("big.yaml: 1048" )));
}

TEST(Scenario, RefusesDevicesFifosAndDirectoriesWithoutReading) {
  EXPECT_THAT([] { parse_scenario_file("/dev/zero"); }, ::testing::ThrowsMessage<ScenarioError>(HasSubstr("/dev/zero: the scenario file is a device")));
  EXPECT_THAT([] { parse_scenario_file("/tmp"); }, ::testing::ThrowsMessage<ScenarioError>(HasSubstr("is a directory")));
  const std::string fifo = ::testing::TempDir() + "/fivebar-scenario-fifo";
  std::remove(fifo.c_str());
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  // no writer: a blocking open would hang here
  EXPECT_THAT([&] { parse_scenario_file(fifo); }, ::testing::ThrowsMessage<ScenarioError>(HasSubstr("is a FIFO")));
  std::remove(fifo.c_str());
}

TEST(Scenario, RefusesAPathThatIsNotUtf8) {
  EXPECT_THAT([] { parse_scenario_file("/tmp/bad-\xff.yaml"); },
              ::testing::ThrowsMessage<ScenarioError>(HasSubstr("path is not valid UTF-8 (byte 9)")));
}

TEST(Utf8, AgreesWithTheUnicodeTableOfWellFormedSequences) {
  // Table 3-7 of the Unicode standard and the classic decoder stress cases:
  // each ill-formed sequence with the offset of its first bad lead byte
  EXPECT_EQ(first_invalid_utf8("plain ascii"), std::nullopt);
  EXPECT_EQ(first_invalid_utf8("\xc3\xa9t\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"), std::nullopt);  // été € 😀
  EXPECT_EQ(first_invalid_utf8("\xf4\x8f\xbf\xbf"), std::nullopt);                          // U+10FFFF, the last code point
  EXPECT_EQ(first_invalid_utf8("\xed\x9f\xbf"), std::nullopt);                               // U+D7FF, below the surrogates
  EXPECT_EQ(first_invalid_utf8("ab\xff"), 2u);                                               // never a UTF-8 byte
  EXPECT_EQ(first_invalid_utf8("\xc0\xaf"), 0u);                                             // overlong '/'
  EXPECT_EQ(first_invalid_utf8("\xe0\x80\xaf"), 0u);                                         // overlong, 3 bytes
  EXPECT_EQ(first_invalid_utf8("x\xed\xa0\x80"), 1u);                                        // U+D800, a surrogate
  EXPECT_EQ(first_invalid_utf8("\xf4\x90\x80\x80"), 0u);                                     // above U+10FFFF
  EXPECT_EQ(first_invalid_utf8("\xe2\x82"), 0u);                                             // cut short
  EXPECT_EQ(first_invalid_utf8("\xc3("), 0u);                                                // bad continuation
}

TEST(Scenario, ReadsRequirements) {
  const Scenario s = parse_scenario_text(std::string(kValid) + R"(requirements:
  settle_within: 1.0
  settle_tolerance: 2.0e-3
  final_error: 1.0e-3
  max_torque: 50
  max_velocity: 100
  min_singularity_margin: 0.05
  premise: {assumption1: true, v2_nonincreasing: true}
)", "req.yaml");
  const Requirements& q = s.requirements;
  EXPECT_DOUBLE_EQ(*q.settle_within, 1.0);
  EXPECT_DOUBLE_EQ(s.checks.settle_tolerance, 2e-3);
  EXPECT_DOUBLE_EQ(*q.final_error, 1e-3);
  EXPECT_DOUBLE_EQ(*q.max_torque, 50.0);
  EXPECT_DOUBLE_EQ(*q.max_velocity, 100.0);
  EXPECT_DOUBLE_EQ(*q.min_singularity_margin, 0.05);
  EXPECT_TRUE(q.premises.count("assumption1"));
  EXPECT_TRUE(q.premises.count("v2_nonincreasing"));
  EXPECT_FALSE(parse_scenario_text(kValid, "t.yaml").requirements.any());
}

TEST(Scenario, MissingFileIsAnError) {
  EXPECT_THAT([] { parse_scenario_file("/nonexistent/x.yaml"); },
              ::testing::ThrowsMessage<ScenarioError>(HasSubstr("cannot open the scenario file")));
}

TEST(Scenario, BuiltInIsThePaperFig3Run) {
  const Scenario s = builtin_paper_fig3();
  EXPECT_EQ(s.name, "paper-fig3");
  EXPECT_DOUBLE_EQ(s.controller.gains.L, 800.0);
  EXPECT_NEAR(s.q0(1), 100.0 * M_PI / 180.0, 1e-15);
}

}  // namespace
}  // namespace fivebar::validation
