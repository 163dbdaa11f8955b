#include "report/sweep_report.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <vector>

#include <nlohmann/json.hpp>

#include "report/text.hpp"
#include "validation/run_directory.hpp"
#include "validation/sweep.hpp"
#include "validation/sweep_run.hpp"

namespace fivebar::report {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

/// The columns of a sample the page reads.
struct Sample {
  std::size_t index = 0;
  std::vector<double> axes;  ///< in the order of the sweep's axis columns
  std::string outcome;
  std::optional<double> settling, final_error, peak_torque, min_margin;
  std::string failed_checks;  ///< as samples.csv gives them, ';'-separated
};

std::optional<double> cell(const std::string& s) {
  if (s.empty()) return std::nullopt;
  return std::stod(s);
}

std::string num(double v, const char* f = "%.3g") { return format_number(v, f); }

/// A colour ramp for a value in [0, 1] (dark blue to yellow, monotone in
/// lightness, readable in grey).
std::string ramp(double u) {
  u = std::clamp(u, 0.0, 1.0);
  const double stops[5][3] = {{68, 1, 84}, {59, 82, 139}, {33, 145, 140}, {94, 201, 98}, {253, 231, 37}};
  const double x = u * 4.0;
  const int i = std::min(3, static_cast<int>(x));
  const double f = x - i;
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", static_cast<int>(std::lround(stops[i][0] + f * (stops[i + 1][0] - stops[i][0]))),
                static_cast<int>(std::lround(stops[i][1] + f * (stops[i + 1][1] - stops[i][1]))),
                static_cast<int>(std::lround(stops[i][2] + f * (stops[i + 1][2] - stops[i][2]))));
  return buf;
}

class Page {
 public:
  explicit Page(const fs::path& dir) : dir_(dir) {
    description_ = validation::read_sweep_json(dir / "sweep.json");
    summary_ = validation::read_sweep_json(dir / "summary.json");
    const json& sweep = description_.at("sweep");
    for (const json& g : sweep.at("grid")) {
      grid_.push_back(g.at("path").get<std::string>());
      grid_values_.push_back(g.at("values").get<std::vector<double>>());
    }
    for (const json& r : sweep.at("random")) random_.push_back(r.at("path").get<std::string>());
    for (const json& g : sweep.at("group_by")) group_by_.push_back(g.get<std::string>());
  }

  std::string render() {
    const json& sweep = description_.at("sweep");
    const std::string name = sweep.at("name").get<std::string>();
    o_ << "<!DOCTYPE html>\n<html xmlns=\"http://www.w3.org/1999/xhtml\" lang=\"en\">\n<head>\n<meta charset=\"utf-8\"/>\n"
       << "<title>fivebar sweep: " << escape_xml(name) << "</title>\n<style>\n"
       << "body{font-family:'Liberation Sans',Arial,sans-serif;max-width:1040px;margin:1.5em auto;padding:0 1em;color:#222}\n"
       << "h2{border-bottom:1px solid #ccc;padding-bottom:.2em;margin-top:1.6em}\n"
       << "table{border-collapse:collapse;margin:.5em 0;font-size:.85em}td,th{border:1px solid #ccc;padding:.2em .45em;text-align:left}\n"
       << "th{background:#f4f4f4}td.num{text-align:right;font-variant-numeric:tabular-nums}\n"
       << ".verdict{padding:1em 1.2em;border-radius:6px;border:2px solid}.pass{background:#e8f5e9;border-color:#2e7d32}\n"
       << ".fail{background:#ffebee;border-color:#c62828}.incomplete{background:#fff3e0;border-color:#ef6c00}\n"
       << "figure{margin:1.2em 0}figcaption{color:#444;font-size:.92em}svg text{font-size:11px}\n"
       << "</style>\n</head>\n<body>\n";
    header(name);
    groups_table();
    legend();
    for (const json& g : summary_.at("groups")) group_section(g);
    fraction_figure();
    histograms();
    worst_table();
    o_ << "</body>\n</html>\n";
    return o_.str();
  }

