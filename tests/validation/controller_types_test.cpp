#include "validation/controller_types.hpp"

#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "controller/baselines.hpp"
#include "validation/output.hpp"
#include "validation/runner.hpp"

namespace fivebar::validation {
namespace {

using ::testing::HasSubstr;

/// A user's type, registered by name: u = -k (q - qd) - c dq + g(q), its
/// gains read from the file's own keys.
void register_user_pd_once() {
  static const bool registered = [] {
    ControllerType t;
    t.name = "user_pd";
    t.keys = {"k", "c"};
    t.parse = [](const ControllerParams& p, ControllerSpec*) {
      if (!p.has("k")) p.fail("", "missing 'k'");
      p.positive("k");
      if (p.has("c")) p.nonnegative("c");
    };
    t.make = [](const Scenario& s) -> std::unique_ptr<controller::Controller> {
      controller::PdGravityGains g;
      g.kp = Vec2::Constant(s.controller.params.at("k").get<double>());
      g.kd = Vec2::Constant(s.controller.params.value("c", 2.0));
      return std::make_unique<controller::PdGravity>(s.robot, s.target, g);
    };
    register_controller_type(t);
    return true;
  }();
  (void)registered;
}

std::string with_controller(const std::string& controller) {
  return "name: t\ninitial: {q_deg: [90, 100]}\ntarget: {q_deg: [150, 160]}\ncontroller: " + controller +
         "\nsimulation: {t_end: 0.3}\n";
}

TEST(ControllerTypes, TheBuiltInsAreRegisteredInTheirOrder) {
  const std::vector<std::string> names = controller_type_names();
  ASSERT_GE(names.size(), 5U);
  EXPECT_EQ(std::vector<std::string>(names.begin(), names.begin() + 5),
            (std::vector<std::string>{"output_feedback", "pd_gravity", "pd_filtered", "constant", "none"}));
  EXPECT_EQ(premise_owner("assumption1"), find_controller_type("output_feedback"));
  EXPECT_EQ(premise_owner("v2_nonincreasing"), find_controller_type("output_feedback"));
  EXPECT_EQ(premise_owner("nonsense"), nullptr);
  EXPECT_EQ(find_controller_type("user"), nullptr);
}

TEST(ControllerTypes, AUsersTypeIsNamedByAFileAndRunsLikeABuiltIn) {
  register_user_pd_once();
  const Scenario s = parse_scenario_text(with_controller("{type: user_pd, k: 20, c: 2}"), "t.yaml");
  EXPECT_EQ(s.controller.type, "user_pd");
  EXPECT_EQ(s.controller.params, (nlohmann::json{{"k", 20.0}, {"c", 2.0}}));
  // the same law as the built-in pd_gravity with kp = 20, kd = 2: the same run, to the last bit
  Scenario builtin = parse_scenario_text(with_controller("{type: pd_gravity, kp: [20, 20], kd: [2, 2]}"), "t.yaml");
  RunOptions o;
  o.replay = false;
  const Result mine = run_scenario(s, o), ref = run_scenario(builtin, o);
  ASSERT_EQ(mine.dae.rows.size(), ref.dae.rows.size());
  EXPECT_EQ(mine.dae.rows.back().q, ref.dae.rows.back().q);
  EXPECT_EQ(mine.verdict, "pass");
  // summary.json echoes its own keys (no echo function given: the params)
  const nlohmann::json c = make_summary(mine)["scenario"]["controller"];
  EXPECT_EQ(c, (nlohmann::json{{"type", "user_pd"}, {"k", 20.0}, {"c", 2.0}}));
}

TEST(ControllerTypes, AUsersTypeChecksItsKeysWithTheParsersMessages) {
  register_user_pd_once();
  auto message = [](const std::string& controller) {
    try {
      parse_scenario_text(with_controller(controller), "t.yaml");
    } catch (const ScenarioError& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  EXPECT_THAT(message("{type: user_pd, k: -1}"), HasSubstr("t.yaml:4:32: controller.k: must be > 0, got -1"));
  EXPECT_THAT(message("{type: user_pd}"), HasSubstr("controller: missing 'k'"));
  EXPECT_THAT(message("{type: user_pd, k: 1, kp: [1, 1]}"),
              HasSubstr("unknown key 'kp': it belongs to controller type pd_gravity and pd_filtered, not user_pd"));
  EXPECT_THAT(message("{type: pd_gravity, k: 1}"), HasSubstr("unknown key 'k': it belongs to controller type user_pd, not pd_gravity"));
  EXPECT_THAT(message("{type: nope}"), HasSubstr("unknown controller type 'nope' (expected output_feedback, pd_gravity, pd_filtered, constant, none"));
  EXPECT_THAT(message("{type: user_pd, k: {a: 1}}"), HasSubstr("controller.k: expected a number, a string or a list of numbers"));
  // the compensator's premises are its own
  EXPECT_THAT(message("{type: user_pd, k: 1}\nrequirements: {premise: {assumption1: true}}"),
              HasSubstr("the premise checks belong to the paper's compensator (controller.type output_feedback)"));
}

TEST(ControllerTypes, RegistrationRefusesWhatCannotWork) {
  register_user_pd_once();
  auto refused = [](ControllerType t) {
    try {
      register_controller_type(std::move(t));
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("accepted");
  };
  auto type = [](std::string name, std::vector<std::string> keys = {}, bool with_make = true) {
    ControllerType t;
    t.name = std::move(name);
    t.keys = std::move(keys);
    if (with_make) t.make = [](const Scenario&) -> std::unique_ptr<controller::Controller> { return std::make_unique<controller::NoTorque>(); };
    return t;
  };
  EXPECT_THAT(refused(type("user_pd")), HasSubstr("'user_pd' is registered already"));
  EXPECT_THAT(refused(type("pd_gravity")), HasSubstr("registered already"));
  EXPECT_THAT(refused(type("user")), HasSubstr("'user' is reserved"));
  EXPECT_THAT(refused(type("")), HasSubstr("needs a name"));
  EXPECT_THAT(refused(type("no_make", {}, false)), HasSubstr("needs a make function"));
  EXPECT_THAT(refused(type("clash", {"period"})), HasSubstr("'period' is a common controller key"));
  EXPECT_EQ(find_controller_type("clash"), nullptr);
}

/// A user's controller that reports its parameters.
class Reporting final : public controller::Controller {
 public:
  std::string name() const override { return "reporting"; }
  std::vector<std::pair<std::string, double>> parameters() const override { return {{"gain", 3.0}, {"tau", 0.5}}; }
  Vec2 torque(double, std::span<const double>, const controller::Measurement&) const override { return Vec2::Zero(); }
  std::unique_ptr<controller::Controller> clone() const override { return std::make_unique<Reporting>(*this); }
};

TEST(ControllerTypes, AUsersControllerIsEchoedWithTheParametersItReports) {
  Scenario s = parse_scenario_text(with_controller("{type: none}"), "t.yaml");
  s.t_end = 0.01;
  RunOptions o;
  o.replay = false;
  const Result r = run_scenario(s, Reporting(), o);
  const nlohmann::json c = make_summary(r)["scenario"]["controller"];
  EXPECT_EQ(c, (nlohmann::json{{"type", "user"}, {"name", "reporting"}, {"parameters", {{"gain", 3.0}, {"tau", 0.5}}}}));
}

}  // namespace
}  // namespace fivebar::validation

namespace fivebar::validation {
namespace {

// A Scenario built in code with a start, a target and a duration only: the
// robot of Table I, the paper's compensator with its default gains, every
// limit derived from rtol 1e-8. It runs and passes.
TEST(ControllerTypes, ABareScenarioBuiltInCodeRunsAndPasses) {
  Scenario s;
  s.q0 = Vec2(1.6, 1.8);
  s.target = Vec2(2.4, 2.7);
  s.t_end = 0.5;
  const Result r = run_scenario(s);
  EXPECT_EQ(r.verdict, "pass") << ::testing::PrintToString(r.failed_checks.size());
  EXPECT_EQ(r.scenario.controller.type, "output_feedback");
  for (const Check& k : r.checks) EXPECT_GT(k.limit, 0.0) << k.name;  // no threshold left at 0
  EXPECT_EQ(make_summary(r)["scenario"]["checks"]["origin"]["max_constraint_drift"], "default: 10 x DAE rtol 1e-08");
}

}  // namespace
}  // namespace fivebar::validation
