#pragma once
/// A validation scenario: the robot, the start and the set point, the
/// controller, the simulation settings of both plants and the checks.
/// Read from YAML by parse_scenario_file (schema: docs/scenarios.md).

#include <cstddef>
#include <memory>
#include <numbers>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>

#include <nlohmann/json.hpp>

#include "controller/baselines.hpp"
#include "controller/controller.hpp"
#include "controller/output_feedback.hpp"
#include "controller/sampled.hpp"
#include "dae/options.hpp"
#include "model/parameters.hpp"
#include "model/types.hpp"
#include "ode/options.hpp"

namespace YAML {
class Node;
}  // namespace YAML

namespace fivebar::validation {

/// Most output rows a run may write (per plant); more is refused at parse time.
inline constexpr double kMaxOutputRows = 1e7;
/// Most controller samples (t_end / period) a run may take.
inline constexpr double kMaxSamples = 1e7;
/// Largest step count a scenario may give (simulation.max_steps and the
/// plants' per-interval max_steps).
inline constexpr double kMaxStepCount = 1e12;
/// Default whole-run step budget of each plant (simulation.max_steps).
inline constexpr long kDefaultRunSteps = 10'000'000;
/// Largest |angle| of a start or target [rad]: one turn either way.
inline constexpr double kMaxAngle = 2.0 * std::numbers::pi;
/// Largest scenario file read [bytes].
inline constexpr std::size_t kMaxScenarioBytes = 1 << 20;

/// A scenario that cannot be used. what() is one line:
/// "<file>:<line>:<column>: <key path>: <what is wrong>" (line and column
/// where the YAML has them).
class ScenarioError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// A start or target that cannot be assembled or lies at the singularity
/// (the message as for ScenarioError). A sweep counts such a sample apart
/// (infeasible_start) instead of refusing the sweep.
class InfeasibleStartError : public ScenarioError {
 public:
  using ScenarioError::ScenarioError;
};

/// The keys of `controller:` every type has (validation/controller_types.hpp
/// lists each type's own).
inline const std::set<std::string> kCommonControllerKeys = {"type", "torque_limit", "period", "noise_std", "seed", "delay", "model"};

/// The controller section. The typed fields are those of the built-in
/// types; every type's own keys are also in `params` as the file gave them.
struct ControllerSpec {
  /// a registered type (output_feedback, pd_gravity, pd_filtered, constant,
  /// none, or a user's: validation/controller_types.hpp), or "user" for a
  /// controller handed to run_scenario
  std::string type = "output_feedback";
  /// output_feedback: L, a, b, c1
  controller::OutputFeedbackGains gains;
  /// output_feedback: k_v [rad/s], when given c1 = 6 ||P|| k_v k_phi (Remark 1)
  std::optional<double> velocity_bound;
  /// output_feedback: the observer's v under saturation
  controller::ObserverInput observer_input = controller::ObserverInput::commanded;
  /// output_feedback: first_line (default) or printed_second_line (the erratum)
  controller::ControlLaw law = controller::ControlLaw::first_line;
  /// pd_gravity, pd_filtered: Kp, Kd per joint
  controller::PdGravityGains pd;
  /// pd_filtered: filter time constant [s]
  double filter_tau = 0.01;
  /// constant: torque [N m]
  Vec2 torque = Vec2::Zero();
  /// any: |u_i| <= torque_limit_i [N m]
  std::optional<Vec2> torque_limit;
  /// any: sampled-data period, zero-order hold [s]
  std::optional<double> period;
  /// sampled: measurement noise standard deviation [rad] and seed
  double noise_std = 0.0;
  unsigned seed = 1;
  /// sampled: input delay in whole sample periods
  int delay = 0;
  /// any: the robot the controller is designed for (`controller.model`,
  /// the robot schema); empty: the scenario's robot. The plants always run
  /// the scenario's robot, so a model error is the difference.
  std::optional<model::Parameters> model;
  /// type "user" (run_scenario with a user's controller): its name()
  std::string name;
  /// the type's own keys as numbers, lists of numbers or strings
  nlohmann::json params = nlohmann::json::object();
};

/// Thresholds of the simulation verdict as the scenario gives them: an
/// empty one takes its default from the solver options in force when the
/// run starts (limits_in_force; the derivation is in docs/validation.md).
struct Checks {
  /// max |phi| of the DAE run [m]
  std::optional<double> max_constraint_drift;
  /// max |Phi_q dq'| of the DAE run [m/s]
  std::optional<double> max_velocity_drift;
  /// max |q'_DAE - q'_ODE| [rad]
  std::optional<double> max_model_disagreement;
  /// the largest energy-balance residual of one output interval, relative
  /// to the interval's scale (Metrics::energy_balance_dae), per plant
  std::optional<double> max_energy_balance_dae;
  std::optional<double> max_energy_balance_ode;
  /// |q - qd| below which a joint counts as settled [rad]; default 1e-3
  double settle_tolerance = 1e-3;
};

/// The thresholds a run is judged against: the scenario's, or the defaults
/// derived from its solver options.
struct Limits {
  double max_constraint_drift = 0.0;
  double max_velocity_drift = 0.0;
  double max_model_disagreement = 0.0;
  double max_energy_balance_dae = 0.0;
  double max_energy_balance_ode = 0.0;
};

/// What the controller must achieve (the `requirements:` block, all
/// optional): the controller verdict (docs/validation.md).
struct Requirements {
  /// settled (every actuated joint within checks.settle_tolerance of the
  /// target for good) no later than this [s]
  std::optional<double> settle_within;
  /// max_i |q_i(t_end) - qd_i| over the actuated joints at the end [rad]
  std::optional<double> final_error;
  /// max |u_i| over the run [N m]
  std::optional<double> max_torque;
  /// max ||(dq1, dq2)|| over the run, solver steps included [rad/s]
  std::optional<double> max_velocity;
  /// the smallest singularity margin the run may reach
  std::optional<double> min_singularity_margin;
  /// premise checks of the controller type, by key (requirements.premise;
  /// the paper's compensator: assumption1, peak velocity <= k_v, and
  /// v2_nonincreasing, V2 never increasing between output rows)
  std::set<std::string> premises;