 private:
  /// Calls f with every sample of samples.csv, read as a stream: the page
  /// keeps aggregates (cells, bins, the 20 worst), never all the samples.
  template <typename F>
  void each_sample(F&& f) const {
    std::ifstream in(dir_ / "samples.csv");
    if (!in) throw validation::SweepError((dir_ / "samples.csv").string() + ": cannot open it for the report");
    std::string line;
    std::getline(in, line);
    const std::vector<std::string> columns = validation::split_csv_row(line);
    auto col = [&](const std::string& n) { return validation::csv_column(columns, n); };
    const std::size_t outcome = col("outcome"), settle = col("settling_time"), fe = col("final_error"), torque = col("peak_torque"),
                      margin = col("min_margin"), failed = col("failed_checks");
    const std::size_t first_axis = 4, n_axes = grid_.size() + random_.size();
    Sample s;
    while (std::getline(in, line)) {
      const std::vector<std::string> c = validation::split_csv_row(line);
      if (c.size() != columns.size()) throw validation::SweepError((dir_ / "samples.csv").string() + ": a row of the wrong width");
      s.index = static_cast<std::size_t>(std::stoull(c[0]));
      s.axes.clear();
      for (std::size_t k = 0; k < n_axes; ++k) s.axes.push_back(std::stod(c[first_axis + k]));
      s.outcome = c[outcome];
      s.settling = cell(c[settle]), s.final_error = cell(c[fe]), s.peak_torque = cell(c[torque]), s.min_margin = cell(c[margin]);
      s.failed_checks = c[failed];
      f(s);
    }
  }

  std::size_t axis_index(const std::string& path) const {
    return static_cast<std::size_t>(std::find(grid_.begin(), grid_.end(), path) - grid_.begin());
  }

  bool in_group(const Sample& s, const json& key) const {
    for (const auto& [path, value] : key.items()) {
      if (s.axes[axis_index(path)] != value.get<double>()) return false;
    }
    return true;
  }

  void header(const std::string& name) {
    const bool complete = summary_.at("complete").get<bool>();
    const std::string verdict = summary_.at("simulation_verdict").get<std::string>();
    const std::string cls = !complete ? "incomplete" : verdict == "fail" ? "fail" : "pass";
    o_ << "<header id=\"verdict\" class=\"verdict " << cls << "\">\n<h1>Sweep " << escape_xml(name) << "</h1>\n<p>"
       << summary_.at("samples_done").get<std::size_t>() << " of " << summary_.at("samples_total").get<std::size_t>() << " samples"
       << (complete ? "" : " (incomplete: the same command with --resume continues)") << "; simulation verdict of every sample: <b>"
       << escape_xml(verdict) << "</b>";
    if (verdict == "fail") o_ << " (the verification_failed samples cannot be trusted)";
    o_ << ".</p>\n<p>Sweep file " << escape_xml(description_.at("sweep").at("source").get<std::string>()) << ", base "
       << escape_xml(description_.at("sweep").at("base").get<std::string>()) << ", plants "
       << escape_xml(description_.at("sweep").at("plants").get<std::string>()) << ", fingerprint "
       << escape_xml(description_.at("fingerprint").get<std::string>()) << ".</p>\n</header>\n";
  }

  static std::string key_text(const json& key) {
    std::string out;
    for (const auto& [path, value] : key.items()) out += (out.empty() ? "" : ", ") + path + " = " + num(value.get<double>(), "%.6g");
    return out.empty() ? "all samples" : out;
  }

  void groups_table() {
    o_ << "<h2>Groups</h2>\n<table id=\"group-table\">\n<tr><th>group</th><th>n judged</th>";
    for (const validation::Outcome oc : validation::kOutcomes) o_ << "<th>" << validation::to_string(oc) << "</th>";
    o_ << "<th>converged fraction</th><th>standard error</th><th>95 % Wilson interval</th><th>failure bound (none failed)</th></tr>\n";
    for (const json& g : summary_.at("groups")) {
      o_ << "<tr><td>" << escape_xml(key_text(g.at("key"))) << "</td><td class=\"num\">" << g.at("n").get<std::size_t>() << "</td>";
      for (const validation::Outcome oc : validation::kOutcomes) {
        o_ << "<td class=\"num\">" << g.at("counts").at(validation::to_string(oc)).get<std::size_t>() << "</td>";
      }
      if (g.at("converged_fraction").is_null()) {
        o_ << "<td>-</td><td>-</td><td>-</td><td>-</td></tr>\n";
        continue;
      }
      o_ << "<td class=\"num\">" << num(g.at("converged_fraction").get<double>(), "%.4g") << "</td><td class=\"num\">"
         << num(g.at("standard_error").get<double>(), "%.2g") << "</td><td class=\"num\">[" << num(g.at("wilson_95")[0].get<double>(), "%.4g")
         << ", " << num(g.at("wilson_95")[1].get<double>(), "%.4g") << "]</td><td class=\"num\">"
         << (g.at("failure_upper_95").is_null() ? std::string("-") : "&lt; " + num(g.at("failure_upper_95").get<double>(), "%.3g"))
         << "</td></tr>\n";
    }
    o_ << "</table>\n<p>n counts every sample but the infeasible starts; the Wilson interval is the 95 % score interval of the "
          "converged fraction; the failure bound is 3 / n, given when no judged sample failed (docs/sweeps.md).</p>\n";
  }

