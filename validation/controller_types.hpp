#pragma once
/// The controller types a scenario can name (docs/library.md, "Controller
/// types"). Each type is one entry: its own keys under `controller:`, how
/// they are read and checked, how the controller is built, what
/// summary.json echoes of it, and the checks only it defines (the paper's
/// compensator: the premises of its proof). The parser, make_controller,
/// the metrics, the verdict and summary.json ask the registry; none of them
/// switches on a type's name.
///
/// The built-in types (output_feedback, pd_gravity, pd_filtered, constant,
/// none) are there from the start; register_controller_type adds a user's,
/// which a scenario file can then name like any other.

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "controller/controller.hpp"
#include "validation/runner.hpp"
#include "validation/scenario.hpp"

namespace fivebar::validation {

/// One `controller:` section's own keys, as the parser hands them to a
/// type. Every accessor checks the value and throws ScenarioError naming
/// the file, line, column and `controller.<key>`.
class ControllerParams {
 public:
  virtual ~ControllerParams() = default;
  virtual bool has(const std::string& key) const = 0;
  virtual double number(const std::string& key) const = 0;
  virtual double positive(const std::string& key) const = 0;
  virtual double nonnegative(const std::string& key) const = 0;
  /// a list of two numbers
  virtual Vec2 pair(const std::string& key) const = 0;
  virtual std::string text(const std::string& key) const = 0;
  /// refuses the value of key (or the section, for an empty key) with `what`
  [[noreturn]] virtual void fail(const std::string& key, const std::string& what) const = 0;

 protected:
  ControllerParams() = default;
  ControllerParams(const ControllerParams&) = default;
  ControllerParams& operator=(const ControllerParams&) = default;
};

/// Metrics only one controller type defines, folded over the DAE plant's
/// rows as they come (the compensator's V2 of the proof).
class TypeMetrics {
 public:
  virtual ~TypeMetrics() = default;
  virtual void add_dae(const Row& r) = 0;
  /// writes them into m once the run has ended (m's other metrics final)
  virtual void finish(const PlantRun& dae, Metrics* m) const = 0;

 protected:
  TypeMetrics() = default;
};

/// A premise check a type defines (requirements.premise.<key>).
struct PremiseCheck {
  std::string key;     ///< "assumption1"
  std::string label;   ///< a few words for people
  /// the check judged on the run's metrics; empty when they lack it (no rows)
  std::function<std::optional<Check>(const Scenario&, const Metrics&)> judge;
};

struct ControllerType {
  /// the name a scenario's controller.type gives
  std::string name;
  /// its own keys under `controller:` (beside the common type,
  /// torque_limit, period, noise_std and seed)
  std::vector<std::string> keys;
  /// reads and checks its keys into spec (whose common keys are read
  /// already); may be empty. The keys are in spec.params either way.
  std::function<void(const ControllerParams&, ControllerSpec*)> parse;
  /// the controller, before saturation and sampling (make_controller adds them)
  std::function<std::unique_ptr<controller::Controller>(const Scenario&)> make;
  /// its parameters in summary.json's scenario.controller; empty: spec.params
  std::function<nlohmann::json(const ControllerSpec&)> echo;
  /// the premise checks it defines (most types: none) and who owns them in
  /// words, for the note when another controller runs ("the paper's compensator")
  std::vector<PremiseCheck> premises;
  std::string premise_owner;
  /// folds the metrics its premise checks read; may be empty
  std::function<std::unique_ptr<TypeMetrics>(const Scenario&)> metrics;
};

/// Adds a type. Throws std::invalid_argument when the name is empty, taken,
/// or "user" (a controller handed to run_scenario), when make is empty, or
/// when a key is one of the common keys.
void register_controller_type(ControllerType type);

/// The type of that name, or nullptr. The pointer stays valid.
const ControllerType* find_controller_type(const std::string& name);

/// Every registered name, built-ins first, in registration order.
std::vector<std::string> controller_type_names();

/// The registered type that defines requirements.premise.<key>, or nullptr.
const ControllerType* premise_owner(const std::string& key);

/// Every premise key of every registered type.
std::vector<std::string> premise_keys();

/// A check of value against limit (at_most: passes when value <= limit),
/// status set: the verdict's checks and a type's premise checks are built
/// by it.
Check make_check(std::string name, std::string kind, std::string label, double value, double limit, std::string unit,
                 bool at_most = true);

}  // namespace fivebar::validation
