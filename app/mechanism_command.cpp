#include "app/mechanism_command.hpp"

#include <filesystem>
#include <iomanip>
#include <iostream>
#include <optional>
#include <numbers>
#include <stdexcept>
#include <string>
#include <utility>

#include <nlohmann/json.hpp>

#include "app/stop_signals.hpp"

#include "app/exit_codes.hpp"
#include "report/mechanism_report.hpp"
#include "validation/linkage_scenario.hpp"
#include "validation/mechanism_file.hpp"
#include "validation/mechanism_output.hpp"

namespace fivebar::app {
namespace {

using nlohmann::json;
using validation::MechanismFile;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

int write_and_print(const MechanismFile& f, validation::MechanismRunOptions o, const std::string& dir, bool force, bool as_json);

void print_description(const json& j) {
  std::cout << "mechanism " << j["file"].get<std::string>() << ": " << j["nq"] << " coordinates, " << j["nc"]
            << " closure equations, " << j["nu"] << " actuators, " << j["bodies"] << " bodies\n";
  std::cout << "  assembled in " << j["assembly"]["newton_iterations"] << " Newton iterations, max |phi| = "
            << j["assembly"]["max_abs_phi"].get<double>() << "\n";
  std::cout << "  singularity measure " << j["singularity_measure"].get<double>() << ", potential energy "
            << j["potential_energy"].get<double>() << " J\n";
  for (const json& c : j["coordinates"]) {
    const bool deg = c["unit"] == "rad";
    std::cout << "  " << std::left << std::setw(12) << c["name"].get<std::string>() << std::setw(11)
              << c["joint"].get<std::string>() << std::setw(10) << c["role"].get<std::string>() << std::right << std::setw(14)
              << (deg ? c["value"].get<double>() * kRadToDeg : c["value"].get<double>()) << (deg ? " deg" : " m") << "\n";
  }
}

/// --stepper for a linkage's ODE plant: dopri5 or rosenbrock4 (it has no
/// automatic choice: the five-bar's rule reads the closed form's poles).
ode::DenseStepperKind parse_stepper_option(const std::string& name) {
  if (name == "auto") {
    throw std::invalid_argument("--stepper auto is for the five-bar's scenarios: a linkage's ODE plant takes dopri5 or rosenbrock4");
  }
  try {
    return ode::parse_dense_stepper(name);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--stepper: ") + e.what());
  }
}

}  // namespace

int run_mechanism_command(const MechanismArgs& args) {
  const MechanismFile f = validation::parse_mechanism_file(args.file);
  if (args.t_end <= 0.0) {
    if (!args.out.empty()) throw std::invalid_argument("--out needs --t-end (a run to write)");
    const json summary = validation::describe_mechanism(f);
    if (args.as_json) std::cout << summary.dump(2) << "\n";
    else print_description(summary);
    return kExitOk;
  }
  validation::MechanismRunOptions o;
  o.t_end = args.t_end;
  o.output_dt = args.dt;
  o.rtol = args.rtol;
  o.max_steps = args.max_steps;
  o.timeout_s = args.timeout_s;
  o.formulation = dae::parse_formulation(args.formulation);
  if (!args.stepper.empty()) o.ode_stepper = parse_stepper_option(args.stepper);
  const std::optional<validation::Plants> plants = validation::parse_plants(args.plants);
  if (!plants) throw std::invalid_argument("--plants must be both, dae or ode, got '" + args.plants + "'");
  o.plants = *plants;
  // targets in degrees for revolute joints, metres for prismatic ones
  std::vector<double> target = args.target_deg;
  for (std::size_t k = 0; k < target.size() && k < f.mechanism->independent().size(); ++k) {
    if (validation::is_revolute(f, f.mechanism->independent()[k])) target[k] /= kRadToDeg;
  }
  if (args.compensator) {
    if (!args.kp.empty() || !args.kd.empty() || args.gravity) {
      throw std::invalid_argument("--compensator is a law of its own: not with --kp, --kd or --gravity");
    }
    if (args.target_deg.empty()) throw std::invalid_argument("--compensator needs its set point: --target-deg, one per actuated joint");
    o.compensator = validation::MechanismCompensatorSpec{target, args.gains};
  } else if (!args.kp.empty() || !args.kd.empty() || !args.target_deg.empty()) {
    o.pd = validation::MechanismPd{args.kp, args.kd, target, args.gravity};
  }
  o.requirements = args.requirements;
  if (args.gravity && !o.pd) throw std::invalid_argument("--gravity needs the PD law it adds to: --kp, --kd and --target-deg");
  validation::validate_mechanism_run(f, o);
  if (args.out.empty()) throw std::invalid_argument("--t-end needs --out DIR (where dae.csv, ode.csv and summary.json go)");
  return write_and_print(f, o, args.out, args.force, args.as_json);
}

int run_linkage_scenario(const std::string& path, const std::string& out, bool force, const std::optional<std::string>& formulation,
                         const std::optional<std::string>& stepper, const std::optional<double>& rtol,
                         const std::optional<double>& timeout_s) {
  validation::LinkageScenario s = validation::parse_linkage_scenario_file(path);
  if (formulation) s.options.formulation = dae::parse_formulation(*formulation);
  if (stepper) s.options.ode_stepper = parse_stepper_option(*stepper);
  if (rtol) s.options.rtol = *rtol;
  if (timeout_s) s.options.timeout_s = timeout_s;
  return write_and_print(s.mechanism, s.options, out.empty() ? "runs/" + s.name : out, force, false);
}

namespace {

int write_and_print(const MechanismFile& f, validation::MechanismRunOptions o, const std::string& dir, bool force, bool as_json) {
  // the first SIGINT or SIGTERM stops both plants at their next step; the
  // rows so far are written (exit 3), the report left to `fivebar report`
  const StopSignals signals;
  o.interrupt = &g_interrupted;
  const validation::MechanismOutputs outputs =
      validation::write_mechanism_run(f, o, dir, force, [](const std::filesystem::path& staging) {
        if (g_interrupted) {
          std::cerr << "fivebar: interrupted: the files hold the run so far; report.html skipped (`fivebar report DIR` makes it)\n";
          return;
        }
        report::write_mechanism_report(staging);
        if (g_interrupted) std::filesystem::remove(staging / "report.html");  // a page the signal cut short is not kept
      });
  const validation::MechanismRunResult& r = outputs.result;
  const json& summary = outputs.summary;
  if (as_json) {
    std::cout << summary.dump(2) << "\n";
  } else {
    print_description(summary);
    for (const validation::MechanismCheck& c : r.checks) {
      std::cout << "  " << std::left << std::setw(34) << c.name << std::setw(12) << c.status << std::right << std::setw(12)
                << c.value << " <= " << c.limit << (c.note.empty() ? "" : "  (" + c.note + ")") << "\n";
    }
    for (const auto& [plant, m] : {std::pair{"DAE", &r.dae_metrics}, std::pair{"ODE", &r.ode_metrics}}) {
      if (!o.pd && !o.input && !o.law && !o.compensator) break;
      std::cout << "  " << plant << ": peak |u| " << m->peak_input;
      if (m->final_error) {
        std::cout << ", final error " << *m->final_error << ", ";
        if (m->settling_time) std::cout << "settled from t = " << *m->settling_time << " s";
        else std::cout << "never settled";
        std::cout << " (within " << validation::kMechanismSettleTolerance << ")";
      }
      std::cout << "\n";
    }
    if (r.dae_status != "complete") std::cout << "  DAE stopped at t = " << r.dae_t << " s: " << r.dae_reason << "\n";
    if (r.ode_status != "complete") std::cout << "  ODE stopped at t = " << r.ode_t << " s: " << r.ode_reason << "\n";
    if (r.controller_verdict != "none") std::cout << "  controller verdict: " << r.controller_verdict << "\n";
    std::cout << "verdict: " << r.verdict << " (" << (std::filesystem::path(dir) / "report.html").string() << ")\n";
  }
  if (r.verdict == "fail") return kExitVerificationFailed;
  return r.verdict == "pass" ? kExitOk : kExitAborted;
}

}  // namespace

}  // namespace fivebar::app