  void legend() {
    o_ << "<p id=\"outcome-legend\">Outcomes: ";
    for (const validation::Outcome oc : validation::kOutcomes) {
      const std::string n = validation::to_string(oc);
      o_ << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"12\" height=\"12\"><rect width=\"12\" height=\"12\" fill=\""
         << outcome_colour(n) << "\"/></svg> " << n << " &#160; ";
    }
    o_ << "</p>\n";
  }

  /// The two grid axes a map is drawn over: the first two that are not
  /// group axes (the groups are the maps).
  std::vector<std::size_t> map_axes() const {
    std::vector<std::size_t> out;
    for (std::size_t k = 0; k < grid_.size() && out.size() < 2; ++k) {
      if (std::find(group_by_.begin(), group_by_.end(), grid_[k]) == group_by_.end()) out.push_back(k);
    }
    return out;
  }

  void group_section(const json& g) {
    const std::vector<std::size_t> axes = map_axes();
    if (axes.size() < 2) return;
    const std::size_t ax = axes[0], ay = axes[1];
    const std::vector<double>& xs = grid_values_[ax];
    const std::vector<double>& ys = grid_values_[ay];
    // per cell: outcome counts and the converged samples' settling times
    std::map<std::pair<std::size_t, std::size_t>, std::map<std::string, std::size_t>> counts;
    std::map<std::pair<std::size_t, std::size_t>, std::pair<double, std::size_t>> settle;
    double t_max = 0.0;
    each_sample([&](const Sample& s) {
      if (!in_group(s, g.at("key"))) return;
      const std::size_t i = static_cast<std::size_t>(std::find(xs.begin(), xs.end(), s.axes[ax]) - xs.begin());
      const std::size_t j = static_cast<std::size_t>(std::find(ys.begin(), ys.end(), s.axes[ay]) - ys.begin());
      counts[{i, j}][s.outcome]++;
      if (s.outcome == "converged" && s.settling) {
        auto& [sum, n] = settle[{i, j}];
        sum += *s.settling, ++n;
        t_max = std::max(t_max, *s.settling);
      }
    });
    const std::string id = "group-" + std::to_string(group_id_++);
    const double cw = std::max(4.0, std::min(24.0, 420.0 / static_cast<double>(xs.size())));
    const double ch = std::max(4.0, std::min(24.0, 420.0 / static_cast<double>(ys.size())));
    const double left = 60, top = 10, w = cw * static_cast<double>(xs.size()), h = ch * static_cast<double>(ys.size());
    auto frame = [&](const std::string& fig_id, const std::string& title) {
      o_ << "<figure id=\"" << fig_id << "\">\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(left + w + 20, "%.0f")
         << "\" height=\"" << num(top + h + 45, "%.0f") << "\" data-title=\"" << escape_xml(title) << "\">\n";
    };
    auto axes_text = [&]() {
      o_ << "<text x=\"" << num(left, "%.1f") << "\" y=\"" << num(top + h + 14, "%.1f") << "\">" << num(xs.front(), "%.4g") << "</text>"
         << "<text x=\"" << num(left + w, "%.1f") << "\" y=\"" << num(top + h + 14, "%.1f") << "\" text-anchor=\"end\">" << num(xs.back(), "%.4g")
         << "</text><text x=\"" << num(left + w / 2, "%.1f") << "\" y=\"" << num(top + h + 32, "%.1f") << "\" text-anchor=\"middle\">"
         << escape_xml(grid_[ax]) << "</text>\n<text x=\"" << num(left - 4, "%.1f") << "\" y=\"" << num(top + h, "%.1f")
         << "\" text-anchor=\"end\">" << num(ys.front(), "%.4g") << "</text><text x=\"" << num(left - 4, "%.1f") << "\" y=\""
         << num(top + 10, "%.1f") << "\" text-anchor=\"end\">" << num(ys.back(), "%.4g") << "</text><text x=\"12\" y=\""
         << num(top + h / 2, "%.1f") << "\" transform=\"rotate(-90 12 " << num(top + h / 2, "%.1f") << ")\" text-anchor=\"middle\">"
         << escape_xml(grid_[ay]) << "</text>\n";
    };
    auto rect = [&](std::size_t i, std::size_t j, const std::string& fill, const std::string& cls) {
      o_ << "<rect class=\"" << cls << "\" x=\"" << num(left + cw * static_cast<double>(i), "%.2f") << "\" y=\""
         << num(top + h - ch * static_cast<double>(j + 1), "%.2f") << "\" width=\"" << num(cw, "%.2f") << "\" height=\"" << num(ch, "%.2f")
         << "\" fill=\"" << fill << "\"/>";
    };
    o_ << "<h2>" << escape_xml(key_text(g.at("key"))) << "</h2>\n";
    frame(id + "-outcomes", "outcomes");
    for (const auto& [ij, c] : counts) {
      // the cell's most frequent outcome (one sample per cell without random axes)
      const auto top_outcome = std::max_element(c.begin(), c.end(), [](const auto& a, const auto& b) { return a.second < b.second; });
      rect(ij.first, ij.second, outcome_colour(top_outcome->first), "outcome " + top_outcome->first);
    }
    axes_text();
    o_ << "</svg>\n<figcaption>The outcome of each start over " << escape_xml(grid_[ax]) << " and " << escape_xml(grid_[ay])
       << " (the most frequent one where a cell has several samples); colours as in the legend above; a blank cell has no sample on "
          "disk yet.</figcaption>\n</figure>\n";
    frame(id + "-settling", "settling time");
    for (const auto& [ij, c] : counts) {
      const auto it = settle.find(ij);
      if (it == settle.end()) rect(ij.first, ij.second, "#dddddd", "settle none");
      else rect(ij.first, ij.second, ramp(t_max > 0 ? it->second.first / static_cast<double>(it->second.second) / t_max : 0.0), "settle");
    }
    axes_text();
    o_ << "</svg>\n<figcaption>Settling time of the converged samples (mean per cell), dark blue 0 s to yellow "
       << num(t_max, "%.3g") << " s; grey: no converged sample.</figcaption>\n</figure>\n";
  }

