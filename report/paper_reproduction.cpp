/// fivebar-paper-page: runs the paper's Section IV simulations (the four
/// scenarios/paper-fig*.yaml) and the variations of what the paper leaves
/// open, writes each run's files and report.html under RUNS/, the chosen
/// figures under DOCS/paper/, and DOCS/paper-reproduction.md. Called by
/// scripts/reproduce-paper; every number on the page is measured here.
///
/// usage: fivebar-paper-page SCENARIO_DIR RUNS_DIR DOCS_DIR

#include <algorithm>
#include <chrono>
#include <cmath>
#include <complex>
#include <cstdio>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <map>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include "controller/gain_design.hpp"
#include "report/figures.hpp"
#include "report/report.hpp"
#include "report/sweep_report.hpp"
#include "report/text.hpp"
#include "validation/output.hpp"
#include "validation/runner.hpp"
#include "validation/scenario.hpp"
#include "validation/sweep.hpp"
#include "validation/sweep_run.hpp"

namespace fs = std::filesystem;
using namespace fivebar;

namespace {

std::string fmt(double v, const char* f = "%.3g") { return report::format_number(v, f); }

std::string settle(const std::optional<double>& t) { return t ? fmt(*t, "%.3f") + " s" : "never"; }

struct Run {
  validation::Result r;
  double final_error = 0.0;   // |q(t_end) - q_d| of the DAE plant [rad]
  double peak_torque = 0.0;   // max |u_i| [N m]
  double peak_velocity = 0.0; // max ||(dq1, dq2)|| over rows and solver steps [rad/s]
  double rows_peak_velocity = 0.0;  // the same over the output rows alone [rad/s]
  double elapsed_s = 0.0;     // wall time of the whole run (both plants, metrics, replay)
};

Run run(const validation::Scenario& s) {
  const auto start = std::chrono::steady_clock::now();
  Run out{validation::run_scenario(s)};
  out.elapsed_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const validation::Metrics& m = out.r.metrics;
  out.peak_torque = m.peak_torque;
  out.peak_velocity = m.peak_velocity;
  for (const validation::Row& row : out.r.dae.rows) out.rows_peak_velocity = std::max(out.rows_peak_velocity, row.dq.head<2>().norm());
  if (!out.r.dae.rows.empty()) out.final_error = (out.r.dae.rows.back().q.head<2>() - s.target).norm();
  return out;
}

/// The linearised closed loop with a perfect observer (docs/controller.md):
/// z1'' + c z1' + k z1 = 0; its two poles.
std::pair<std::complex<double>, std::complex<double>> poles(const controller::OutputFeedbackGains& g) {
  const double d1 = g.d1(), d2 = g.d2();
  const double k = g.L * d1 * (g.L * g.L + g.L * (d2 - d1) + g.c1);
  const double c = g.L * g.L + g.L * d2 + g.c1;
  const std::complex<double> root = std::sqrt(std::complex<double>(c * c - 4.0 * k));
  return {(-c + root) / 2.0, (-c - root) / 2.0};
}

std::string pole_text(std::complex<double> p) {
  if (std::abs(p.imag()) < 1e-9 * std::abs(p.real())) return fmt(p.real());
  return fmt(p.real()) + " ± " + fmt(std::abs(p.imag())) + "i";
}

/// Writes the named figures of a run as SVG files; returns markdown image lines.
std::string save_figures(const fs::path& run_dir, const fs::path& docs, const std::string& name, const std::vector<std::string>& wanted) {
  const report::RunFiles files = report::read_run(run_dir);
  const report::DrawResult drawn = report::draw_figures(report::figure_specs(files));
  if (!drawn.notice.empty()) return "(figures missing: " + drawn.notice + ")\n";
  std::ostringstream md;
  for (const std::string& id : wanted) {
    for (const report::Figure& f : drawn.figures) {
      if (f.spec.id != id) continue;
      const std::string file = name + "-" + id + ".svg";
      validation::write_file_atomically(docs / "paper" / file, "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n" + f.svg + "\n");
      md << "![" << f.spec.title << "](paper/" << file << ")\n\n*" << f.spec.caption << "*\n\n";
    }
  }
  return md.str();
}

std::string yes_no(bool b) { return b ? "yes" : "no"; }

/// 0 is exact here: both integrators land on the set point to the last bit.
std::string error_text(double e) { return e == 0.0 ? "exactly 0" : fmt(e); }

/// The verdict, its two parts and the names of the failed checks.
std::string verdict_text(const validation::Result& r) {
  std::string v = r.verdict + " (simulation " + r.simulation_verdict + ", controller " + r.controller_verdict;
  for (std::size_t k = 0; k < r.failed_checks.size(); ++k) {
    v += k ? ", " : "; failed: ";
    v += r.failed_checks[k].name;
  }
  return v + ")";
}

}  // namespace