  bool any() const {
    return settle_within || final_error || max_torque || max_velocity || min_singularity_margin || !premises.empty();
  }
};

/// Relative increase of V2 between two rows that still counts as not
/// increasing: V2 is evaluated from integrated states, whose round-off is
/// ~1e-14 relative; 1e-6 leaves room for integration error at rtol 1e-8.
inline constexpr double kV2Tolerance = 1e-6;

/// Limit of the DAE's start residual: an LU solve of the 6 x 6 KKT system
/// leaves round-off, eps times its condition (measured 0.9e-16 to 3.2e-16 on
/// the shipped scenarios); the condition grows near the singularity band,
/// so the limit is set by round-off's reach there, not 30x the shipped
/// values. A wrong residual row is off by order 0.1.
inline constexpr double kStartResidualLimit = 1e-10;

struct Scenario {
  std::string name = "scenario";
  /// the file it came from, or "built-in"
  std::string source = "built-in";
  model::Parameters robot;
  /// q(0), dq(0) [rad, rad/s]
  Vec2 q0 = Vec2::Zero();
  Vec2 dq0 = Vec2::Zero();
  /// set point qd [rad]
  Vec2 target = Vec2::Zero();
  ControllerSpec controller;
  double t_end = 1.0;
  double output_dt = 1e-3;
  /// accepted steps each plant may take over the whole run (a clean stop
  /// with status step_limit beyond); the plants' own max_steps bound one
  /// output interval
  long max_steps = kDefaultRunSteps;
  dae::DaeOptions dae;
  /// as ode::OdeOptions, except that a scenario's stepper is `auto` unless
  /// it names one: a scenario run can linearise at the start and at the set
  /// point, a plant alone only at its start (docs/ode.md, "Which stepper")
  ode::OdeOptions ode = [] {
    ode::OdeOptions o;
    o.stepper = ode::Stepper::automatic;
    return o;
  }();
  Checks checks;
  Requirements requirements;
};

/// Reads and validates a scenario file. Throws ScenarioError.
Scenario parse_scenario_file(const std::string& path);
/// The same from text; `source` names it in messages.
Scenario parse_scenario_text(const std::string& text, const std::string& source);
/// The same from a document already read (a sweep's sample, built as a
/// node from its base: no text round trip). Messages carry the node's marks.
Scenario parse_scenario_node(const YAML::Node& root, const std::string& source);

/// The limits of s's checks: each given one, else its default for the DAE
/// formulation, the ODE stepper and the tolerances in s (so a tolerance
/// changed after parsing moves the defaults with it).
Limits limits_in_force(const Scenario& s);

/// Where a limit of limits_in_force comes from, for summary.json:
/// "scenario", or "default: 10 x DAE rtol 1e-08" (with ", capped at 0.1"
/// where the cap applies). name: a Checks field ("max_constraint_drift").
std::string limit_origin(const Scenario& s, const std::string& name);

/// Largest default of an energy-balance limit: the per-interval measure is
/// at most 1 (|dE - dW| <= |dE| + |dW|, both in its scale), so a default of
/// 1e4 x rtol at a loose rtol would judge nothing.
inline constexpr double kEnergyBalanceCap = 0.1;

/// The paper's Fig. 3 run (q^i -> q^f, L = 800), the default of `fivebar validate`.
Scenario builtin_paper_fig3();

/// s as its controller sees it: the robot replaced by controller.model when
/// the scenario gives one (the controller's makers and premises read it).
Scenario controller_scenario(const Scenario& s);

/// The scenario's controller, ready for a plant (saturated and, if sampled,
/// wrapped in a SampledController). Throws std::invalid_argument.
std::unique_ptr<controller::Controller> make_controller(const Scenario& s);

}  // namespace fivebar::validation