  void fraction_figure() {
    if (group_by_.size() != 1) return;
    const json& groups = summary_.at("groups");
    std::vector<std::array<double, 4>> pts;  // x, S, low, high
    for (const json& g : groups) {
      if (g.at("converged_fraction").is_null()) continue;
      pts.push_back({g.at("key").at(group_by_[0]).get<double>(), g.at("converged_fraction").get<double>(), g.at("wilson_95")[0].get<double>(),
                     g.at("wilson_95")[1].get<double>()});
    }
    if (pts.empty()) return;
    const bool log_x = std::all_of(pts.begin(), pts.end(), [](const auto& p) { return p[0] > 0; }) && pts.back()[0] / pts.front()[0] > 20;
    auto fx = [&](double x) { return log_x ? std::log10(x) : x; };
    const double x0 = fx(pts.front()[0]), x1 = fx(pts.back()[0]);
    const double left = 60, top = 10, w = 480, h = 220;
    auto px = [&](double x) { return left + (x1 > x0 ? (fx(x) - x0) / (x1 - x0) : 0.5) * w; };
    auto py = [&](double y) { return top + (1.0 - y) * h; };
    o_ << "<h2>Converged fraction against " << escape_xml(group_by_[0]) << "</h2>\n<figure id=\"fraction\">\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\""
       << num(left + w + 30, "%.0f") << "\" height=\"" << num(top + h + 45, "%.0f") << "\">\n<rect x=\"" << num(left, "%.0f") << "\" y=\""
       << num(top, "%.0f") << "\" width=\"" << num(w, "%.0f") << "\" height=\"" << num(h, "%.0f") << "\" fill=\"none\" stroke=\"#999\"/>\n";
    for (const double y : {0.0, 0.5, 1.0}) {
      o_ << "<text x=\"" << num(left - 4, "%.1f") << "\" y=\"" << num(py(y) + 4, "%.1f") << "\" text-anchor=\"end\">" << num(y, "%.2g") << "</text>";
    }
    for (const auto& p : pts) {
      o_ << "<line class=\"interval\" x1=\"" << num(px(p[0]), "%.2f") << "\" x2=\"" << num(px(p[0]), "%.2f") << "\" y1=\"" << num(py(p[2]), "%.2f")
         << "\" y2=\"" << num(py(p[3]), "%.2f") << "\" stroke=\"#333\"/><circle class=\"fraction\" cx=\"" << num(px(p[0]), "%.2f") << "\" cy=\""
         << num(py(p[1]), "%.2f") << "\" r=\"4\" fill=\"#2a9d4b\"/><text x=\"" << num(px(p[0]), "%.2f") << "\" y=\"" << num(top + h + 14, "%.1f")
         << "\" text-anchor=\"middle\">" << num(p[0], "%.4g") << "</text>\n";
    }
    o_ << "<text x=\"" << num(left + w / 2, "%.1f") << "\" y=\"" << num(top + h + 34, "%.1f") << "\" text-anchor=\"middle\">"
       << escape_xml(group_by_[0]) << (log_x ? " (log scale)" : "") << "</text>\n</svg>\n<figcaption>The converged fraction of each group "
       << "(dots) with its 95 % Wilson interval (bars).</figcaption>\n</figure>\n";
  }

