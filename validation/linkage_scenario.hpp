#pragma once
/// A scenario on a linkage (docs/mechanisms.md, "Scenarios on a linkage"):
/// the run `fivebar mechanism` makes from its flags, kept in a file that
/// `fivebar validate` runs.
///
///   name: four-bar-compensator
///   robot: {kind: linkage, file: robots/four-bar.yaml}   # relative to this file
///   initial: {q_deg: [60]}    # optional: the independent coordinates
///   target: {q_deg: [70]}     # one per actuated coordinate
///   controller: {type: output_feedback, L: 20}           # or pd, pd_gravity {kp, kd}; none
///   simulation: {t_end: 2, output_dt: 0.001, rtol: 1.0e-8, formulation: ggl, max_steps: 200000,
///                stepper: rosenbrock4}   # the ODE plant's; default: ode_stepper_of
///   requirements: {settle_within: 1.5, final_error: 1.0e-4, max_input: 50}
///
/// Angles in degrees (q_deg) are converted for revolute coordinates only;
/// prismatic ones are in metres either way, as in mechanism files. Every
/// error names the file, line, column and key path (ScenarioError).

#include <filesystem>
#include <optional>
#include <string>

#include "validation/mechanism_file.hpp"
#include "validation/mechanism_run.hpp"

namespace fivebar::validation {

struct LinkageScenario {
  std::string name;          ///< the scenario's name (runs/<name>/ by default)
  std::string source;        ///< the scenario file
  MechanismFile mechanism;   ///< the robot, assembled at the scenario's start
  /// controller.model, assembled at the scenario's start (its independent
  /// coordinates, by continuation from its own configuration); its
  /// mechanism is options.controller_model
  std::optional<MechanismFile> controller_model;
  MechanismRunOptions options;
};

/// True when the file is YAML whose `robot` is a mapping with `kind:
/// linkage`; false for anything else (a five-bar scenario, or a file the
/// five-bar's reader will refuse with its own message).
bool is_linkage_scenario(const std::string& path);

/// Reads and checks a linkage scenario, the mechanism file it names, its
/// start (assembled on the file's branch) and its options
/// (validate_mechanism_run). Throws ScenarioError (InfeasibleStartError for
/// a start that cannot be assembled).
LinkageScenario parse_linkage_scenario_file(const std::string& path);

/// The same for a document already read (a sweep's sample): `source`
/// names it in messages, `dir` resolves a relative robot.file.
LinkageScenario parse_linkage_scenario_node(const YAML::Node& root, const std::string& source, const std::filesystem::path& dir);

/// True when the document's `robot` is a mapping with `kind: linkage`.
bool is_linkage_scenario_node(const YAML::Node& root);

}  // namespace fivebar::validation
