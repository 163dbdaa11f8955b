#include "app/validate_command.hpp"

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iomanip>
#include <iostream>

#include <unistd.h>

#include "app/exit_codes.hpp"
#include "report/report.hpp"
#include "validation/output.hpp"
#include "validation/runner.hpp"
#include "validation/scenario.hpp"

namespace fivebar::app {
namespace {

validation::Scenario load(const ValidateArgs& args) {
  validation::Scenario s = args.scenario.empty() ? validation::builtin_paper_fig3()
                                                 : validation::parse_scenario_file(args.scenario);
  try {
    if (args.formulation) s.dae.formulation = dae::parse_formulation(*args.formulation);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--formulation: ") + e.what());
  }
  try {
    if (args.stepper) s.ode.stepper = ode::parse_stepper(*args.stepper);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("--stepper: ") + e.what());
  }
  if (args.rtol) {
    if (!(*args.rtol > 0.0 && *args.rtol < 1.0)) throw std::invalid_argument("--rtol must be in (0, 1)");
    s.dae.rtol = s.ode.rtol = *args.rtol;
    s.dae.atol = s.ode.atol = *args.rtol * 1e-2;
  }
  s.dae.validate();
  s.ode.validate();
  return s;
}

std::filesystem::path out_dir(const ValidateArgs& args, const validation::Scenario& s) {
  return args.out.empty() ? std::filesystem::path("runs") / s.name : std::filesystem::path(args.out);
}

/// A progress line on stderr, only when stderr is a terminal and the run
/// has taken longer than a second so far (FIVEBAR_PROGRESS_AFTER_S, in
/// seconds, changes that delay; the tests set it to 0).
validation::Progress progress_line() {
  if (!isatty(STDERR_FILENO)) return {};
  double delay = 1.0;
  if (const char* env = std::getenv("FIVEBAR_PROGRESS_AFTER_S")) delay = std::atof(env);
  const auto start = std::chrono::steady_clock::now();
  return [start, delay, last = -1](double t, double t_end) mutable {
    const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    const int percent = static_cast<int>(100.0 * t / t_end);
    if (elapsed < delay || percent == last) return;
    last = percent;
    std::fprintf(stderr, "\rfivebar: t = %.3f / %.3f s (%d %%)%s", t, t_end, percent, t >= t_end ? "\n" : "");
  };
}

void print_result(const validation::Result& r, const std::filesystem::path& dir) {
  const validation::Metrics& m = r.metrics;
  std::cout << std::setprecision(4);
  std::cout << "scenario " << r.scenario.name << " (" << r.scenario.source << "): verdict " << r.verdict << "\n";
  for (const std::string& f : r.failed_checks) std::cout << "  failed: " << f << "\n";
  for (const validation::PlantRun* p : {&r.dae, &r.ode}) {
    if (p->status != "complete") std::cout << "  " << p->plant << " stopped: " << p->status << ": " << p->reason << "\n";
  }
  auto settle = [](const std::optional<double>& t) { return t ? std::to_string(*t) + " s" : std::string("never"); };
  std::cout << "  constraint drift (DAE)      " << m.max_constraint_drift_position << " m, "
            << m.max_constraint_drift_velocity << " m/s\n"
            << "  model disagreement          " << m.max_model_disagreement_q << " rad, " << m.max_model_disagreement_dq
            << " rad/s, torque " << m.max_torque_disagreement << " N m\n"
            << "  energy balance |E-E0-W|     DAE " << m.energy_balance_residual_dae << " J, ODE "
            << m.energy_balance_residual_ode << " J\n"
            << "  settling time               DAE " << settle(m.settling_time_dae) << ", ODE " << settle(m.settling_time_ode)
            << "\n"
            << "  replay (DAE torques, ODE)   "
            << (m.replay_disagreement_q ? std::to_string(*m.replay_disagreement_q) + " rad" : std::string("not run")) << "\n"
            << "  peak torque, peak velocity  " << m.peak_torque << " N m, " << m.peak_velocity << " rad/s\n"
            << "  min singularity margin      " << m.min_singularity_margin << "\n";
  if (m.velocity_bound) {
    std::cout << "  Assumption 1 (||dq|| <= " << *m.velocity_bound << " rad/s): "
              << (*m.assumption1_holds ? "holds" : "violated") << "; largest V2 increase " << *m.max_v2_increase << "\n";
  }
  std::cout << "  outputs in " << dir.string() << "/ (summary.json, dae.csv, ode.csv, report.html)\n";
}

int exit_code(const validation::Result& r) {
  if (r.verdict == "aborted") return kExitAborted;
  return r.verdict == "pass" ? kExitOk : kExitVerificationFailed;
}

}  // namespace

int run_validate(const ValidateArgs& args) {
  const validation::Scenario s = load(args);
  const std::filesystem::path dir = out_dir(args, s);
  if (!args.force && std::filesystem::exists(dir / "summary.json")) {
    throw validation::OutputExistsError("output directory " + dir.string() +
                                        " already holds a run (use --force to overwrite, or --out for another directory)");
  }
  validation::RunOptions options;
  options.progress = progress_line();
  const validation::Result r = validation::run_scenario(s, options);
  validation::write_outputs(r, dir, args.force);
  print_result(r, dir);
  // the data files are complete at this point; a report that cannot be made
  // is said, and does not change the verdict's exit code
  try {
    report::write_report(dir);
  } catch (const std::exception& e) {
    std::cerr << "fivebar: warning: report.html not written: " << e.what() << "\n";
  }
  return exit_code(r);
}

int run_simulate(const ValidateArgs& args) {
  const validation::Scenario s = load(args);
  const std::filesystem::path dir = out_dir(args, s);
  const std::string csv = args.model + ".csv";
  if (!args.force && std::filesystem::exists(dir / csv)) {
    throw validation::OutputExistsError("output directory " + dir.string() + " already holds " + csv +
                                        " (use --force to overwrite)");
  }
  const bool dae = args.model == "dae";
  validation::RunOptions options;
  options.progress = progress_line();
  options.plants = dae ? validation::Plants::dae_only : validation::Plants::ode_only;
  const validation::Result r = validation::run_scenario(s, options);
  const validation::PlantRun& p = dae ? r.dae : r.ode;
  std::filesystem::create_directories(dir);
  validation::write_file_atomically(dir / csv, validation::make_csv(p, r.state_names));
  std::cout << s.name << ": " << p.plant << " (" << p.method << ") " << p.status << " at t = " << p.t_reached << " s, "
            << p.stats.steps << " steps; " << (dir / csv).string() << "\n";
  if (p.status != "complete") {
    std::cout << "  " << p.reason << "\n";
    return kExitAborted;
  }
  return kExitOk;
}

int run_report(const std::string& dir) {
  const std::filesystem::path page = report::write_report(dir);
  std::cout << page.string() << "\n";
  return kExitOk;
}

}  // namespace fivebar::app
