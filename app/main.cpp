/// The `fivebar` command line. Subcommands live in their own files; this one
/// only parses arguments and maps failures to the exit codes of exit_codes.hpp.

#include <algorithm>
#include <cmath>
#include <csignal>
#include <iostream>
#include <numbers>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <sundials/sundials_config.h>

#include "app/exit_codes.hpp"
#include "app/gains_command.hpp"
#include "app/mechanism_command.hpp"
#include "validation/linkage_scenario.hpp"
#include "app/model_command.hpp"
#include "app/sweep_command.hpp"
#include "app/validate_command.hpp"
#include "controller/gain_design.hpp"
#include "model/errors.hpp"
#include "model/parameters.hpp"
#include "report/run_files.hpp"
#include "validation/output.hpp"
#include "validation/run_directory.hpp"
#include "validation/scenario.hpp"

namespace {

using fivebar::Vec2;

/// Two finite numbers from a comma-separated option, or std::invalid_argument
/// naming the option.
Vec2 pair_from(const std::vector<double>& values, const std::string& option) {
  if (values.size() != 2) {
    throw std::invalid_argument(option + " takes exactly two comma-separated numbers, got " +
                                std::to_string(values.size()));
  }
  for (double v : values) {
    if (!std::isfinite(v)) throw std::invalid_argument(option + " must be finite numbers");
  }
  return {values[0], values[1]};
}

int run_model(const std::vector<double>& q_deg, const std::vector<double>& dq, bool as_json) {
  fivebar::model::Parameters p;
  p.validate();
  const Vec2 q = pair_from(q_deg, "--q-deg") * (std::numbers::pi / 180.0);
  const nlohmann::json report = fivebar::app::calc_model_report(p, q, pair_from(dq, "--dq"));
  if (as_json) {
    std::cout << report.dump(2) << "\n";
  } else {
    fivebar::app::print_model_table(std::cout, report);
  }
  return fivebar::app::kExitOk;
}

struct GainsArgs {
  std::string scenario;  // empty: the flags below on the Table I robot
  fivebar::controller::OutputFeedbackGains gains;
  double velocity_bound = 0.0;  // 0: use c1
  bool as_json = false;
};

int run_gains(const GainsArgs& args) {
  fivebar::model::Parameters robot;
  fivebar::controller::OutputFeedbackGains gains = args.gains;
  std::optional<double> velocity_bound =
      args.velocity_bound > 0.0 ? std::optional<double>(args.velocity_bound) : std::nullopt;
  if (!args.scenario.empty()) {
    const fivebar::validation::Scenario s = fivebar::validation::parse_scenario_file(args.scenario);
    if (s.controller.type != "output_feedback") {
      throw std::invalid_argument(args.scenario + ": controller.type is " + s.controller.type +
                                  "; gain design applies to output_feedback only");
    }
    robot = s.robot;
    gains = s.controller.gains;
    velocity_bound = s.controller.velocity_bound;
  }
  const fivebar::controller::GainDesign d =
      fivebar::controller::design_gains(robot, gains, fivebar::controller::WorkspaceBox{}, velocity_bound);
  if (args.as_json) {
    std::cout << fivebar::app::gain_design_to_json(d).dump(2) << "\n";
  } else {
    fivebar::app::print_gain_table(std::cout, d);
  }
  return fivebar::app::kExitOk;
}

/// "fivebar 0.1.0 (SUNDIALS 6.4.1, Eigen 3.4.0)": the versions a result depends on.
std::string version_text() {
  std::ostringstream os;
  os << "fivebar " << FIVEBAR_VERSION << " (SUNDIALS " << SUNDIALS_VERSION << ", Eigen " << EIGEN_WORLD_VERSION << "."
     << EIGEN_MAJOR_VERSION << "." << EIGEN_MINOR_VERSION << ")";
  return os.str();
}

/// " (did you mean 'validate'?)" when a command is one or two edits away.
std::string closest_hint(const std::string& word, CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands({})) {
    const std::string& name = sub->get_name();
    // a prefix, or the same length with at most two letters changed
    if (name.rfind(word, 0) == 0 && word.size() >= 3) return " (did you mean '" + name + "'?)";
    if (name.size() == word.size()) {
      std::size_t diff = 0;
      for (std::size_t i = 0; i < name.size(); ++i) diff += name[i] != word[i] ? 1U : 0U;
      if (diff <= 2) return " (did you mean '" + name + "'?)";
    }
  }
  return "";
}

}  // namespace

