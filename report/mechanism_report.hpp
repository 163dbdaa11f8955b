#pragma once
/// report.html of a mechanism run (`fivebar mechanism FILE --t-end T --out
/// DIR`, docs/mechanisms.md): the verdict and its checks, the mechanism's
/// coordinates, the plants' ends, the figures (coordinates of both plants,
/// their difference, closure drift, energy, inputs) and the linkage drawn
/// from its bodies' points and animated over the run. Made from the run's
/// files alone: summary.json, dae.csv, ode.csv and linkage.json.

#include <filesystem>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "report/figures.hpp"
#include "report/run_files.hpp"

namespace fivebar::report {

struct MechanismRunFiles {
  std::filesystem::path dir;
  nlohmann::json summary;
  Table dae;
  Table ode;
  /// linkage.json: {plant, bodies: [{name, points}], ground: [[x, y]...],
  /// frames: [[t, x, y, x, y, ...]...]}, the bodies' points in body order
  nlohmann::json drawing;
};

/// True when dir's summary.json is a mechanism run's (its "kind").
bool is_mechanism_run(const std::filesystem::path& dir);

/// Reads the run in dir (each CSV thinned to about kReportRows rows).
/// Throws RunFilesError naming the file that is missing or malformed.
MechanismRunFiles read_mechanism_run(const std::filesystem::path& dir);

/// The figures the run's files support (pure data: tested on its own).
std::vector<FigureSpec> mechanism_figure_specs(const MechanismRunFiles& run, std::size_t max_points = 1500);

/// The page as text: polyglot HTML5, no external resources.
std::string render_mechanism_report(const MechanismRunFiles& run, const std::vector<FigureSpec>& specs, const DrawResult& figures);

/// Reads the run in dir, draws its figures and writes dir/report.html
/// (through a temporary file). Returns the page's path.
std::filesystem::path write_mechanism_report(const std::filesystem::path& dir, const std::string& gnuplot = gnuplot_command());

}  // namespace fivebar::report
