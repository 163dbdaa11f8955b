// Runs the example PID on the paper's move and writes the run as
// `fivebar validate` does: summary.json, dae.csv, ode.csv and report.html.
//   run_pid [out-dir]      (default: pid-run)
#include <iostream>
#include <numbers>

#include "report/report.hpp"       // fivebar::report::write_report
#include "validation/output.hpp"   // fivebar::validation::write_outputs
#include "validation/runner.hpp"

#include "pid_controller.hpp"

int main(int argc, char** argv) {
  namespace validation = fivebar::validation;
  constexpr double kDeg = std::numbers::pi / 180.0;
  const std::string out = argc > 1 ? argv[1] : "pid-run";
  try {
    validation::Scenario s;
    s.name = "example-pid";
    s.q0 = fivebar::Vec2(90.0, 100.0) * kDeg;
    s.target = fivebar::Vec2(150.0, 160.0) * kDeg;
    s.t_end = 3.0;
    s.requirements.settle_within = 2.5;
    const validation::Result r = validation::run_scenario(s, example::PidController(s.target, {}));
    validation::write_outputs(r, out, /*force=*/true);
    fivebar::report::write_report(out);
    std::cout << "verdict " << r.verdict << "; files and report.html in " << out << "\n";
    return r.verdict == "pass" ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << "run_pid: " << e.what() << "\n";
    return 2;
  }
}