int main(int argc, char** argv) {
  // a file-size limit (ulimit -f) makes write() fail with EFBIG, reported
  // as a write error, instead of killing the process
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"fivebar: verification of controllers for the planar five-bar parallel robot"};
  app.require_subcommand(1);
  app.set_version_flag("--version", version_text());
  app.footer(
      "Exit codes (docs/cli.md):\n"
      "  0  done; for validate and mechanism, the verdict is pass\n"
      "  1  validate: a check failed (simulation or controller verdict), also in a run that stopped early;\n"
      "     mechanism: a check or a requirement failed; sweep: a sample's simulation verdict failed\n"
      "  2  bad input, found before anything runs: options, scenario or mechanism file, --out\n"
      "  3  the run stopped early with no check failed (singularity, solver failure, divergence,\n"
      "     SIGINT/SIGTERM, --timeout, simulation.max_steps; for mechanism also Newton losing the\n"
      "     branch or the step budget), or its files could not be written;\n"
      "     sweep: interrupted (the samples on disk are kept; --resume continues)\n"
      "  130, 143  a second SIGINT or SIGTERM ended the program at once");

  std::vector<double> q_deg{90.0, 100.0};
  std::vector<double> dq{0.0, 0.0};
  bool as_json = false;
  CLI::App* model = app.add_subcommand(
      "model", "Print the model terms (q', P, phi, margin, D', g', rho, D, C dq, g) at one configuration");
  model->add_option("--q-deg", q_deg, "actuated angles q1,q2 [deg] (default: the paper's q^i)")
      ->delimiter(',')
      ->capture_default_str();
  model->add_option("--dq", dq, "actuated velocities dq1,dq2 [rad/s]")
      ->delimiter(',')
      ->capture_default_str();
  model->add_flag("--json", as_json, "print JSON instead of a table");

  GainsArgs gains_args;
  CLI::App* gains = app.add_subcommand("gains", "Gain design of the paper's compensator: A, P, ||P||, k_phi, c1, L*");
  gains->add_option("scenario", gains_args.scenario, "scenario file whose robot and controller gains to use")
      ->check(CLI::ExistingFile);
  gains->add_option("--L", gains_args.gains.L, "observer gain L (> 1)")->capture_default_str();
  gains->add_option("--a", gains_args.gains.a, "observer coefficient a (> 0)")->capture_default_str();
  gains->add_option("--b", gains_args.gains.b, "observer coefficient b (> 0)")->capture_default_str();
  auto* c1_opt = gains->add_option("--c1", gains_args.gains.c1, "c1 of the proof (> 0)")->capture_default_str();
  gains->add_option("--velocity-bound", gains_args.velocity_bound,
                    "k_v [rad/s]: derive c1 = 6 ||P|| k_v k_phi instead of giving it")
      ->excludes(c1_opt);
  gains->add_flag("--json", gains_args.as_json, "print JSON instead of a table");
  fivebar::app::MechanismGainsArgs mech_gains;
  CLI::Option* gains_mechanism =
      gains->add_option("--mechanism", mech_gains.file, "a mechanism file (fully actuated): k_phi estimated on it instead of the five-bar")
          ->check(CLI::ExistingFile);
  gains->add_option("--box-min", mech_gains.box_min, "with --mechanism: the box's lower corner per independent coordinate [deg, or m]")
      ->delimiter(',')->needs(gains_mechanism);
  gains->add_option("--box-max", mech_gains.box_max, "with --mechanism: its upper corner (default: 10 deg or 1 cm about the file's configuration)")
      ->delimiter(',')->needs(gains_mechanism);
  gains->add_option("--grid", mech_gains.grid, "with --mechanism: grid points per coordinate")->capture_default_str()->needs(gains_mechanism);
  gains->add_option("--directions", mech_gains.directions, "with --mechanism: velocity directions per point")
      ->capture_default_str()->needs(gains_mechanism);

  fivebar::app::ValidateArgs run_args;
  std::string formulation, stepper;
  double rtol = 0.0;
  // one per subcommand; any given counts, an empty value included (refused later)
  std::vector<CLI::Option*> rtol_options, formulation_options, stepper_options, timeout_options;
  double timeout_s = 0.0;
  CLI::App* validate = app.add_subcommand(
      "validate", "Run a scenario on both plants side by side and judge it (default: the paper's Fig. 3 run)");
  CLI::App* simulate = app.add_subcommand("simulate", "Run a scenario on one plant only");
  for (CLI::App* sub : {validate, simulate}) {
    sub->add_option("scenario", run_args.scenario, "scenario file (YAML, docs/scenarios.md)")->check(CLI::ExistingFile);
    sub->add_option("--out", run_args.out, "output directory (default: runs/<scenario name>/)");
    sub->add_flag("--force", run_args.force, "overwrite the outputs of an earlier run");
    formulation_options.push_back(sub->add_option("--formulation", formulation, "DAE formulation: ggl, index1 or index3"));
    stepper_options.push_back(sub->add_option("--stepper", stepper, "ODE stepper: rosenbrock4, dopri5 or auto"));
    rtol_options.push_back(sub->add_option("--rtol", rtol, "relative tolerance of both plants (atol = rtol / 100)"));
    timeout_options.push_back(sub->add_option("--timeout", timeout_s,
                                              "wall-clock limit [s]: the run stops cleanly there, files written (exit 3)"));
  }
  simulate->add_option("--model", run_args.model, "which plant: dae or ode")
      ->required()
      ->check(CLI::IsMember({"dae", "ode"}));

  std::string report_dir;
  CLI::App* report = app.add_subcommand("report", "Write report.html for a finished run from its files");
  report->add_option("dir", report_dir, "the run's directory (holds summary.json, dae.csv, ode.csv)")->required();

  fivebar::app::SweepArgs sweep_args;
  CLI::App* sweep = app.add_subcommand("sweep", "Run a sweep file: many samples of a scenario over grid and random axes (docs/sweeps.md)");
  sweep->add_option("file", sweep_args.file, "sweep file (YAML, docs/sweeps.md)")->check(CLI::ExistingFile);
  sweep->add_option("--out", sweep_args.out, "output directory (default: runs/<sweep name>/)");
  sweep->add_option("--jobs", sweep_args.jobs, "worker threads (default: one per core; under mpirun, per computing rank, default 1)")->check(CLI::Range(1u, 4096u));
  sweep->add_option("--shard", sweep_args.shard, "K/N: run only the samples i with i % N == K - 1 (merge the shards with `sweep merge`)");
  sweep->add_flag("--resume", sweep_args.resume, "continue the same sweep in --out: the samples on disk are kept and skipped");
  sweep->add_flag("--force", sweep_args.force, "replace a sweep in --out");
  std::string extract_file, extract_out;
  std::size_t extract_sample = 0;
  CLI::App* extract = sweep->add_subcommand("extract", "Write one sample of a sweep as a standalone scenario file");
  extract->add_option("file", extract_file, "sweep file")->required()->check(CLI::ExistingFile);
  extract->add_option("--sample", extract_sample, "the sample's index (samples.csv column index)")->required();
  extract->add_option("--out", extract_out, "scenario file to write (default: standard output)");
  std::vector<std::string> merge_dirs;
  std::string merge_out;
  bool merge_force = false;
  CLI::App* merge = sweep->add_subcommand("merge", "Combine the shard directories of one sweep into one");
  merge->add_option("dirs", merge_dirs, "the shards' output directories")->required();
  merge->add_option("--out", merge_out, "output directory")->required();
  merge->add_flag("--force", merge_force, "replace a sweep in --out");

  fivebar::app::MechanismArgs mech_args;
  CLI::App* mechanism = app.add_subcommand(
      "mechanism", "Read a mechanism file (a general planar linkage, docs/mechanisms.md); with --t-end, run it on both general plants and judge it");
  mechanism->add_option("file", mech_args.file, "mechanism file (YAML, docs/mechanisms.md)")->required()->check(CLI::ExistingFile);
  mechanism->add_option("--t-end", mech_args.t_end, "simulated time [s]: run from rest at the file's configuration");
  mechanism->add_option("--dt", mech_args.dt, "output interval [s]")->capture_default_str();
  mechanism->add_option("--rtol", mech_args.rtol, "relative tolerance of both plants (atol = rtol / 100)")->capture_default_str();
  mechanism->add_option("--max-steps", mech_args.max_steps, "each plant's budget of accepted steps (the run stops past it)")->capture_default_str();
  mechanism->add_option("--timeout", mech_args.timeout_s, "wall-clock limit [s]: the run stops cleanly there, files written (exit 3)");
  mechanism->add_option("--formulation", mech_args.formulation, "the DAE plant's form: ggl, index1 or index3")->capture_default_str();
  mechanism->add_option("--stepper", mech_args.stepper,
                        "the ODE plant's stepper: dopri5 or rosenbrock4 (default: rosenbrock4 with --compensator, else dopri5)");
  mechanism->add_option("--plants", mech_args.plants, "the plants to run: both, dae or ode (one alone: the other's checks not checked)")
      ->capture_default_str();
  mechanism->add_option("--kp", mech_args.kp, "PD on the actuated joints: stiffness per actuator [N m/rad or N/m]")->delimiter(',');
  mechanism->add_option("--kd", mech_args.kd, "PD damping per actuator [N m s/rad or N s/m]")->delimiter(',');
  mechanism->add_option("--target-deg", mech_args.target_deg, "PD target, or the compensator's set point, per actuator [deg, or m for a prismatic joint]")->delimiter(',');
  mechanism->add_flag("--gravity", mech_args.gravity,
                      "add to the PD law the static load at q (gravity, springs, constant torques): the target becomes an equilibrium; "
                      "fully actuated mechanisms only");
  CLI::Option* compensator = mechanism->add_flag(
      "--compensator", mech_args.compensator,
      "the paper's output-feedback compensator instead of the PD (fully actuated mechanisms; --target-deg is its set point)");
  mechanism->add_option("--L", mech_args.gains.L, "the compensator's observer gain L (> 1)")->capture_default_str()->needs(compensator);
  mechanism->add_option("--a", mech_args.gains.a, "the compensator's observer coefficient a (> 0)")->capture_default_str()->needs(compensator);
  mechanism->add_option("--b", mech_args.gains.b, "the compensator's observer coefficient b (> 0)")->capture_default_str()->needs(compensator);
  mechanism->add_option("--c1", mech_args.gains.c1, "the compensator's c1 (> 0)")->capture_default_str()->needs(compensator);
  double settle_within = 0.0, final_error = 0.0, max_input = 0.0;
  CLI::Option* settle_within_opt = mechanism->add_option(
      "--settle-within", settle_within, "requirement: the DAE plant settled (within 1e-3 of the target for good) by this time [s]");
  CLI::Option* final_error_opt =
      mechanism->add_option("--final-error", final_error, "requirement: the DAE plant's final error at most this [rad or m]");
  CLI::Option* max_input_opt = mechanism->add_option("--max-input", max_input, "requirement: the DAE plant's peak |u| at most this [N m or N]");
  mechanism->add_option("--out", mech_args.out, "output directory of a run (dae.csv, ode.csv, summary.json)");
  mechanism->add_flag("--force", mech_args.force, "overwrite the outputs of an earlier run");
  mechanism->add_flag("--json", mech_args.as_json, "print JSON instead of a table");

  // a first word that is no command: say so, not "a subcommand is required"
  if (argc > 1 && argv[1][0] != '-') {
    const std::string word = argv[1];
    std::string names;
    bool known = false;
    for (const CLI::App* sub : app.get_subcommands({})) {
      known = known || sub->get_name() == word;
      names += (names.empty() ? "" : ", ") + sub->get_name();
    }
    if (!known) {
      std::cerr << "fivebar: unknown command '" << word << "'" << closest_hint(word, app) << "; the commands are " << names
                << " (see fivebar --help)\n";
      return fivebar::app::kExitBadInput;
    }
  }
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "fivebar: " << e.what() << " (see fivebar --help)\n";
    return fivebar::app::kExitBadInput;
  }

  try {
    if (model->parsed()) return run_model(q_deg, dq, as_json);
    if (gains->parsed() && !mech_gains.file.empty()) {
      if (!gains_args.scenario.empty()) throw std::invalid_argument("gains: give a scenario or --mechanism, not both");
      mech_gains.gains = gains_args.gains;
      mech_gains.velocity_bound = gains_args.velocity_bound;
      mech_gains.as_json = gains_args.as_json;
      return fivebar::app::run_mechanism_gains(mech_gains, std::cout);
    }
    if (gains->parsed() && !gains_args.scenario.empty() && fivebar::validation::is_linkage_scenario(gains_args.scenario)) {
      return fivebar::app::run_linkage_scenario_gains(gains_args.scenario, gains_args.as_json, std::cout);
    }
    if (gains->parsed()) return run_gains(gains_args);
    if (mechanism->parsed()) {
      if (settle_within_opt->count() > 0) mech_args.requirements.settle_within = settle_within;
      if (final_error_opt->count() > 0) mech_args.requirements.final_error = final_error;
      if (max_input_opt->count() > 0) mech_args.requirements.max_input = max_input;
      return fivebar::app::run_mechanism_command(mech_args);
    }
    auto given = [](const std::vector<CLI::Option*>& options) {
      return std::any_of(options.begin(), options.end(), [](const CLI::Option* o) { return o->count() > 0; });
    };
    if (given(formulation_options)) run_args.formulation = formulation;
    if (given(stepper_options)) run_args.stepper = stepper;
    if (given(rtol_options)) run_args.rtol = rtol;
    if (given(timeout_options)) {
      if (!(timeout_s > 0.0 && std::isfinite(timeout_s))) throw std::invalid_argument("--timeout must be a positive number of seconds");
      run_args.timeout_s = timeout_s;
    }
    if (validate->parsed()) return fivebar::app::run_validate(run_args);
    if (simulate->parsed()) return fivebar::app::run_simulate(run_args);
    if (report->parsed()) return fivebar::app::run_report(report_dir);
    if (extract->parsed()) return fivebar::app::run_sweep_extract(extract_file, extract_sample, extract_out);
    if (merge->parsed()) return fivebar::app::run_sweep_merge(merge_dirs, merge_out, merge_force);
    if (sweep->parsed()) {
      if (sweep_args.file.empty()) throw std::invalid_argument("sweep: give a sweep file (or extract / merge; see fivebar sweep --help)");
      return fivebar::app::run_sweep(sweep_args);
    }
  } catch (const fivebar::validation::WriteError& e) {
    // staged files removed, an earlier run in the directory untouched
    std::cerr << "fivebar: " << e.what() << "\n";
    return fivebar::app::kExitAborted;
  } catch (const fivebar::report::RunFilesError& e) {
    std::cerr << "fivebar: " << e.what() << "\n";
    return fivebar::app::kExitBadInput;
  } catch (const std::invalid_argument& e) {  // includes ScenarioError and OutputExistsError
    std::cerr << "fivebar: " << e.what() << "\n";
    return fivebar::app::kExitBadInput;
  } catch (const fivebar::model::AssemblyError& e) {
    std::cerr << "fivebar: " << e.what() << "\n";
    return fivebar::app::kExitBadInput;
  } catch (const fivebar::model::SingularityError& e) {
    std::cerr << "fivebar: " << e.what() << "\n";
    return fivebar::app::kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "fivebar: internal error: " << e.what() << "\n";
    return fivebar::app::kExitAborted;
  }
  return fivebar::app::kExitBadInput;
}