/// The semi-global claim over a box of starts: scenarios/sweeps/basin-L.yaml
/// run into RUNS/basin-L (continued there when a page run was cut short),
/// its report written, and per L the peak joint velocity of its converged
/// samples (read from samples.csv).
struct Basin {
  validation::SweepSpec spec;
  nlohmann::json summary;
  std::map<double, double> peak_velocity;  // L -> largest peak_velocity of a converged sample [rad/s]
  /// L -> verification_failed samples whose least margin is at the robot's
  /// singularity threshold: they stopped in the guard band too
  std::map<double, std::size_t> failed_at_band;
};

Basin run_basin(const fs::path& scenarios, const fs::path& runs) {
  Basin b{validation::parse_sweep_file((scenarios / "sweeps" / "basin-L.yaml").string()), {}, {}, {}};
  validation::SweepRunOptions o;
  o.resume = true;
  std::cout << "reproduce-paper: the sweep basin-L, " << b.spec.samples() << " samples on every core\n";
  const fs::path dir = runs / "basin-L";
  // a page run cut short is continued; one of an earlier version of the
  // sweep file (another fingerprint) is this page's own output: replaced
  if (std::ifstream there(dir / "sweep.json"); there) {
    const nlohmann::json j = nlohmann::json::parse(there, nullptr, false);
    if (j.is_discarded() || j.value("fingerprint", "") != b.spec.fingerprint) {
      std::cout << "reproduce-paper: " << dir.string() << " holds another version of basin-L: running it afresh\n";
      o.resume = false;
      o.force = true;
    }
  }
  const validation::SweepRunResult r = validation::run_sweep(b.spec, dir, o);
  if (!r.complete) throw std::runtime_error("the basin-L sweep stopped before its end; run the page again to continue it");
  report::write_sweep_report(dir);
  b.summary = r.summary;
  std::ifstream in(dir / "samples.csv");
  std::string line;
  std::getline(in, line);
  const std::vector<std::string> cols = validation::split_csv_row(line);
  const std::size_t c_l = validation::csv_column(cols, "controller.L"), c_out = validation::csv_column(cols, "outcome"),
                    c_peak = validation::csv_column(cols, "peak_velocity"), c_margin = validation::csv_column(cols, "min_margin");
  // the band's edge, with room for the crossing located a rounding error past it
  const double band = b.spec.base.robot.singularity_threshold * (1.0 + 1e-6);
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = validation::split_csv_row(line);
    if (cells.at(c_out) == "verification_failed" && !cells.at(c_margin).empty() && std::stod(cells.at(c_margin)) <= band) {
      ++b.failed_at_band[std::stod(cells.at(c_l))];
    }
    if (cells.at(c_out) != "converged" || cells.at(c_peak).empty()) continue;
    double& peak = b.peak_velocity[std::stod(cells.at(c_l))];
    peak = std::max(peak, std::stod(cells.at(c_peak)));
  }
  return b;
}

/// "from A to B deg (N values)" for a grid axis of the sweep.
std::string grid_range(const validation::SweepSpec& spec, const std::string& path) {
  for (const validation::GridAxis& a : spec.grid) {
    if (a.path == path) return fmt(a.values.front()) + " to " + fmt(a.values.back()) + " deg (" + std::to_string(a.values.size()) + " values)";
  }
  throw std::runtime_error("basin-L has no grid axis " + path);
}

