#include "report/figures.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <numbers>
#include <sstream>

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include "report/text.hpp"

extern char** environ;

namespace fivebar::report {
namespace {

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

/// Every stride-th index of n, and always the last one.
std::vector<std::size_t> thinned(std::size_t n, std::size_t max_points) {
  std::vector<std::size_t> idx;
  if (n == 0) return idx;
  const std::size_t stride = max_points == 0 ? 1 : (n + max_points - 1) / max_points;
  for (std::size_t k = 0; k < n; k += stride) idx.push_back(k);
  if (idx.back() != n - 1) idx.push_back(n - 1);
  return idx;
}

}  // namespace

Series make_series(std::string label, const std::vector<double>& t, const std::vector<double>& y, int colour, bool dashed,
                   std::size_t max_points, double t_max) {
  Series s{std::move(label), {}, {}, colour, dashed};
  std::size_t n = std::min(t.size(), y.size());
  while (n > 0 && t[n - 1] > t_max) --n;
  for (std::size_t k : thinned(n, max_points)) {
    s.x.push_back(t[k]);
    s.y.push_back(y[k]);
  }
  return s;
}

namespace {

/// "set yrange [lo:hi]" of y_extent, or "set autoscale y" when it has none.
std::string y_range(const FigureSpec& f) {
  const std::optional<std::pair<double, double>> e = y_extent(f);
  if (!e) return "set autoscale y";
  std::ostringstream os;
  os.precision(17);
  os << "set yrange [" << e->first << ":" << e->second << "]";
  return os.str();
}

}  // namespace

std::optional<std::pair<double, double>> y_extent(const FigureSpec& f) {
  double lo = INFINITY, hi = -INFINITY;
  auto take = [&](double y) {
    if (!std::isfinite(y) || (f.log_y && !(y > 0.0))) return;
    lo = std::min(lo, y), hi = std::max(hi, y);
  };
  for (const Series& s : f.series) {
    for (std::size_t k = 0; k < s.y.size(); ++k) {
      if (k < s.x.size() && s.x[k] < f.y_range_from_t) continue;
      take(s.y[k]);
    }
  }
  for (const Level& l : f.levels) take(l.y);
  if (!(lo <= hi)) return std::nullopt;
  if (f.log_y) {
    lo /= 10.0, hi *= 10.0;
  } else {
    const double pad = hi > lo ? 0.08 * (hi - lo) : std::max(1e-12, 0.08 * std::abs(hi));
    lo -= pad, hi += pad;
  }
  return std::pair{lo, hi};
}

namespace {

/// As make_series, each point the largest y since the point before: a
/// thinned series keeps its peaks (for a quantity judged by its maximum).
Series make_envelope(std::string label, const std::vector<double>& t, const std::vector<double>& y, int colour, bool dashed,
                     std::size_t max_points) {
  Series s{std::move(label), {}, {}, colour, dashed};
  const std::size_t n = std::min(t.size(), y.size());
  std::size_t from = 0;
  for (std::size_t k : thinned(n, max_points)) {
    double peak = y[k];
    for (std::size_t j = from; j < k; ++j) peak = std::max(peak, y[j]);
    s.x.push_back(t[k]);
    s.y.push_back(peak);
    from = k + 1;
  }
  return s;
}

double check(const RunFiles& run, const char* name) { return run.summary.at("scenario").at("checks").at(name).get<double>(); }

std::vector<double> hypot_of(const Table& t, const std::string& a, const std::string& b) {
  std::vector<double> out;
  for (std::size_t k = 0; k < t.rows(); ++k) out.push_back(std::hypot(t[a][k], t[b][k]));
  return out;
}

/// base followed by the number: "q" and 3 give "q3". (Appending, not
/// operator+ on a literal: GCC 12 at -O3 warns falsely, -Wrestrict, on
/// "q" + std::to_string(i).)
std::string numbered(const char* base, int i) {
  std::string s(base);
  s += std::to_string(i);
  return s;
}

std::string plant_label(const char* base, int joint, const char* plant) {
  std::string s = numbered(base, joint);
  s += ' ';
  s += plant;
  return s;
}

}  // namespace

std::vector<FigureSpec> figure_specs(const RunFiles& run, std::size_t max_points) {
  const Table& dae = run.dae;
  const Table& ode = run.ode;
  std::vector<FigureSpec> specs;
  // the plants whose files the run wrote (`fivebar simulate` writes one): DAE solid, ODE dashed
  struct Plant {
    const Table* table;
    const char* name;
    bool dashed;
  };
  std::vector<Plant> plants;
  if (!dae.names.empty()) plants.push_back({&dae, "DAE", false});
  if (!ode.names.empty()) plants.push_back({&ode, "ODE", true});
  if (plants.empty()) throw RunFilesError(run.dir.string() + ": the run wrote no plant's rows");
  const bool both = plants.size() == 2;

  // A motion that settles within the first fifth of the run gets a second,
  // zoomed view of its start (the L = 800 move settles in 12 ms of 1 s).
  const double zoom = start_zoom(run.summary);
  std::ostringstream zoom_words;
  if (zoom > 0.0) {
    zoom_words << " The first " << std::lround(zoom * 1e3) << " ms of the run, drawn through its output points every "
               << run.summary.at("scenario").at("simulation").value("output_dt", 0.0) * 1e3
               << " ms: what happens between two of them is not shown.";
  }
  const std::string zoom_note = zoom_words.str();

  const nlohmann::json& target_json = run.summary.at("scenario").at("target").at("q_deg");
  const std::array<double, 2> target_deg{target_json.at(0).get<double>(), target_json.at(1).get<double>()};
  auto angle_figure = [&](const std::string& id, double t_max, const std::string& note) {
    FigureSpec f{id, "Joint angles of both models" + std::string(note.empty() ? "" : ", start of the run"),
                 "q1, q2 actuated, q3, q4 passive (relative to links 1 and 2); DAE solid, ODE dashed. "
                 "The curves should lie on top of each other; dotted: the targets q_d,1 and q_d,2." + note,
                 "angle [deg]", false, {}, {}};
    for (int i = 1; i <= 4; ++i) {
      for (const Plant& p : plants) {
        std::vector<double> deg = (*p.table)[numbered("q", i)];
        for (double& v : deg) v *= kRadToDeg;
        f.series.push_back(make_series(plant_label("q_", i, p.name), (*p.table)["t"], deg, i - 1, p.dashed, max_points, t_max));
      }
    }
    for (int i = 0; i < 2; ++i) f.levels.push_back({numbered("target q_d,", i + 1), target_deg[static_cast<std::size_t>(i)]});
    return f;
  };
  specs.push_back(angle_figure("angles", INFINITY, ""));
  if (zoom > 0.0) specs.push_back(angle_figure("angles-start", zoom, zoom_note));

  {
    const double tol = run.summary.at("scenario").at("checks").at("settle_tolerance").get<double>();
    std::ostringstream caption;
    caption << "|q_i - q_d,i| of the actuated joints on a log axis, DAE solid, ODE dashed; dotted: the settle band "
            << tol << " rad (a joint counts as settled once it stays below).";
    FigureSpec e{"tracking", "Tracking error", caption.str(), "|q - q_d| [rad]", true, {}, {{"settle band", tol}}};
    for (int i = 1; i <= 2; ++i) {
      const double qd = target_deg[static_cast<std::size_t>(i - 1)] / kRadToDeg;
      for (const Plant& p : plants) {
        std::vector<double> err = (*p.table)[numbered("q", i)];
        for (double& v : err) v = std::abs(std::remainder(v - qd, 2.0 * std::numbers::pi));
        e.series.push_back(make_series(plant_label("q_", i, p.name), (*p.table)["t"], err, i - 1, p.dashed, max_points));
      }
    }
    specs.push_back(std::move(e));
  }

  if (both) {
  FigureSpec diff{"disagreement", "Difference between the models",
                  "|q_i(DAE) - q_i(ODE)| on the shared output grid (angles wrapped to (-pi, pi]); "
                  "the dotted line is the max_model_disagreement check.",
                  "|difference| [rad]", true, {}, {{"limit", check(run, "max_model_disagreement")}}};
  // the rows both plants kept at the same output time (the tables are thinned)
  std::vector<std::pair<std::size_t, std::size_t>> shared;
  for (std::size_t a = 0, b = 0; a < dae.rows() && b < ode.rows();) {
    const double ta = dae["t"][a], tb = ode["t"][b];
    if (ta == tb) shared.emplace_back(a++, b++);
    else (ta < tb ? a : b)++;
  }
  std::vector<double> t;
  for (const auto& [a, b] : shared) t.push_back(dae["t"][a]);
  for (int i = 1; i <= 4; ++i) {
    const std::string q = numbered("q", i);
    std::vector<double> d;
    for (const auto& [a, b] : shared) {
      const double e = dae[q][a] - ode[q][b];
      d.push_back(std::abs(std::atan2(std::sin(e), std::cos(e))));
    }
    diff.series.push_back(make_series(numbered("q_", i), t, d, i - 1, false, max_points));
  }
  specs.push_back(std::move(diff));
  }

  if (!dae.names.empty()) {
  specs.push_back({"drift",
                   "Constraint drift of the DAE plant",
                   "Position closure |phi(q')| [m] and velocity closure |Phi_q dq'| [m/s]; dotted: the "
                   "max_constraint_drift and max_velocity_drift checks.",
                   "drift [m, m/s]",
                   true,
                   {make_series("|phi|", dae["t"], hypot_of(dae, "phi1", "phi2"), 0, false, max_points),
                    make_series("|Phi_q dq'|", dae["t"], hypot_of(dae, "dphi1", "dphi2"), 1, false, max_points)},
                   {{"|phi| limit", check(run, "max_constraint_drift")}, {"|Phi_q dq'| limit", check(run, "max_velocity_drift")}}});
  }

  const nlohmann::json& controller = run.summary.at("scenario").at("controller");
  auto torque_figure = [&](const std::string& id, double t_max, const std::string& note) {
    FigureSpec f{id, "Motor torques" + std::string(note.empty() ? "" : ", start of the run"),
                 "u1, u2 as applied to each plant; DAE solid, ODE dashed." + note, "torque [N m]", false, {}, {}};
    for (int i = 1; i <= 2; ++i) {
      for (const Plant& p : plants) {
        f.series.push_back(make_series(plant_label("u_", i, p.name), (*p.table)["t"], (*p.table)[numbered("u", i)], i - 1, p.dashed,
                                       max_points, t_max));
      }
    }
    if (controller.contains("torque_limit")) {
      f.caption += " Dotted: the saturation limits.";
      for (int i = 0; i < 2; ++i) {
        const double limit = controller.at("torque_limit").at(static_cast<std::size_t>(i)).get<double>();
        f.levels.push_back({numbered("+u_", i + 1) + " limit", limit});
        f.levels.push_back({numbered("-u_", i + 1) + " limit", -limit});
      }
    }
    return f;
  };
  {
    FigureSpec whole = torque_figure("torques", INFINITY, "");
    // a transient the start-of-run figure shows would flatten the rest:
    // scale to the run after it when it is ten times larger
    if (zoom > 0.0) {
      FigureSpec after = whole;
      after.y_range_from_t = zoom;
      const auto all = y_extent(whole), rest = y_extent(after);
      if (all && rest && (all->second - all->first) > 10.0 * (rest->second - rest->first)) {
        whole.y_range_from_t = zoom;
        double peak = 0.0;
        for (const Series& s : whole.series) {
          for (double y : s.y) peak = std::max(peak, std::abs(y));
        }
        std::ostringstream note;
        note.precision(3);
        note << " Scaled to the run after its first " << std::lround(zoom * 1e3) << " ms: the start reaches " << peak
             << " N m (next figure).";
        whole.caption += note.str();
      }
    }
    specs.push_back(std::move(whole));
  }
  if (zoom > 0.0) specs.push_back(torque_figure("torques-start", zoom, zoom_note));

  // the observer of the first plant that ran (the DAE's in a validation run)
  if (const Table& first = *plants.front().table; first.has("z2hat_1") && first.has("z2hat_2")) {
    auto observer_figure = [&](const std::string& id, double t_max, const std::string& note) {
      FigureSpec obs{id, "Observer estimates against the true velocities" + std::string(note.empty() ? "" : ", start of the run"),
                     std::string("dq1, dq2 of the ") + plants.front().name +
                         " plant (solid) and the compensator's estimates z2hat (dashed)." + note,
                     "velocity [rad/s]", false, {}, {}};
      for (int i = 1; i <= 2; ++i) {
        const std::string n = std::to_string(i);
        obs.series.push_back(make_series("dq_" + n, first["t"], first["dq" + n], i - 1, false, max_points, t_max));
        obs.series.push_back(make_series("estimate of dq_" + n, first["t"], first["z2hat_" + n], i - 1, true, max_points, t_max));
      }
      return obs;
    };
    specs.push_back(observer_figure("observer", INFINITY, ""));
    if (zoom > 0.0) specs.push_back(observer_figure("observer-start", zoom, zoom_note));
  }

  {
    FigureSpec energy{"energy",
                      std::string("Energy balance of ") + (both ? "both plants" : "the plant") + ", per output interval",
                      "|dE - dW| of each output interval relative to E_ref + |E - E0| + |dE| + |dW| (the checked quantity; "
                      "thinned rows show the largest interval since the row before); dotted: each plant's limit.",
                      "relative residual", true, {}, {}};
    for (const Plant& p : plants) {
      const Table& t = *p.table;
      (void)t["energy"], (void)t["work"];  // missing ones refused by name
      energy.series.push_back(make_envelope(p.name, t["t"], t[kEnergyIntervalColumn], p.dashed ? 1 : 0, p.dashed, max_points));
      energy.levels.push_back({std::string(p.name) + " limit", check(run, p.dashed ? "max_energy_balance_ode" : "max_energy_balance_dae")});
    }
    specs.push_back(std::move(energy));
  }
  return specs;
}

std::atomic<pid_t>& drawing_child() {
  static std::atomic<pid_t> pid{0};
  return pid;
}

std::string gnuplot_command() {
  const char* env = std::getenv("FIVEBAR_GNUPLOT");
  return env && *env ? std::string(env) : std::string("gnuplot");
}

namespace {

const char* const kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b"};

std::string quoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

/// A scratch directory removed on scope exit.
class ScratchDir {
 public:
  ScratchDir() {
    std::string pattern = (std::filesystem::temp_directory_path() / "fivebar-report-XXXXXX").string();
    if (!mkdtemp(pattern.data())) throw std::runtime_error("cannot create a scratch directory in " + pattern);
    path_ = pattern;
  }
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

/// Writes one series; on a log axis a value <= 0 becomes a gap. Returns
/// whether any point can be drawn.
bool write_series(const std::filesystem::path& file, const Series& s, bool log_y, bool log_x = false) {
  std::ofstream out(file);
  out.precision(10);
  bool any = false;
  for (std::size_t k = 0; k < s.x.size(); ++k) {
    if (log_x && !(s.x[k] > 0.0)) continue;
    out << s.x[k] << ' ';
    if (log_y && !(s.y[k] > 0.0)) {
      out << "?\n";
    } else {
      out << s.y[k] << '\n';
      any = true;
    }
  }
  return any;
}

/// Runs `gnuplot script` with its output in log; returns the exit status,
/// or -errno when it could not be started.
int run_gnuplot(const std::string& gnuplot, const std::filesystem::path& script, const std::filesystem::path& log) {
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_addopen(&actions, STDOUT_FILENO, log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  posix_spawn_file_actions_adddup2(&actions, STDOUT_FILENO, STDERR_FILENO);
  std::string arg0 = gnuplot, arg1 = script.string();
  char* argv[] = {arg0.data(), arg1.data(), nullptr};
  pid_t pid = 0;
  const int rc = posix_spawnp(&pid, gnuplot.c_str(), &actions, nullptr, argv, environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -rc;
  drawing_child() = pid;
  int status = 0;
  while (waitpid(pid, &status, 0) < 0) {
    if (errno != EINTR) {
      drawing_child() = 0;
      return -errno;
    }
  }
  drawing_child() = 0;
  return WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
}

std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

void replace_all(std::string* s, const std::string& from, const std::string& to) {
  for (std::size_t at = s->find(from); at != std::string::npos; at = s->find(from, at + to.size())) s->replace(at, from.size(), to);
}

/// gnuplot's SVG made fit to inline: from <svg on, ids made unique per figure.
std::string inline_svg(std::string svg, const FigureSpec& spec) {
  const std::size_t start = svg.find("<svg");
  if (start == std::string::npos) return {};
  svg.erase(0, start);
  const std::string p = spec.id + "-";
  for (const char* q : {"'", "\""}) {
    replace_all(&svg, std::string("id=") + q, std::string("id=") + q + p);
    replace_all(&svg, std::string("href=") + q + "#", std::string("href=") + q + "#" + p);
  }
  replace_all(&svg, "url(#", "url(#" + p);
  replace_all(&svg, "<title>Gnuplot</title>", "<title>" + escape_xml(spec.title) + "</title>");
  return svg;
}

}  // namespace

DrawResult draw_figures(const std::vector<FigureSpec>& specs, const std::string& gnuplot) {
  DrawResult result;
  ScratchDir scratch;
  std::ostringstream gp;
  gp << "set terminal svg size 760,320 dynamic enhanced font 'Liberation Sans,12' linewidth 1.2 background rgb 'white'\n"
     << "set datafile missing '?'\nset grid lc rgb '#dddddd'\nset key outside right top\n";
  std::vector<const FigureSpec*> drawn;
  for (const FigureSpec& f : specs) {
    std::vector<std::string> items;
    for (std::size_t k = 0; k < f.series.size(); ++k) {
      const Series& s = f.series[k];
      const std::filesystem::path dat = scratch.path() / (f.id + "-" + std::to_string(k) + ".dat");
      if (!write_series(dat, s, f.log_y, f.log_x)) continue;
      std::ostringstream item;
      item << quoted(dat.string()) << " using 1:2 with " << (f.points ? "linespoints pt 7 ps 0.6" : "lines") << " lw 1.6 lc rgb '"
           << kPalette[s.colour % 6] << "' dt " << (s.dashed ? 2 : 1) << " title " << quoted(s.label);
      items.push_back(item.str());
    }
    if (items.empty()) continue;  // nothing a log axis can show: the page says so
    // a level is drawn as data over the series' time span, so autoscaling keeps it in view
    double x0 = INFINITY, x1 = -INFINITY;
    for (const Series& s : f.series) {
      if (!s.x.empty()) x0 = std::min(x0, s.x.front()), x1 = std::max(x1, s.x.back());
    }
    // each limit its own dash and shade, so two limits can be told apart
    static const char* const kLevelStyle[] = {"lc rgb '#444444' dt 3", "lc rgb '#8d6e00' dt 4", "lc rgb '#7b1fa2' dt 5",
                                              "lc rgb '#00695c' dt 6"};
    for (std::size_t k = 0; k < f.levels.size(); ++k) {
      const Level& l = f.levels[k];
      const std::filesystem::path dat = scratch.path() / (f.id + "-level" + std::to_string(k) + ".dat");
      if (!write_series(dat, {l.label, {x0, x1}, {l.y, l.y}, 0, false}, f.log_y, f.log_x)) continue;
      items.push_back(quoted(dat.string()) + " using 1:2 with lines lw 1.4 " + kLevelStyle[k % 4] + " title " + quoted(l.label));
    }
    gp << "set output " << quoted((scratch.path() / (f.id + ".svg")).string()) << "\nset ylabel " << quoted(f.ylabel) << "\n"
       << y_range(f) << "\n"
       << "set xlabel " << quoted(f.xlabel) << "\n"
       << (f.log_y ? "set logscale y\nset format y '10^{%L}'\n" : "unset logscale y\nset format y '% h'\n")
       << (f.log_x ? "set logscale x\nset format x '10^{%L}'\n" : "unset logscale x\nset format x '% h'\n") << "plot ";
    for (std::size_t k = 0; k < items.size(); ++k) gp << (k ? ", \\\n  " : "") << items[k];
    gp << "\n";
    drawn.push_back(&f);
  }
  gp << "unset output\n";
  const std::filesystem::path script = scratch.path() / "figures.gp";
  std::ofstream(script) << gp.str();
  const std::filesystem::path log = scratch.path() / "gnuplot.log";
  const int rc = run_gnuplot(gnuplot, script, log);
  if (rc == -ENOENT || rc == 127) {
    result.notice = "gnuplot was not found ('" + gnuplot +
                    "'; set FIVEBAR_GNUPLOT or install Debian's gnuplot-nox, scripts/install-deps does): the figures are missing, "
                    "the tables below are complete.";
    return result;
  }
  if (rc != 0) {
    std::string tail = read_text(log);
    if (tail.size() > 600) tail = "..." + tail.substr(tail.size() - 600);
    result.notice = "gnuplot ('" + gnuplot + "') failed with status " + std::to_string(rc) + ": " + tail;
    return result;
  }
  for (const FigureSpec* f : drawn) {
    std::string svg = inline_svg(read_text(scratch.path() / (f->id + ".svg")), *f);
    if (svg.empty()) {
      result.notice = "gnuplot wrote no SVG for figure '" + f->id + "'";
      result.figures.clear();
      return result;
    }
    result.figures.push_back({*f, std::move(svg)});
  }
  return result;
}

std::string figure_section(const std::vector<FigureSpec>& specs, const DrawResult& figures) {
  std::ostringstream o;
  o << "<section id=\"figures\">\n<h2>Figures</h2>\n";
  if (!figures.notice.empty()) o << "<p class=\"notice\" id=\"figures-notice\">" << escape_xml(figures.notice) << "</p>\n";
  for (const FigureSpec& spec : specs) {
    const auto it = std::find_if(figures.figures.begin(), figures.figures.end(), [&](const Figure& f) { return f.spec.id == spec.id; });
    o << "<figure id=\"fig-" << escape_xml(spec.id) << "\">\n<h3>" << escape_xml(spec.title) << "</h3>\n";
    if (it != figures.figures.end()) {
      o << it->svg << "\n";
    } else if (figures.notice.empty()) {
      o << "<p class=\"notice\">Nothing to draw: every value is zero, which a log axis cannot show.</p>\n";
    } else {
      o << "<p class=\"notice\">Figure missing (see above).</p>\n";
    }
    o << "<figcaption>" << escape_xml(spec.caption) << "</figcaption>\n</figure>\n";
  }
  o << "</section>\n";
  return o.str();
}

}  // namespace fivebar::report
