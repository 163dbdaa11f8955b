#pragma once
/// report.html of a sweep directory (docs/sweeps.md, "The report"): the
/// summary's groups as a table, per group a map of outcomes and one of the
/// settling time over two grid axes, the converged fraction against the
/// group axis with its Wilson interval, histograms of the random axes for
/// converged and failed samples, and the worst samples. Self-contained
/// XHTML with inline SVG drawn here (no gnuplot needed). samples.csv is
/// read as a stream, a pass per part: memory follows the grid, not the
/// sample count.

#include <filesystem>
#include <string>

namespace fivebar::report {

/// The page for the sweep in dir (sweep.json, samples.csv, summary.json).
/// Throws validation::SweepError when the files are missing or malformed.
std::string render_sweep_report(const std::filesystem::path& dir);

/// Writes dir/report.html (atomically) and returns its path.
std::filesystem::path write_sweep_report(const std::filesystem::path& dir);

/// The colour of an outcome in every map and legend ("#rrggbb").
std::string outcome_colour(const std::string& outcome);

}  // namespace fivebar::report
