#include "app/validate_command.hpp"

#include <chrono>
#include <cstring>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <cmath>
#include <iomanip>
#include <sstream>
#include <iostream>

#include <atomic>
#include <csignal>
#include <memory>

#include <signal.h>
#include <unistd.h>

#include <nlohmann/json.hpp>

#include "app/exit_codes.hpp"
#include "app/stop_signals.hpp"
#include "report/mechanism_report.hpp"
#include "report/report.hpp"
#include "report/sweep_report.hpp"
#include "report/figures.hpp"
#include "app/mechanism_command.hpp"
#include "validation/linkage_scenario.hpp"
#include "validation/output.hpp"
#include "validation/run_directory.hpp"
#include "validation/runner.hpp"
#include "validation/scenario.hpp"

namespace fivebar::app {
namespace {

/// --rtol, whichever kind of scenario it is given for.
void check_rtol_option(const ValidateArgs& args) {
  if (args.rtol && !(*args.rtol > 0.0 && *args.rtol < 1.0)) throw std::invalid_argument("--rtol must be in (0, 1)");
}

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
    check_rtol_option(args);
    s.dae.rtol = s.ode.rtol = *args.rtol;
    s.dae.atol = s.ode.atol = *args.rtol * 1e-2;
  }
  // the options and the file are each valid alone; together they may not
  // be (--formulation ggl on a file with Baumgarte terms): say it in the
  // user's words, the option and the file's key
  std::string given;
  if (args.formulation) given += " --formulation " + *args.formulation;
  if (args.stepper) given += " --stepper " + *args.stepper;
  if (args.rtol) {
    std::ostringstream os;
    os << " --rtol " << *args.rtol;
    given += os.str();
  }
  try {
    s.dae.validate();
    s.ode.validate();
  } catch (const std::invalid_argument& e) {
    std::string what = e.what();
    for (const auto& [cxx, key] : {std::pair{"DaeOptions::", "simulation.dae."}, std::pair{"OdeOptions::", "simulation.ode."}}) {
      for (std::size_t at = what.find(cxx); at != std::string::npos; at = what.find(cxx)) what.replace(at, std::strlen(cxx), key);
    }
    throw std::invalid_argument(s.source + (given.empty() ? "" : ": with" + given) + ": " + what);
  }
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

/// A number as the checks print it: 4 significant digits, "never" for infinity.
std::string figure(double v, const std::string& unit) {
  if (!std::isfinite(v)) return "never";
  std::ostringstream os;
  os << std::setprecision(4) << v;
  if (!unit.empty()) os << ' ' << unit;
  return os.str();
}

void print_result(const validation::Result& r, const std::filesystem::path& dir) {
  const validation::Metrics& m = r.metrics;
  std::cout << "scenario " << r.scenario.name << " (" << r.scenario.source << "): verdict " << r.verdict << " (simulation "
            << r.simulation_verdict << ", controller " << r.controller_verdict << ")\n";
  if (r.stop) {
    const validation::StopInfo& st = *r.stop;
    std::cout << "  stopped: " << st.cls << ", " << st.plant << " plant at t = " << figure(st.t, "s") << ", q = ("
              << figure(st.q(0) * 180.0 / M_PI, "") << ", " << figure(st.q(1) * 180.0 / M_PI, "") << ") deg"
              << (st.flag.empty() ? "" : ", " + st.flag) << ": " << st.reason << "\n";
  }
  for (const char* kind : {"simulation", "controller"}) {
    bool header = false;
    for (const validation::Check& c : r.checks) {
      if (c.kind != kind) continue;
      if (!header) {
        std::cout << (std::string(kind) == "simulation" ? "  simulation checks (can the run be trusted)\n"
                                                        : "  controller requirements (does it do what was asked)\n");
        header = true;
      }
      const std::string mark = c.status == "pass" ? "pass" : c.status == "fail" ? "FAIL" : "----";
      std::cout << "    " << mark << "  " << std::left << std::setw(52) << c.label << std::right << std::setw(12)
                << figure(c.value, c.unit) << (c.at_most ? "  <= " : "  >= ") << figure(c.limit, c.unit)
                << (c.note.empty() ? "" : c.status == "not_checked" ? "  (not checked: " + c.note + ")" : "  (" + c.note + ")") << "\n";
    }
    if (!header && std::string(kind) == "controller") std::cout << "  controller requirements: none in the scenario\n";
  }
  auto settle = [](const std::optional<double>& t) { return t ? figure(*t, "s") : std::string("never"); };
  std::cout << "  figures (not checks)\n"
            << "    settling time (|q - qd| < " << r.scenario.checks.settle_tolerance << " rad)  DAE " << settle(m.settling_time_dae)
            << ", ODE " << settle(m.settling_time_ode) << "\n"
            << "    final error  " << (m.final_error ? figure(*m.final_error, "rad") : std::string("-")) << "\n"
            << "    peak torque " << figure(m.peak_torque, "N m") << ", peak velocity " << figure(m.peak_velocity, "rad/s")
            << ", min singularity margin " << figure(m.min_singularity_margin, "") << "\n";
  if (m.replay_disagreement_q) {
    std::cout << "    replay (DAE torques open loop on the ODE) " << figure(*m.replay_disagreement_q, "rad") << ", "
              << m.replay_status << " (a diagnostic: large for a stiff or unstable loop, docs/validation.md)\n";
  }
  if (m.velocity_bound) {
    std::cout << "    Assumption 1 of the proof (a premise, not a check unless required): ||dq|| <= "
              << figure(*m.velocity_bound, "rad/s") << " " << (*m.assumption1_holds ? "holds" : "violated")
              << "; largest V2 increase " << figure(*m.max_v2_increase, "") << "\n";
  }
  std::cout << "  outputs in " << dir.string() << "/ (summary.json, dae.csv, ode.csv"
            << (std::filesystem::exists(dir / "report.html") ? ", report.html" : "") << ")\n";
}

int exit_code(const validation::Result& r) {
  if (r.verdict == "aborted") return kExitAborted;
  return r.verdict == "pass" ? kExitOk : kExitVerificationFailed;
}



/// Runs the scenario's plants with their rows streamed into the staging
/// directory's CSV files, then writes summary.json there.
validation::Result run_into(const validation::Scenario& s, validation::RunDirectory* out, validation::Plants plants,
                            const ValidateArgs& args) {
  const std::unique_ptr<controller::Controller> c = validation::make_controller(s);
  const std::vector<std::string> names = validation::controller_state_names(*c);
  std::vector<std::unique_ptr<validation::OutputFile>> files;
  std::vector<std::string> which;
  if (plants != validation::Plants::ode_only) which.push_back("dae");
  if (plants != validation::Plants::dae_only) which.push_back("ode");
  for (const std::string& p : which) {
    files.push_back(std::make_unique<validation::OutputFile>(out->staging() / (p + ".csv")));
    files.back()->write(validation::csv_header(p, names));
  }
  std::string line;
  validation::RunOptions options;
  options.plants = plants;
  options.progress = progress_line();
  options.keep_rows = false;
  options.timeout_s = args.timeout_s;
  options.interrupt = &g_interrupted;
  options.on_row = [&](const validation::PlantRun& p, const validation::Row& row) {
    line.clear();
    validation::append_csv_row(&line, row, p.plant == "dae", names.size());
    files[p.plant == which.front() ? 0 : 1]->write(line);
  };
  const validation::Result r = validation::run_scenario(s, options);  // the scenario's own controller, built again
  validation::RunRecord record{out->run_id(), {}};
  for (std::size_t k = 0; k < files.size(); ++k) {
    files[k]->close();
    const validation::PlantRun& p = which[k] == "dae" ? r.dae : r.ode;
    record.files.push_back({which[k] + ".csv", p.row_count, files[k]->bytes(), files[k]->digest()});
  }
  nlohmann::json summary = validation::make_summary(r);
  summary["run"] = validation::run_record_json(record);
  validation::OutputFile f(out->staging() / "summary.json");
  f.write(summary.dump(2, ' ', false, nlohmann::json::error_handler_t::replace) + "\n");
  f.close();
  return r;
}

bool interrupted(const validation::Result& r) { return r.dae.status == "interrupted" || r.ode.status == "interrupted"; }

}  // namespace

