#pragma once
/// `fivebar validate` and `fivebar simulate`: run a scenario, write its files.

#include <optional>
#include <string>

namespace fivebar::app {

struct ValidateArgs {
  std::string scenario;            ///< file; empty: the built-in paper Fig. 3 scenario
  std::string out;                 ///< output directory; empty: runs/<name>/
  bool force = false;              ///< overwrite existing outputs
  std::optional<std::string> formulation;  ///< overrides simulation.dae.formulation
  std::optional<std::string> stepper;      ///< overrides simulation.ode.stepper
  std::optional<double> rtol;              ///< overrides both rtols (atol = rtol / 100)
  std::string model;               ///< simulate only: "dae" or "ode"
  std::optional<double> timeout_s;  ///< wall-clock limit of the run [s]
};

/// Runs both plants, writes summary.json, dae.csv, ode.csv, prints the
/// verdict. Returns the exit code (docs/cli.md). Throws ScenarioError /
/// std::invalid_argument for bad input (exit 2 in main).
int run_validate(const ValidateArgs& args);

/// Runs one plant (args.model) and writes <model>.csv and summary.json.
int run_simulate(const ValidateArgs& args);

/// `fivebar report DIR`: writes DIR/report.html from the run's files.
/// Throws report::RunFilesError when DIR holds no run (exit 2 in main).
int run_report(const std::string& dir);

}  // namespace fivebar::app
