/// fivebar-work-precision: the work-precision study and the growth runs
/// (bench/work_precision.hpp). Writes OUT/work-precision.csv, OUT/growth.csv
/// and one SVG diagram per scenario, OUT/work-precision-<scenario>.svg, and
/// prints a short table. scripts/bench runs it on a Release build.

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>

#include <CLI/CLI.hpp>

#include "bench/work_precision.hpp"
#include "report/figures.hpp"
#include "validation/output.hpp"

namespace fs = std::filesystem;
using namespace fivebar;

namespace {

/// Error against wall time, log-log, one line per configuration.
std::vector<report::FigureSpec> diagrams(const bench::Study& study) {
  std::vector<report::FigureSpec> specs;
  for (const bench::ReferenceInfo& ref : study.references) {
    report::FigureSpec f;
    f.id = "work-precision-" + ref.scenario;
    f.title = "Work-precision: " + ref.scenario;
    f.caption = "max |q' - q'_ref| against wall time per simulated second, one point per rtol; a configuration that "
                "stopped early at every rtol has no line (work-precision.csv gives its status)";
    f.xlabel = "wall time per simulated second [ms]";
    f.ylabel = "max error in q' [rad]";
    f.log_x = f.log_y = f.points = true;
    std::map<std::string, report::Series> by_config;
    const std::vector<bench::Config> configs = bench::all_configs();
    for (const bench::StudyRow& r : study.rows) {
      if (r.scenario != ref.scenario || !r.error || r.m.t_reached <= 0.0) continue;
      auto [it, fresh] = by_config.try_emplace(r.config.name);
      // one colour per configuration across all diagrams
      const auto colour = std::find_if(configs.begin(), configs.end(), [&](const bench::Config& c) { return c.name == r.config.name; }) -
                          configs.begin();
      if (fresh) it->second = {r.config.name, {}, {}, static_cast<int>(colour), !r.config.dae};
      it->second.x.push_back(r.m.wall_s * 1e3 / r.m.t_reached);
      it->second.y.push_back(*r.error);
    }
    for (auto& [name, series] : by_config) f.series.push_back(std::move(series));
    specs.push_back(std::move(f));
  }
  return specs;
}

void print_table(const bench::Study& study, double rtol) {
  std::printf("\nrtol %g (atol = rtol / 100)\n%-11s %-27s %14s %12s %9s %9s\n", rtol, "scenario", "config", "status", "error [rad]",
              "ms/sim-s", "steps");
  for (const bench::StudyRow& r : study.rows) {
    if (r.rtol != rtol) continue;
    const double per = r.m.t_reached > 0 ? r.m.wall_s * 1e3 / r.m.t_reached : 0.0;
    char error[32] = "-";
    if (r.error) std::snprintf(error, sizeof error, "%.2e", *r.error);
    std::printf("%-11s %-27s %14s %12s %9.3f %9ld\n", r.scenario.c_str(), r.config.name.c_str(), r.m.status.c_str(), error, per,
                r.m.steps);
  }
  for (const bench::ReferenceInfo& ref : study.references) {
    char check[32] = "-";
    if (ref.cross_check) std::snprintf(check, sizeof check, "%.2e", *ref.cross_check);
    std::printf("reference %s: ggl at 1e-12 %s; against rosenbrock4 at 1e-12: %s rad\n", ref.scenario.c_str(), ref.status.c_str(), check);
  }
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fivebar-work-precision: cost and accuracy of every plant configuration"};
  bench::StudyOptions o;
  std::string out = "bench/results";
  bool growth = true;
  app.add_option("--out", out, "output directory")->capture_default_str();
  app.add_option("--scenario-dir", o.scenario_dir, "where the scenario files are")->capture_default_str();
  app.add_option("--scenarios", o.scenarios, "free_fall, pd_move, paper_L20, paper_L800")->delimiter(',');
  app.add_option("--rtols", o.rtols, "relative tolerances (atol = rtol / 100)")->delimiter(',');
  app.add_option("--repeats", o.repeats, "runs per point; the median wall time is reported")->capture_default_str()->check(CLI::Range(1, 100));
  app.add_flag("!--no-growth", growth, "skip the growth runs (t_end and L)");
  CLI11_PARSE(app, argc, argv);
  o.verbose = true;
  try {
    fs::create_directories(out);
    const bench::Study study = bench::run_study(o);
    validation::write_file_atomically(fs::path(out) / "work-precision.csv", bench::study_csv(study));
    const report::DrawResult drawn = report::draw_figures(diagrams(study));
    if (!drawn.notice.empty()) std::cerr << "work-precision: no diagrams: " << drawn.notice << "\n";
    for (const report::Figure& f : drawn.figures) {
      validation::write_file_atomically(fs::path(out) / (f.spec.id + ".svg"), "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n" + f.svg + "\n");
    }
    if (growth) validation::write_file_atomically(fs::path(out) / "growth.csv", bench::growth_csv(bench::run_growth(o)));
    print_table(study, o.rtols.size() > 2 ? o.rtols[2] : o.rtols.front());
    std::cout << "work-precision: wrote " << out << "/work-precision.csv" << (growth ? ", growth.csv" : "") << " and the diagrams\n";
  } catch (const std::exception& e) {
    std::cerr << "fivebar-work-precision: " << e.what() << "\n";
    return 2;
  }
  return 0;
}
