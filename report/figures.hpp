#pragma once
/// The report's figures: the series to draw, chosen from a run's files, and
/// their drawing by gnuplot into SVG (docs/report.md).
///
/// figure_specs() decides what is drawn (pure data, tested on its own);
/// draw_figures() hands the specs to gnuplot and collects the SVG text.
/// Without gnuplot the figures are absent and `notice` says why; the
/// report then shows its tables alone.

#include <atomic>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <sys/types.h>

#include "report/run_files.hpp"

namespace fivebar::report {

struct Series {
  /// legend text (gnuplot enhanced syntax: q_1 sets a subscript)
  std::string label;
  std::vector<double> x;
  std::vector<double> y;
  /// 0-based colour index; the same index is the same colour across figures
  int colour = 0;
  bool dashed = false;
};

/// A horizontal reference line: a check's threshold or a torque limit.
struct Level {
  std::string label;
  double y = 0.0;
};

struct FigureSpec {
  /// element id in the page, also the file name stem ("angles")
  std::string id;
  std::string title;
  /// one or two sentences under the figure: what to look for
  std::string caption;
  std::string ylabel;
  bool log_y = false;
  std::vector<Series> series;
  std::vector<Level> levels;
  std::string xlabel = "t [s]";
  bool log_x = false;
  /// mark each point (for a few points per series, as in a work-precision diagram)
  bool points = false;
  /// draw only values at t >= this in the y range (the rest clipped): a
  /// transient at the start, shown in its own start-of-run figure, would
  /// flatten the rest of the run
  double y_range_from_t = -INFINITY;
};

/// The rows with t <= t_max of the series (t, y), thinned to at most about
/// max_points (an even stride, the last row always kept).
Series make_series(std::string label, const std::vector<double>& t, const std::vector<double>& y, int colour, bool dashed,
                   std::size_t max_points, double t_max = INFINITY);

/// The figures a run's files support: joint angles of both models, their
/// difference (log), constraint drift (log), torques (with limits), the
/// observer's velocity estimates (compensator runs only) and the energy
/// balance of both plants. Series longer than max_points are thinned to an
/// even stride (the last row always kept). On a log axis, draw_figures
/// leaves a gap where a value is <= 0.
std::vector<FigureSpec> figure_specs(const RunFiles& run, std::size_t max_points = 1500);

/// The y range a figure is drawn with: every series value and every limit
/// (Level) inside, with a margin of 8 % of the span on a linear axis and a
/// decade on a log one, so that no limit lies on the frame. Empty when
/// nothing can be drawn (no values; on a log axis, none > 0).
std::optional<std::pair<double, double>> y_extent(const FigureSpec& f);

struct Figure {
  FigureSpec spec;
  /// the SVG element, ready to inline: XML prologue removed, ids prefixed
  /// with the figure id so several figures share one page
  std::string svg;
};

struct DrawResult {
  std::vector<Figure> figures;
  /// empty when every figure was drawn; otherwise what went wrong
  /// ("gnuplot not found: ..."), shown in the report
  std::string notice;
};

/// The pid of the gnuplot process draw_figures is waiting for (0: none), so
/// that a signal handler can end it (kill is async-signal-safe).
std::atomic<pid_t>& drawing_child();

/// The gnuplot command: $FIVEBAR_GNUPLOT when set, otherwise "gnuplot"
/// looked up on PATH.
std::string gnuplot_command();

/// Draws every spec with one gnuplot run (in a scratch directory that is
/// removed afterwards). Never throws for a missing or failing gnuplot: the
/// result's notice carries the reason and figures stays empty.
DrawResult draw_figures(const std::vector<FigureSpec>& specs, const std::string& gnuplot = gnuplot_command());

/// A run page's figures section: <section id="figures">, the drawing's
/// notice if any, then per spec <figure id="fig-ID"> with its title, the
/// SVG (or a notice saying why it is missing) and its caption.
std::string figure_section(const std::vector<FigureSpec>& specs, const DrawResult& figures);

}  // namespace fivebar::report
