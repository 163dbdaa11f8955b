#pragma once
/// `fivebar mechanism FILE`: a mechanism file (docs/mechanisms.md) read,
/// checked and described at its configuration; with --t-end, run on both
/// general plants side by side and judged.

#include <optional>
#include <string>
#include <vector>

#include "controller/output_feedback.hpp"
#include "validation/mechanism_run.hpp"

namespace fivebar::app {

struct MechanismArgs {
  std::string file;
  double t_end = 0.0;  ///< 0: describe only
  double dt = 1e-3;
  double rtol = 1e-8;
  long max_steps = 200000;
  std::optional<double> timeout_s;  ///< --timeout: wall-clock limit [s]
  std::string formulation = "ggl";  ///< the DAE plant's form
  std::string stepper;              ///< the ODE plant's: dopri5 or rosenbrock4 (empty: validation::ode_stepper_of's default)
  std::string plants = "both";      ///< both, dae or ode (one plant alone)
  std::vector<double> kp, kd, target_deg;
  bool gravity = false;  ///< PD plus the static load (fully actuated mechanisms)
  bool compensator = false;  ///< the paper's compensator instead of the PD (--target-deg its set point)
  controller::OutputFeedbackGains gains;  ///< the compensator's L, a, b, c1
  validation::MechanismRequirements requirements;  ///< --settle-within, --final-error, --max-input
  std::string out;
  bool force = false;
  bool as_json = false;
};

/// Exit codes as for validate (docs/cli.md).
int run_mechanism_command(const MechanismArgs& args);

/// `fivebar validate SCENARIO` for a scenario on a linkage
/// (validation/linkage_scenario.hpp): its run into out (empty: runs/<name>),
/// with --formulation, --stepper and --rtol applied; exit codes as for mechanism.
int run_linkage_scenario(const std::string& path, const std::string& out, bool force, const std::optional<std::string>& formulation,
                         const std::optional<std::string>& stepper, const std::optional<double>& rtol,
                         const std::optional<double>& timeout_s);

}  // namespace fivebar::app