  void histograms() {
    if (random_.empty()) return;
    o_ << "<h2>Random axes: converged and failed samples</h2>\n";
    for (std::size_t r = 0; r < random_.size(); ++r) {
      const std::size_t k = grid_.size() + r;
      double lo = INFINITY, hi = -INFINITY;
      each_sample([&](const Sample& s) { lo = std::min(lo, s.axes[k]), hi = std::max(hi, s.axes[k]); });
      if (!(hi > lo)) continue;
      constexpr int kBins = 20;
      std::vector<std::size_t> good(kBins, 0), bad(kBins, 0);
      each_sample([&](const Sample& s) {
        if (s.outcome == "infeasible_start") return;
        const int b = std::min(kBins - 1, static_cast<int>((s.axes[k] - lo) / (hi - lo) * kBins));
        (s.outcome == "converged" ? good : bad)[static_cast<std::size_t>(b)]++;
      });
      const std::size_t peak = std::max(*std::max_element(good.begin(), good.end()), *std::max_element(bad.begin(), bad.end()));
      const double left = 50, top = 10, w = 400, h = 120, bw = w / kBins;
      o_ << "<figure id=\"histogram-" << r << "\">\n<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << num(left + w + 20, "%.0f")
         << "\" height=\"" << num(top + h + 40, "%.0f") << "\">\n";
      for (int b = 0; b < kBins; ++b) {
        const auto ub = static_cast<std::size_t>(b);
        const double hg = peak ? h * static_cast<double>(good[ub]) / static_cast<double>(peak) : 0.0;
        const double hb = peak ? h * static_cast<double>(bad[ub]) / static_cast<double>(peak) : 0.0;
        o_ << "<rect class=\"bin converged\" x=\"" << num(left + bw * b, "%.2f") << "\" y=\"" << num(top + h - hg, "%.2f") << "\" width=\""
           << num(bw / 2, "%.2f") << "\" height=\"" << num(hg, "%.2f") << "\" fill=\"" << outcome_colour("converged") << "\"/><rect class=\"bin failed\" x=\""
           << num(left + bw * b + bw / 2, "%.2f") << "\" y=\"" << num(top + h - hb, "%.2f") << "\" width=\"" << num(bw / 2, "%.2f")
           << "\" height=\"" << num(hb, "%.2f") << "\" fill=\"" << outcome_colour("not_converged") << "\"/>";
      }
      o_ << "\n<text x=\"" << num(left, "%.0f") << "\" y=\"" << num(top + h + 14, "%.0f") << "\">" << num(lo, "%.4g") << "</text><text x=\""
         << num(left + w, "%.0f") << "\" y=\"" << num(top + h + 14, "%.0f") << "\" text-anchor=\"end\">" << num(hi, "%.4g") << "</text><text x=\""
         << num(left + w / 2, "%.0f") << "\" y=\"" << num(top + h + 32, "%.0f") << "\" text-anchor=\"middle\">" << escape_xml(random_[r])
         << "</text>\n</svg>\n<figcaption>Samples per bin of " << escape_xml(random_[r]) << ": converged (green, left of each pair) and "
         << "every other judged outcome (orange, right); " << peak << " samples at the tallest bar.</figcaption>\n</figure>\n";
    }
  }

