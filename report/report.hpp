#pragma once
/// report.html: one self-contained page per run (docs/report.md). Verdict
/// first, then the scenario, the metrics of both plants side by side with
/// their thresholds, the figures, the linkage animation and the solver
/// statistics. Made from the run's files alone (report/run_files.hpp).

#include <filesystem>
#include <functional>
#include <string>

#include "report/figures.hpp"
#include "report/run_files.hpp"

namespace fivebar::report {

/// The page as text: polyglot HTML5 (also well-formed XML), no external
/// resources. One figure element per spec; a spec that `figures` lacks is
/// shown as missing, with the notice.
std::string render_report(const RunFiles& run, const std::vector<FigureSpec>& specs, const DrawResult& figures);

/// What the run pages share at the end: the specs drawn (draw_figures), the
/// page rendered from them, dir/report.html written through a temporary
/// file; returns its path. A summary entry missing or of the wrong type
/// (nlohmann::json's exception) and a RunFilesError come out as
/// RunFilesError naming dir.
std::filesystem::path write_run_page(const std::filesystem::path& dir, const std::function<std::vector<FigureSpec>()>& specs,
                                     const std::function<std::string(const std::vector<FigureSpec>&, const DrawResult&)>& render,
                                     const std::string& gnuplot);

/// Reads the run in dir, draws its figures and writes dir/report.html
/// (through a temporary file). Returns the page's path. Throws
/// RunFilesError when dir holds no readable run.
std::filesystem::path write_report(const std::filesystem::path& dir, const std::string& gnuplot = gnuplot_command());

}  // namespace fivebar::report