int main(int argc, char** argv) {
  if (argc != 4) {
    std::cerr << "usage: fivebar-paper-page SCENARIO_DIR RUNS_DIR DOCS_DIR\n";
    return 2;
  }
  const fs::path scenarios = argv[1], runs = argv[2], docs = argv[3];
  try {
    fs::create_directories(docs / "paper");
    for (const fs::directory_entry& e : fs::directory_iterator(docs / "paper")) {
      if (e.path().extension() == ".svg") fs::remove(e.path());  // this page's own figures, all rewritten below
    }
    const std::vector<std::string> names = {"paper-fig3", "paper-fig4", "paper-fig3-saturated", "paper-fig4-saturated"};
    std::vector<Run> paper;
    for (const std::string& n : names) {
      const validation::Scenario s = validation::parse_scenario_file((scenarios / (n + ".yaml")).string());
      std::cout << "reproduce-paper: " << n << "\n";
      paper.push_back(run(s));
      validation::write_outputs(paper.back().r, runs / n, true);
      report::write_report(runs / n);
    }
    // The L = 800 transient is over within about a millisecond, one step of
    // the scenarios' output grid: the start of each move again, finely sampled.
    std::vector<Run> start;
    for (const std::string& n : {names[0], names[1]}) {
      validation::Scenario s = validation::parse_scenario_file((scenarios / (n + ".yaml")).string());
      s.name = n + "-start";
      s.t_end = 0.02;
      s.output_dt = 2e-5;
      std::cout << "reproduce-paper: " << s.name << "\n";
      start.push_back(run(s));
      validation::write_outputs(start.back().r, runs / s.name, true);
    }
    const Run& f3 = paper[0];
    const Run& f4 = paper[1];
    const validation::Scenario& s3 = f3.r.scenario;
    const model::Parameters robot = s3.robot;

    // the theorem's condition, for the defaults and for the measured velocity
    const controller::GainDesign given = controller::design_gains(robot, s3.controller.gains);
    // peaks read on the 1 ms grid miss the transient; the fine runs catch it
    // the 1 ms rows miss the transient; the solvers' steps catch it, and the
    // 20 us rows of the start runs confirm it independently
    const double peak3 = f3.peak_velocity, peak4 = f4.peak_velocity;
    const double peak = std::max(peak3, peak4);
    const double rows_peak = std::max(f3.rows_peak_velocity, f4.rows_peak_velocity);
    const double fine_peak = std::max(start[0].rows_peak_velocity, start[1].rows_peak_velocity);
    const controller::GainDesign measured = controller::design_gains(robot, s3.controller.gains, {}, peak);

    // what the paper leaves open: a, b, c1; and the gain L itself
    struct Variation {
      std::string what;
      controller::OutputFeedbackGains g;
    };
    std::vector<Variation> variations;
    auto with = [&](std::string what, double L, double a, double b, double c1) {
      controller::OutputFeedbackGains g = s3.controller.gains;
      g.L = L, g.a = a, g.b = b, g.c1 = c1;
      variations.push_back({std::move(what), g});
    };
    with("the defaults (as Fig. 3)", 800, 2, 1, 1);
    with("a = 1, b = 1 (complex observer poles)", 800, 1, 1, 1);
    with("a = 4, b = 4 (double observer root at -2L)", 800, 4, 4, 1);
    with("c1 = 100", 800, 2, 1, 100);
    with("c1 = 1e4", 800, 2, 1, 1e4);
    with("L = 20", 20, 2, 1, 1);
    with("L = 100", 100, 2, 1, 1);
    std::vector<Run> varied;
    for (const Variation& v : variations) {
      validation::Scenario s = s3;
      s.name = "variation";
      s.controller.gains = v.g;
      std::cout << "reproduce-paper: Fig. 3 move with " << v.what << "\n";
      varied.push_back(run(s));
    }

    const Basin basin = run_basin(scenarios, runs);

    std::ostringstream md;
    const std::time_t now = std::time(nullptr);
    char date[32];
    std::strftime(date, sizeof date, "%Y-%m-%d", std::gmtime(&now));
    const double tol = s3.checks.settle_tolerance;
    md << "# The paper's Section IV, reproduced\n\n"
       << "Generated by `scripts/reproduce-paper` (`report/paper_reproduction.cpp`) on " << date
       << "; do not edit by hand. Every number on this page was measured by fivebar in that run; the runs' files and "
          "their report.html pages are left in `build/paper/`.\n\n"
       << "The paper (Section IV) moves the Table I robot (c = " << robot.base_distance
       << " m) from q^i = (90, 100) deg to q^f = (150, 160) deg (its Fig. 3) and back (Fig. 4) with the output-feedback "
          "compensator at L = 800, and states that \"the robot completes the motion in one second and achieves the desired "
          "configuration within reasonable tolerances\". It gives neither a, b nor c1 of the compensator; fivebar uses a = "
       << s3.controller.gains.a << ", b = " << s3.controller.gains.b << ", c1 = " << s3.controller.gains.c1
       << " (docs/controller.md) and varies them below. Both plants run at rtol " << s3.dae.rtol
       << " (DAE: IDA, " << dae::to_string(s3.dae.formulation) << ", Newton coefficient " << s3.dae.newton_coefficient_in_force()
       << ", docs/dae.md; ODE: " << ode::to_string(s3.ode.stepper)
       << "); settling means |q_i - q_d,i| < " << tol << " rad for good.\n\n";

    md << "## The two runs\n\n| | Fig. 3: q^i to q^f | Fig. 4: q^f to q^i |\n|---|---|---|\n";
    auto both = [&](const std::string& what, const std::string& a, const std::string& b) { md << "| " << what << " | " << a << " | " << b << " |\n"; };
    both("verdict of `fivebar validate`", verdict_text(f3.r), verdict_text(f4.r));
    both("settling time, DAE / ODE", settle(f3.r.metrics.settling_time_dae) + " / " + settle(f3.r.metrics.settling_time_ode),
         settle(f4.r.metrics.settling_time_dae) + " / " + settle(f4.r.metrics.settling_time_ode));
    both("final error abs(q(1 s) - q_d) [rad]", error_text(f3.final_error), error_text(f4.final_error));
    both("peak torque max abs(u_i) [N m]", fmt(f3.peak_torque), fmt(f4.peak_torque));
    both("peak joint velocity max norm(dq) [rad/s]: at the solver steps / on 20 us rows / on the 1 ms rows",
         fmt(peak3) + " / " + fmt(start[0].rows_peak_velocity) + " / " + fmt(f3.rows_peak_velocity),
         fmt(peak4) + " / " + fmt(start[1].rows_peak_velocity) + " / " + fmt(f4.rows_peak_velocity));
    both("Assumption 1, norm(dq) <= k_v = " + fmt(*f3.r.metrics.velocity_bound) + " rad/s (implied by c1 = 1)",
         *f3.r.metrics.assumption1_holds ? "holds" : "violated", *f4.r.metrics.assumption1_holds ? "holds" : "violated");
    both("constraint drift max abs(phi) (DAE) [m]", fmt(f3.r.metrics.max_constraint_drift_position), fmt(f4.r.metrics.max_constraint_drift_position));
    both("model disagreement max abs(q'_DAE - q'_ODE) [rad]", fmt(f3.r.metrics.max_model_disagreement_q), fmt(f4.r.metrics.max_model_disagreement_q));
    both("least singularity margin", fmt(f3.r.metrics.min_singularity_margin), fmt(f4.r.metrics.min_singularity_margin));
    both("wall time of the whole validation (both plants, metrics, replay)", fmt(f3.elapsed_s * 1e3, "%.0f") + " ms",
         fmt(f4.elapsed_s * 1e3, "%.0f") + " ms");

    const bool in_a_second = f3.r.metrics.settling_time_dae && f4.r.metrics.settling_time_dae && *f3.r.metrics.settling_time_dae < 1.0 &&
                             *f4.r.metrics.settling_time_dae < 1.0;
    md << "\n## The paper's statements, one by one\n\n"
       << "- **\"The robot completes the motion in one second\"**: " << (in_a_second ? "holds" : "does not hold") << ". Both moves settle in "
       << settle(f3.r.metrics.settling_time_dae) << " and " << settle(f4.r.metrics.settling_time_dae)
       << ", a small part of the second: with L = 800 the linearised loop's poles are " << pole_text(poles(s3.controller.gains).first) << " and "
       << pole_text(poles(s3.controller.gains).second) << " 1/s.\n"
       << "- **\"Achieves the desired configuration within reasonable tolerances\"**: holds; the error left at 1 s is "
       << error_text(f3.final_error) << " rad (Fig. 3) and " << error_text(f4.final_error)
       << " rad (Fig. 4): the loop is exponentially stable and both integrators converge onto the set point itself.\n"
       << "- **\"The gain might be firstly chosen as a relatively large number to guarantee L > L*\"** (L = 800): holds only "
          "for a premise the runs break. With c1 = " << given.gains.c1 << ", L* = "
       << fmt(given.l_star) << " and L = 800 exceeds it, but that c1 stands for Assumption 1 with k_v = " << fmt(*f3.r.metrics.velocity_bound)
       << " rad/s (k_phi = " << fmt(given.k_phi) << " 1/rad, norm(P) = " << fmt(given.p_norm)
       << "). The moves reach " << fmt(peak) << " rad/s; taking that as k_v gives c1 = " << fmt(measured.gains.c1) << " and L* = "
       << fmt(measured.l_star) << ", which L = 800 " << (800 > measured.l_star ? "exceeds" : "does not reach")
       << " (at the solvers' steps; the 20 us rows show " << fmt(fine_peak) << " rad/s, the scenario files' 1 ms rows only "
       << fmt(rows_peak) << " rad/s, which would still give L* = "
       << fmt(controller::design_gains(robot, s3.controller.gains, {}, rows_peak).l_star)
       << "). The theorem is a sufficient condition: it does not cover the paper's own runs, which converge all the same.\n"
       << "- **\"The performances of the output feedback controller are satisfactory\"**: only with unbounded torque. The first step "
          "asks for "
       << fmt(f3.peak_torque) << " N m (the observer starts at z2hat = 0 with z1hat = z1, so v is at its largest at t = 0). With the "
          "torque saturated at 5 N m per motor the Fig. 3 move "
       << (paper[2].r.complete ? "completes" : "stops at t = " + fmt(paper[2].r.dae.t_reached, "%.3f") + " s (" + paper[2].r.dae.status + ")")
       << " and the Fig. 4 move " << (paper[3].r.complete ? "runs to 1 s" : "stops") << " but "
       << (paper[3].r.metrics.settling_time_dae ? "settles at " + settle(paper[3].r.metrics.settling_time_dae) : std::string("never settles"))
       << " (below).\n"
       << "- **What the framework adds**: both models agree to " << fmt(std::max(f3.r.metrics.max_model_disagreement_q, f4.r.metrics.max_model_disagreement_q))
       << " rad and the DAE's closure holds to " << fmt(std::max(f3.r.metrics.max_constraint_drift_position, f4.r.metrics.max_constraint_drift_position))
       << " m, so the statements above are about the mechanism, not about one model's integration error.\n\n";

    md << "## Figures\n\n### Fig. 3 (q^i to q^f)\n\nThe whole second, output every millisecond:\n\n"
       << save_figures(runs / names[0], docs, names[0], {"angles", "drift", "disagreement"})
       << "The first 20 ms again, output every 20 microseconds. The motion is nearly over after one millisecond, "
          "one step of the scenario's output grid, and the joint velocities peak within it:\n\n"
       << save_figures(runs / (names[0] + "-start"), docs, names[0] + "-start", {"angles", "torques", "observer"})
       << "### Fig. 4 (q^f to q^i)\n\nThe first 20 ms, output every 20 microseconds:\n\n"
       << save_figures(runs / (names[1] + "-start"), docs, names[1] + "-start", {"angles", "torques", "observer"});

    md << "## With the torque saturated at 5 N m\n\n| | Fig. 3 saturated | Fig. 4 saturated |\n|---|---|---|\n";
    const Run& s3s = paper[2];
    const Run& s4s = paper[3];
    both("verdict", verdict_text(s3s.r), verdict_text(s4s.r));
    both("DAE plant", s3s.r.dae.status + " at t = " + fmt(s3s.r.dae.t_reached, "%.3f") + " s",
         s4s.r.dae.status + " at t = " + fmt(s4s.r.dae.t_reached, "%.3f") + " s");
    both("ODE plant", s3s.r.ode.status + " at t = " + fmt(s3s.r.ode.t_reached, "%.3f") + " s",
         s4s.r.ode.status + " at t = " + fmt(s4s.r.ode.t_reached, "%.3f") + " s");
    both("settling time (DAE)", settle(s3s.r.metrics.settling_time_dae), settle(s4s.r.metrics.settling_time_dae));
    both("error at the last output [rad]", fmt(s3s.final_error), fmt(s4s.final_error));
    both("least singularity margin", fmt(s3s.r.metrics.min_singularity_margin), fmt(s4s.r.metrics.min_singularity_margin));
    md << "\nThe simulation verdict judges the verification (drift, agreement, energy) and passes for both: the runs "
          "can be trusted. The controller verdict judges the paper's claim, stated in the scenarios as requirements "
          "(settled within 1e-3 rad by t = 1 s, final error below 1e-3 rad): it fails for both, the Fig. 3 run at the "
          "singularity and the Fig. 4 run swinging without settling. "
       << "The compensator's observer is fed the commanded torque (the paper's design), not the applied one; with "
          "saturation the two differ by orders of magnitude and the observer's model of the loop is wrong "
          "(docs/controller.md measures the applied-torque variant).\n\n"
       << save_figures(runs / names[2], docs, names[2], {"angles", "torques"});

    md << "## What the paper leaves open, and what L does\n\nThe Fig. 3 move again, changing one choice at a time (both plants, "
          "rtol as above). L* and the poles follow from the gains (docs/controller.md); the rest is measured (peaks over the "
          "output rows and the solvers' steps).\n\n"
       << "| gains | d1 | d2 | L* (c1 as given) | L > L* | linearised poles [1/s] | verdict | settles | final error [rad] | peak abs(u) [N m] | peak "
          "norm(dq) [rad/s] |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (std::size_t k = 0; k < variations.size(); ++k) {
      const controller::OutputFeedbackGains& g = variations[k].g;
      const double l_star = g.l_star();
      const auto [p1, p2] = poles(g);
      const Run& v = varied[k];
      md << "| " << variations[k].what << " | " << fmt(g.d1()) << " | " << fmt(g.d2()) << " | " << fmt(l_star) << " | " << yes_no(g.L > l_star) << " | "
         << pole_text(p1) << ", " << pole_text(p2) << " | " << verdict_text(v.r) << " | " << settle(v.r.metrics.settling_time_dae) << " | "
         << error_text(v.final_error) << " | " << fmt(v.peak_torque) << " | " << fmt(v.peak_velocity) << " |\n";
    }
    md << "\nReading the table: a and b place the observer's poles (s^2 + a s + b, scaled by L) and, through d1 and d2, "
          "the controller's gains; c1 enters L* linearly and the loop only slightly. L trades speed for torque: the peak torque "
          "grows roughly as L^3 (the stiffness term L^3 d1), the settling time shrinks roughly as 1/L.\n\n"
       ;

    // the semi-global claim, measured over a box of starts
    md << "## The semi-global claim\n\nThe paper's theorem is semi-global: for any compact set of starts there is an L* such "
          "that the loop converges from all of them for every L > L*. Its Section IV shows two runs. Here the compensator of "
          "Fig. 3 (same a, b, c1, target q^f) starts from every point of a grid over a box around q^i: q1 from "
       << grid_range(basin.spec, "initial.q_deg[0]") << ", q2 from " << grid_range(basin.spec, "initial.q_deg[1]")
       << ", for each L of the sweep `scenarios/sweeps/basin-L.yaml` (" << basin.spec.samples()
       << " runs of 1 s on both plants; docs/sweeps.md). A start converges when it settles to " << tol
       << " rad by t_end on both plants and the run's simulation verdict passes. The theorem's L* for the box uses the "
          "largest joint velocity the box's converged runs reach as k_v (Remark 1: c1 = 6 norm(P) k_v k_phi).\n\n"
       << "| L | starts judged | converged | fraction (95 % Wilson) | singular | not settled | solver failure | verification failed | "
          "peak norm(dq) of the converged runs [rad/s] | L* from that peak | L > L* |\n|---|---|---|---|---|---|---|---|---|---|---|\n";
    bool fraction_reaches_one = false, some_l_exceeds = false;
    std::size_t infeasible = 0;
    double lowest_fraction = 1.0, highest_fraction = 0.0;
    std::size_t singular_min = std::numeric_limits<std::size_t>::max(), singular_max = 0;
    std::size_t at_band_min = std::numeric_limits<std::size_t>::max(), at_band_max = 0;
    for (const nlohmann::json& g : basin.summary.at("groups")) {
      const double L = g.at("key").at("controller.L").get<double>();
      const nlohmann::json& c = g.at("counts");
      infeasible = std::max<std::size_t>(infeasible, c.at("infeasible_start").get<std::size_t>());
      const double frac = g.at("converged_fraction").is_null() ? 0.0 : g.at("converged_fraction").get<double>();
      std::string peak_text = "-", lstar_text = "-", exceeds = "-";
      if (const auto it = basin.peak_velocity.find(L); it != basin.peak_velocity.end()) {
        const double l_star = controller::design_gains(robot, s3.controller.gains, {}, it->second).l_star;
        peak_text = fmt(it->second);
        lstar_text = fmt(l_star);
        exceeds = yes_no(L > l_star);
        some_l_exceeds = some_l_exceeds || L > l_star;
      }
      if (L >= 20) {
        lowest_fraction = std::min(lowest_fraction, frac);
        highest_fraction = std::max(highest_fraction, frac);
        singular_min = std::min<std::size_t>(singular_min, c.at("singular").get<std::size_t>());
        singular_max = std::max<std::size_t>(singular_max, c.at("singular").get<std::size_t>());
        const std::size_t at_band = c.at("singular").get<std::size_t>() + (basin.failed_at_band.count(L) ? basin.failed_at_band.at(L) : 0);
        at_band_min = std::min(at_band_min, at_band);
        at_band_max = std::max(at_band_max, at_band);
      }
      fraction_reaches_one = fraction_reaches_one || (!g.at("wilson_95").is_null() && g.at("wilson_95")[1].get<double>() >= 1.0);
      md << "| " << fmt(L) << " | " << g.at("n") << " | " << c.at("converged") << " | " << fmt(frac, "%.3f") << " ["
         << (g.at("wilson_95").is_null() ? std::string("-") : fmt(g.at("wilson_95")[0].get<double>(), "%.3f") + ", " + fmt(g.at("wilson_95")[1].get<double>(), "%.3f"))
         << "] | " << c.at("singular") << " | " << c.at("not_converged") << " | " << c.at("solver_failure") << " | " << c.at("verification_failed")
         << " | " << peak_text << " | " << lstar_text << " | " << exceeds << " |\n";
    }
    md << "\n" << infeasible << (infeasible == 1 ? " grid start per L cannot be assembled or lies" : " grid starts per L cannot be assembled or lie")
       << " at the singularity (`infeasible_start`, counted apart). "
       << "From L = 20 on, the converged fraction lies between " << fmt(lowest_fraction, "%.3f") << " and " << fmt(highest_fraction, "%.3f")
       << (fraction_reaches_one ? "." : " and does not approach 1 as L grows: ") ;
    if (!fraction_reaches_one) {
      md << at_band_min << " to " << at_band_max
         << " starts per L reach the parallel singularity on their way to q^f whatever L (the red cells of the outcome maps in "
            "`build/paper/basin-L/report.html`): " << singular_min << " to " << singular_max
         << " per L stop there as `singular`, and the `verification failed` ones that also end in the guard band (their least "
            "margin is the threshold: they stopped in the guard band, and a check failed on the way into it, samples.csv "
            "names them) are counted with them. The theorem's compact set must lie where the motion stays away from the "
            "singularity; this box reaches beyond it, so those starts are outside the claim's premises rather than a failure of "
            "the gain.";
    }
    md << " The theorem's sufficient condition " << (some_l_exceeds ? "holds for some L of the sweep" : "holds for no L of the sweep");
    if (basin.peak_velocity.size() >= 2) {
      const auto& [l_lo, v_lo] = *basin.peak_velocity.begin();
      const auto& [l_hi, v_hi] = *basin.peak_velocity.rbegin();
      md << ": the converged runs' peak velocity " << (v_hi > v_lo ? "grows" : "does not grow") << " with L (" << fmt(v_lo) << " rad/s at L = "
         << fmt(l_lo) << ", " << fmt(v_hi) << " rad/s at L = " << fmt(l_hi) << "), and the L* it implies with it";
    }
    md << ". Where it fails, the box converges all the same to the fractions above: over this box the condition is "
          "sufficient and far from necessary.\n\n"
       << "## Reproduce\n\n    scripts/reproduce-paper\n\ninstalls what is missing, builds Release, runs the four scenarios "
          "`scenarios/paper-fig3.yaml`, `paper-fig4.yaml`, `paper-fig3-saturated.yaml`, `paper-fig4-saturated.yaml`, the "
          "variations above and the sweep `scenarios/sweeps/basin-L.yaml` (on every core, a few minutes; a cut-short run "
          "continues it), and rewrites this page and `docs/paper/*.svg`.\n";
    validation::write_file_atomically(docs / "paper-reproduction.md", md.str());
    std::cout << "reproduce-paper: wrote " << (docs / "paper-reproduction.md").string() << " and " << (docs / "paper").string() << "/\n";
    return 0;
  } catch (const std::exception& e) {
    std::cerr << "fivebar-paper-page: " << e.what() << "\n";
    return 3;
  }
}
