/// The `fivebar` command line. Subcommands live in their own files; this one
/// only parses arguments and maps failures to the exit codes of exit_codes.hpp.

#include <cmath>
#include <iostream>
#include <numbers>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "app/exit_codes.hpp"
#include "app/model_command.hpp"
#include "model/errors.hpp"
#include "model/parameters.hpp"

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

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fivebar: verification of controllers for the planar five-bar parallel robot"};
  app.require_subcommand(1);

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

  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << "fivebar: " << e.what() << " (see fivebar --help)\n";
    return fivebar::app::kExitBadInput;
  }

  try {
    if (model->parsed()) return run_model(q_deg, dq, as_json);
  } catch (const std::invalid_argument& e) {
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