  void worst_table() {
    // the judged samples that did not converge first (largest final error
    // first), then the slowest converged ones
    auto worse = [](const Sample& a, const Sample& b) {
      const bool fa = a.outcome != "converged", fb = b.outcome != "converged";
      if (fa != fb) return fa;
      if (fa) return a.final_error.value_or(INFINITY) > b.final_error.value_or(INFINITY);
      return a.settling.value_or(0) > b.settling.value_or(0);
    };
    std::vector<Sample> order;  // the 20 worst so far, worst first
    each_sample([&](const Sample& s) {
      if (s.outcome == "infeasible_start") return;
      if (order.size() == 20 && !worse(s, order.back())) return;
      order.insert(std::upper_bound(order.begin(), order.end(), s, worse), s);
      if (order.size() > 20) order.pop_back();
    });
    o_ << "<h2>The worst samples</h2>\n<table id=\"worst-table\">\n<tr><th>index</th>";
    for (const std::string& a : grid_) o_ << "<th>" << escape_xml(a) << "</th>";
    for (const std::string& a : random_) o_ << "<th>" << escape_xml(a) << "</th>";
    // a linkage's coordinates and inputs may be prismatic: metres and newtons
    const bool linkage = description_.at("sweep").value("base_kind", std::string()) == "linkage";
    o_ << "<th>outcome</th><th>final error " << (linkage ? "[rad or m]" : "[rad]") << "</th><th>settling [s]</th><th>"
       << (linkage ? "peak input [N m or N]" : "peak torque [N m]") << "</th><th>least margin</th><th>failed checks</th></tr>\n";
    auto opt = [](const std::optional<double>& v) { return v ? num(*v) : std::string("-"); };
    for (const Sample& s : order) {
      o_ << "<tr><td class=\"num\">" << s.index << "</td>";
      for (const double v : s.axes) o_ << "<td class=\"num\">" << num(v, "%.6g") << "</td>";
      o_ << "<td>" << escape_xml(s.outcome) << "</td><td class=\"num\">" << opt(s.final_error) << "</td><td class=\"num\">" << opt(s.settling)
         << "</td><td class=\"num\">" << opt(s.peak_torque) << "</td><td class=\"num\">" << opt(s.min_margin) << "</td><td>"
         << (s.failed_checks.empty() ? std::string("-") : escape_xml(s.failed_checks)) << "</td></tr>\n";
    }
    o_ << "</table>\n<p>Any of them as a scenario of its own: <code>fivebar sweep extract "
       << escape_xml(description_.at("sweep").at("source").get<std::string>()) << " --sample INDEX</code>, then "
       << "<code>fivebar validate</code> on it.</p>\n";
  }

  fs::path dir_;
  json description_, summary_;
  std::vector<std::string> grid_, random_, group_by_;
  std::vector<std::vector<double>> grid_values_;
  std::ostringstream o_;
  int group_id_ = 0;
};

}  // namespace

std::string outcome_colour(const std::string& outcome) {
  if (outcome == "converged") return "#2a9d4b";
  if (outcome == "not_converged") return "#e69f00";
  if (outcome == "singular") return "#d62728";
  if (outcome == "solver_failure") return "#7b3294";
  if (outcome == "verification_failed") return "#222222";
  return "#bbbbbb";  // infeasible_start
}

std::string render_sweep_report(const fs::path& dir) { return Page(dir).render(); }

fs::path write_sweep_report(const fs::path& dir) {
  const fs::path page = dir / "report.html";
  validation::write_file_atomically(page, render_sweep_report(dir));
  return page;
}

}  // namespace fivebar::report