int run_validate(const ValidateArgs& args) {
  if (!args.scenario.empty() && validation::is_linkage_scenario(args.scenario)) {
    check_rtol_option(args);
    return run_linkage_scenario(args.scenario, args.out, args.force, args.formulation, args.stepper, args.rtol, args.timeout_s);
  }
  const validation::Scenario s = load(args);
  validation::preflight(s);
  // the output directory is checked, locked and staged before anything integrates
  validation::RunDirectory out(out_dir(args, s), args.force);
  const StopSignals signals;
  const validation::Result r = run_into(s, &out, validation::Plants::both, args);
  // a report that cannot be made is said and does not change the verdict's
  // exit code; the run's data go in without it
  if (interrupted(r)) {
    std::cerr << "fivebar: interrupted: the files hold the run up to t = " << r.dae.t_reached
              << " s; report.html skipped (`fivebar report DIR` makes it)\n";
  } else {
    try {
      report::write_report(out.staging());
    } catch (const std::exception& e) {
      std::cerr << "fivebar: warning: report.html not written: " << e.what() << "\n";
    }
    if (g_interrupted) {
      // the signal ended the drawing: a page without its figures is not kept
      std::filesystem::remove(out.staging() / "report.html");
      std::cerr << "fivebar: interrupted while drawing the report: the run's files are complete, report.html skipped "
                   "(`fivebar report DIR` makes it)\n";
    }
  }
  out.commit();
  print_result(r, out.target());
  return g_interrupted ? kExitAborted : exit_code(r);
}

int run_simulate(const ValidateArgs& args) {
  if (!args.scenario.empty() && validation::is_linkage_scenario(args.scenario)) {
    throw std::invalid_argument(args.scenario + ": a scenario on a linkage runs on both general plants: use `fivebar validate`");
  }
  const validation::Scenario s = load(args);
  validation::preflight(s);
  validation::RunDirectory out(out_dir(args, s), args.force);
  const StopSignals signals;
  const bool dae = args.model == "dae";
  const validation::Result r =
      run_into(s, &out, dae ? validation::Plants::dae_only : validation::Plants::ode_only, args);
  out.commit();
  const validation::PlantRun& p = dae ? r.dae : r.ode;
  std::cout << s.name << ": " << p.plant << " (" << p.method << ") " << p.status << " at t = " << p.t_reached << " s, "
            << p.stats.steps << " steps; " << (out.target() / (args.model + ".csv")).string() << "\n";
  if (p.status != "complete") {
    std::cout << "  " << p.reason << "\n";
    return kExitAborted;
  }
  return kExitOk;
}

int run_report(const std::string& dir) {
  // a sweep's directory and a mechanism run's have their own pages
  const std::filesystem::path page = std::filesystem::exists(std::filesystem::path(dir) / "sweep.json") ? report::write_sweep_report(dir)
                                     : report::is_mechanism_run(dir)                                  ? report::write_mechanism_report(dir)
                                                                                                      : report::write_report(dir);
  std::cout << page.string() << "\n";
  return kExitOk;
}

}  // namespace fivebar::app
