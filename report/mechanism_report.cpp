#include "report/mechanism_report.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>

#include "report/report.hpp"
#include "report/text.hpp"
#include "validation/output.hpp"
#include "validation/run_directory.hpp"

namespace fivebar::report {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

std::string esc(const std::string& s) { return escape_xml(s); }
std::string num(double v, const char* fmt = "%.3g") { return format_number(v, fmt); }

struct Coordinate {
  std::string name, role;
  bool revolute = true;
};

std::vector<Coordinate> coordinates(const json& summary) {
  std::vector<Coordinate> out;
  for (const json& c : summary.at("coordinates")) {
    out.push_back({c.at("name").get<std::string>(), c.at("role").get<std::string>(), c.at("joint").get<std::string>() == "revolute"});
  }
  return out;
}

/// The plants whose files hold rows: DAE solid, ODE dashed (as the five-bar report).
struct Plant {
  const Table* table;
  const char* name;
  bool dashed;
};

std::vector<Plant> plants_of(const MechanismRunFiles& run) {
  std::vector<Plant> plants;
  if (run.dae.rows() > 0) plants.push_back({&run.dae, "DAE", false});
  if (run.ode.rows() > 0) plants.push_back({&run.ode, "ODE", true});
  return plants;
}

FigureSpec make_spec(std::string id, std::string title, std::string caption, std::string ylabel, bool log_y = false) {
  FigureSpec f;
  f.id = std::move(id), f.title = std::move(title), f.caption = std::move(caption), f.ylabel = std::move(ylabel), f.log_y = log_y;
  return f;
}

/// A column scaled (angles to degrees), for a figure.
std::vector<double> scaled(const std::vector<double>& v, double factor) {
  std::vector<double> out(v);
  for (double& x : out) x *= factor;
  return out;
}

}  // namespace

bool is_mechanism_run(const fs::path& dir) {
  const fs::path summary = dir / "summary.json";
  if (!fs::exists(summary)) return false;
  try {
    const json j = json::parse(read_text_file(summary));
    return j.is_object() && j.value("kind", "") == "mechanism";
  } catch (const std::exception&) {
    return false;  // not this kind: the caller's reader says what is wrong
  }
}

MechanismRunFiles read_mechanism_run(const fs::path& dir) {
  if (!fs::is_directory(dir)) throw RunFilesError(dir.string() + ": no such directory");
  MechanismRunFiles r;
  r.dir = dir;
  const fs::path summary = dir / "summary.json";
  r.summary = read_json_file(summary);
  for (const char* key : {"kind", "coordinates", "run", "plants", "checks", "verdict"}) {
    if (!r.summary.contains(key)) throw RunFilesError(summary.string() + ": no '" + key + "' entry; not a mechanism run");
  }
  // each file must be the one this run wrote (its size and digest in the
  // run record; a run from before the record is read as it is)
  const json& run = r.summary.at("run");
  FileRecord record{run.contains("files") ? &run.at("files") : nullptr, summary, run.value("id", std::string("?")), "fivebar mechanism"};
  RowPlan plan;
  const long rows = run.value("rows", 0L);
  plan.stride = static_cast<std::size_t>(std::max(1L, (rows + static_cast<long>(kReportRows) - 1) / static_cast<long>(kReportRows)));
  r.dae = read_csv_file(dir / "dae.csv", plan, record);
  r.ode = read_csv_file(dir / "ode.csv", plan, record);
  const fs::path drawing = dir / "linkage.json";
  const std::string text = read_text_file(drawing);
  record.check("linkage.json", drawing, text.size(), validation::fnv1a64(text));
  r.drawing = parse_json_text(text, drawing);
  for (const char* key : {"bodies", "ground", "frames"}) {
    if (!r.drawing.contains(key)) throw RunFilesError(drawing.string() + ": no '" + key + "' entry");
  }
  return r;
}

std::vector<FigureSpec> mechanism_figure_specs(const MechanismRunFiles& run, std::size_t max_points) {
  const std::vector<Coordinate> coords = coordinates(run.summary);
  const std::vector<Plant> plants = plants_of(run);
  std::vector<FigureSpec> specs;
  if (plants.empty()) return specs;
  // "both plants", or the one that has rows (a run of one plant alone)
  const std::string whose = plants.size() == 2 ? std::string("both plants") : "the " + std::string(plants[0].name) + " plant";

  // the coordinates, one figure per unit
  for (const bool revolute : {true, false}) {
    FigureSpec f = make_spec(revolute ? "angles" : "displacements",
                 (revolute ? "Revolute coordinates of " : "Prismatic coordinates of ") + whose,
                 plants.size() == 2 ? "Each coordinate over the run, one colour each: the DAE plant solid, the ODE plant dashed. The two "
                                      "should lie on top of each other; their difference is the next figure."
                                    : "Each coordinate over the run, one colour each (the other plant did not run).",
                 revolute ? "angle [deg]" : "displacement [m]");
    int colour = 0;
    for (const Coordinate& c : coords) {
      if (c.revolute != revolute) continue;
      for (const Plant& p : plants) {
        f.series.push_back(make_series(c.name + " (" + p.name + ")", (*p.table)["t"], scaled((*p.table)["q_" + c.name], revolute ? kRadToDeg : 1.0),
                                       colour, p.dashed, max_points));
      }
      ++colour;
    }
    if (!f.series.empty()) specs.push_back(std::move(f));
  }

  // the plants' difference on the rows both kept at the same time
  if (plants.size() == 2) {
    const Table& a = run.dae;
    const Table& b = run.ode;
    std::vector<double> t, d;
    for (std::size_t i = 0, j = 0; i < a.rows() && j < b.rows();) {
      const double ta = a["t"][i], tb = b["t"][j];
      if (std::abs(ta - tb) <= 1e-12 * std::max(1.0, std::abs(ta))) {
        double worst = 0.0;
        for (const Coordinate& c : coords) worst = std::max(worst, std::abs(a["q_" + c.name][i] - b["q_" + c.name][j]));
        t.push_back(ta), d.push_back(worst);
        ++i, ++j;
      } else if (ta < tb) {
        ++i;
      } else {
        ++j;
      }
    }
    FigureSpec f = make_spec("difference", "Difference of the two plants",
                 "The largest difference of any coordinate between the DAE and the ODE plant at the same time (radians and metres "
                 "alike); the check max_model_disagreement_q judges its maximum.",
                 "max |q(DAE) - q(ODE)|", true);
    f.series.push_back(make_series("DAE - ODE", t, d, 0, false, max_points));
    for (const json& c : run.summary.at("checks")) {
      if (c.value("name", "") == "max_model_disagreement_q" && c.at("limit").is_number()) f.levels.push_back({"limit", c.at("limit").get<double>()});
    }
    specs.push_back(std::move(f));
  }

  // closure drift: max |phi| and max |Phi_q v|
  {
    FigureSpec f = make_spec("closure", "Closure drift",
                 "How far each plant's state is off the closure constraints: max |phi| (positions, m or rad) and max |Phi_q v| "
                 "(velocities), each in its own colour, the DAE plant solid, the ODE plant dashed. The reduced ODE meets phi to Newton's tolerance at every evaluation; the "
                 "DAE's drift is the integrator's.",
                 "max |phi|, max |Phi_q v|", true);
    int colour = 0;
    for (const Plant& p : plants) {
      f.series.push_back(make_series(std::string("|phi| (") + p.name + ")", (*p.table)["t"], (*p.table)["closure"], colour, p.dashed, max_points));
      f.series.push_back(make_series(std::string("|Phi_q v| (") + p.name + ")", (*p.table)["t"], (*p.table)["velocity_closure"], colour + 2,
                                     p.dashed, max_points));
      ++colour;
    }
    specs.push_back(std::move(f));
  }

  // the DAE's closure multipliers (a run's dae.csv carries lambda1 ..
  // lambda<nc>; a run written before it, or one without a DAE row, has none)
  if (run.dae.rows() > 0 && run.dae.has("lambda1")) {
    FigureSpec f = make_spec("multipliers", "Closure multipliers (DAE)",
                             "The DAE plant's Lagrange multipliers lambda_k, one per row of phi in the order of the closures: "
                             "Phi_q^T lambda are the cut joints' reaction forces [N, or N m for an angle row]. Between IDA's "
                             "steps they are its interpolant, outside the error test.",
                             "lambda");
    for (int k = 1; run.dae.has("lambda" + std::to_string(k)); ++k) {
      const std::string name = "lambda" + std::to_string(k);
      f.series.push_back(make_series(name, run.dae["t"], run.dae[name], k - 1, false, max_points));
    }
    specs.push_back(std::move(f));
  }

  // the energy balance: E(t) - E(0) - W(t) of each plant
  {
    FigureSpec f = make_spec("energy", "Energy balance of " + whose,
                             "T + V minus its value at the start minus W, the work the inputs did less what the dampers took out "
                             "(each plant integrates W with its state), per plant: zero but for integration error. The checks "
                             "energy_balance_dae and energy_balance_ode judge its largest value relative to max(T, |W|, E_m), E_m the mechanism's own energy scale.",
                             "E - E(0) - W [J]");
    for (const Plant& p : plants) {
      const std::vector<double>& e = (*p.table)["energy"];
      const std::vector<double>& w = (*p.table)["work"];
      std::vector<double> balance(e.size());
      for (std::size_t k = 0; k < e.size(); ++k) balance[k] = e[k] - e.front() - w[k];
      f.series.push_back(make_series(std::string("E - E(0) - W (") + p.name + ")", (*p.table)["t"], balance, p.dashed ? 1 : 0, p.dashed,
                                     max_points));
    }
    specs.push_back(std::move(f));
  }

  // the inputs, where the run drove the actuators
  {
    FigureSpec f = make_spec("inputs", "Actuator inputs", "The input law's input on each actuated coordinate [N m or N], per plant.", "input");
    int colour = 0;
    bool any = false;
    for (const Coordinate& c : coords) {
      if (c.role != "actuated") continue;
      for (const Plant& p : plants) {
        if (!p.table->has("u_" + c.name)) continue;
        const std::vector<double>& u = (*p.table)["u_" + c.name];
        any = any || std::any_of(u.begin(), u.end(), [](double x) { return x != 0.0; });
        f.series.push_back(make_series(c.name + " (" + p.name + ")", (*p.table)["t"], u, colour, p.dashed, max_points));
      }
      ++colour;
    }
    if (any) specs.push_back(std::move(f));
  }
  return specs;
}

namespace {

class Page {
 public:
  explicit Page(const MechanismRunFiles& run) : run_(run), s_(run.summary) {}

  std::string render(const std::vector<FigureSpec>& specs, const DrawResult& figures) {
    o_ << page_head("fivebar mechanism report: " + name());
    verdict();
    mechanism();
    plants();
    o_ << figure_section(specs, figures);
    linkage();
    o_ << "<footer><p>Made by <code>fivebar mechanism</code> (or <code>fivebar report</code>) from "
          "<a href=\"summary.json\">summary.json</a>, <a href=\"dae.csv\">dae.csv</a>, <a href=\"ode.csv\">ode.csv</a> and "
          "<a href=\"linkage.json\">linkage.json</a> in this run's directory. Figures: gnuplot. The checks and the file "
          "format: docs/mechanisms.md.</p></footer>\n";
    script();
    o_ << "</body>\n</html>\n";
    return o_.str();
  }

 private:
  const MechanismRunFiles& run_;
  const json& s_;
  std::ostringstream o_;

  std::string name() const { return fs::path(s_.at("file").get<std::string>()).stem().string(); }

  bool ran(const char* plant) const { return s_.at("plants").at(plant).at("status") != "not_run"; }
  std::string plants_run() const {
    if (ran("dae") && ran("ode")) return "Both general plants";
    return ran("dae") ? "The DAE plant alone (--plants dae; the ODE's checks not checked)"
                      : "The ODE plant alone (--plants ode; the DAE's checks not checked)";
  }

  void verdict() {
    const json& run = s_.at("run");
    o_ << verdict_heading(s_.at("verdict").get<std::string>(), name())
       << "<p>" << plants_run() << " from rest at the file's configuration to t = " << num(run.at("t_end").get<double>(), "%g")
       << " s, rtol " << num(run.at("rtol").get<double>(), "%g") << ", a row every " << num(run.at("output_dt").get<double>(), "%g")
       << " s" << (ran("ode") && run.contains("ode_stepper") ? ", the ODE plant on " + esc(run.at("ode_stepper").get<std::string>()) : std::string())
       << ". <b>pass</b>: every check held; <b>fail</b>: a check failed; <b>aborted</b>: a plant stopped early."
       << (s_.value("controller_verdict", "none") == "none"
               ? std::string()
               : " The requirements (kind controller, on the " + std::string(ran("dae") ? "DAE" : "ODE") +
                     " plant's rows) give the controller verdict: <b>" +
                     esc(s_.at("controller_verdict").get<std::string>()) + "</b>.")
       << "</p>\n"
       << "<table id=\"checks-table\">\n<tr><th>check</th><th>what</th><th>value</th><th>limit</th><th>status</th><th>note</th></tr>\n";
    for (const json& c : s_.at("checks")) {
      const std::string status = c.at("status").get<std::string>();
      o_ << "<tr><td><code>" << esc(c.at("name").get<std::string>()) << "</code></td><td>" << esc(c.value("label", "")) << "</td><td class=\"num\">"
         << (c.at("value").is_number() ? num(c.at("value").get<double>()) : "&#8212;") << "</td><td class=\"num\">"
         << (c.at("limit").is_number() ? num(c.at("limit").get<double>()) : "&#8212;") << "</td><td class=\""
         << (status == "fail" ? "fail" : status == "pass" ? "pass" : "") << "\">" << esc(status) << "</td><td>"
         << esc(c.value("kind", "simulation") == "controller" ? "requirement" + std::string(c.value("note", "").empty() ? "" : "; ") : "")
         << esc(c.value("note", ""))
         << "</td></tr>\n";
    }
    o_ << "</table>\n</header>\n";
  }

  void mechanism() {
    o_ << "<section id=\"mechanism\">\n<h2>The mechanism</h2>\n<p><code>" << esc(s_.at("file").get<std::string>()) << "</code>: "
       << s_.at("nq").dump() << " coordinates, " << s_.at("nc").dump() << " closure equations, " << s_.at("nu").dump() << " actuators, "
       << s_.at("bodies").dump() << " bodies; assembled at the start with max |phi| = "
       << num(s_.at("assembly").at("max_abs_phi").get<double>()) << ", singularity measure "
       << num(s_.at("singularity_measure").get<double>()) << ". " << esc(input()) << "</p>\n"
       << "<table id=\"coordinates-table\">\n<tr><th>coordinate</th><th>joint</th><th>role</th><th>at the start</th></tr>\n";
    for (const json& c : s_.at("coordinates")) {
      const bool revolute = c.at("joint").get<std::string>() == "revolute";
      const double v = c.at("value").get<double>();
      o_ << "<tr><td>" << esc(c.at("name").get<std::string>()) << "</td><td>" << esc(c.at("joint").get<std::string>()) << "</td><td>"
         << esc(c.at("role").get<std::string>()) << "</td><td class=\"num\">" << (revolute ? num(v * kRadToDeg, "%.6g") + " deg" : num(v, "%.6g") + " m")
         << "</td></tr>\n";
    }
    o_ << "</table>\n</section>\n";
  }

  /// How each plant's motion served the input law (summary.json "metrics";
  /// nothing for a passive run or a run from before the metrics)
  void performance() {
    if (!s_.contains("metrics") || !s_.contains("input") || s_.at("input").at("law") == "none") return;
    const json& m = s_.at("metrics");
    auto cell = [&](const json& v, const char* unit) { return v.is_number() ? num(v.get<double>(), "%.4g") + unit : std::string("&#8212;"); };
    o_ << "<table id=\"performance-table\">\n<tr><th>plant</th><th>peak |u|</th><th>final error to the target</th><th>settled (within "
       << num(m.value("settle_tolerance", 1e-3), "%g") << ") from</th></tr>\n";
    for (const char* p : {"dae", "ode"}) {
      const json& j = m.at(p);
      if (j.is_null()) {  // the plant did not run
        o_ << "<tr><th>" << (std::string(p) == "dae" ? "DAE" : "ODE") << "</th><td colspan=\"3\">not run</td></tr>\n";
        continue;
      }
      o_ << "<tr><th>" << (std::string(p) == "dae" ? "DAE" : "ODE") << "</th><td class=\"num\">" << cell(j.at("peak_input"), "")
         << "</td><td class=\"num\">" << cell(j.at("final_error"), "") << "</td><td class=\"num\">"
         << (j.at("final_error").is_number() && !j.at("settling_time").is_number() ? std::string("never") : cell(j.at("settling_time"), " s"))
         << "</td></tr>\n";
    }
    o_ << "</table>\n";
  }

  /// The input law in words (summary.json "input"; a run from before it: passive or PD, unnamed)
  std::string input() const {
    if (!s_.contains("input")) return "";
    const json& in = s_.at("input");
    const std::string law = in.at("law").get<std::string>();
    if (law == "none") return "Passive: no input.";
    if (law == "user") return "Input: a law of the user's (a controller given to the run), on the actuated coordinates.";
    auto list = [&](const char* key) {
      std::string out;
      for (const json& x : in.at(key)) out += (out.empty() ? "" : ", ") + num(x.get<double>(), "%.4g");
      return out;
    };
    if (law == "compensator") {
      return "Input: the paper's output-feedback compensator (observer and u = D v + g of the reduced model, from the "
             "actuated coordinates alone), L = " + num(in.at("L").get<double>(), "%.4g") + ", a = " + num(in.at("a").get<double>(), "%.4g") +
             ", b = " + num(in.at("b").get<double>(), "%.4g") + ", c1 = " + num(in.at("c1").get<double>(), "%.4g") + ", target = (" +
             list("target") + ") [rad or m].";
    }
    return std::string("Input: the joint PD law u = kp (target - q) - kd v") + (law == "pd_gravity" ? " plus the static load at q" : "") +
           " on the actuated coordinates, kp = (" + list("kp") + "), kd = (" + list("kd") + "), target = (" + list("target") +
           ") [rad or m].";
  }

  void plants() {
    o_ << "<section id=\"plants\">\n<h2>The plants</h2>\n<table id=\"plants-table\">\n<tr><th>plant</th><th>status</th><th>t reached [s]</th>"
          "<th>reason</th></tr>\n";
    const std::string form = s_.at("run").value("formulation", std::string("ggl"));
    const std::string dae = "DAE (IDA, " + (form == "ggl" ? std::string("index 2 GGL") : form) + ")";
    for (const char* p : {"dae", "ode"}) {
      const json& j = s_.at("plants").at(p);
      o_ << "<tr><th>" << esc(std::string(p) == "dae" ? dae : "ODE (coordinate partitioning, Odeint)") << "</th><td>"
         << esc(j.at("status").get<std::string>()) << "</td><td class=\"num\">" << num(j.at("t_reached").get<double>(), "%g") << "</td><td>"
         << esc(j.value("reason", "")) << "</td></tr>\n";
    }
    o_ << "</table>\n";
    performance();
    o_ << "</section>\n";
  }

  void linkage() {
    const json& d = run_.drawing;
    const json& frames = d.at("frames");
    o_ << "<section id=\"linkage\">\n<h2>The linkage</h2>\n";
    if (frames.empty()) {
      o_ << "<p class=\"notice\">No rows to animate.</p>\n</section>\n";
      return;
    }
    double xmin = INFINITY, xmax = -INFINITY, ymin = INFINITY, ymax = -INFINITY;
    auto extend = [&](double x, double y) {
      xmin = std::min(xmin, x), xmax = std::max(xmax, x), ymin = std::min(ymin, y), ymax = std::max(ymax, y);
    };
    for (const json& f : frames) {
      for (std::size_t i = 1; i + 1 < f.size(); i += 2) extend(f[i].get<double>(), f[i + 1].get<double>());
    }
    for (const json& g : d.at("ground")) extend(g.at(0).get<double>(), g.at(1).get<double>());
    const double span = std::max({xmax - xmin, ymax - ymin, 1e-6});
    const double pad = 0.08 * span, stroke = 0.012 * span;
    xmin -= pad, xmax += pad, ymin -= pad, ymax += pad;
    auto points = [&](const json& f, std::size_t from, std::size_t count) {
      std::ostringstream os;
      for (std::size_t k = 0; k < count; ++k) {
        os << (k ? " " : "") << num(f[1 + 2 * (from + k)].get<double>(), "%.6g") << "," << num(f[2 + 2 * (from + k)].get<double>(), "%.6g");
      }
      return os.str();
    };
    static const char* colours[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf", "#bcbd22"};
    o_ << "<figure id=\"fig-linkage\">\n<svg id=\"linkage-svg\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"" << num(xmin, "%.6g") << " "
       << num(-ymax, "%.6g") << " " << num(xmax - xmin, "%.6g") << " " << num(ymax - ymin, "%.6g") << "\">\n"
       << "<title>The linkage over the run</title>\n<g transform=\"scale(1,-1)\" stroke-linecap=\"round\" stroke-linejoin=\"round\">\n";
    // the start, in grey, under the moving drawing
    std::size_t offset = 0;
    const json& bodies = d.at("bodies");
    for (const json& b : bodies) {
      const std::size_t n = b.at("points").get<std::size_t>();
      o_ << "<polygon class=\"ghost\" fill=\"none\" stroke=\"#ccc\" stroke-width=\"" << num(0.5 * stroke, "%.4g") << "\" points=\""
         << points(frames.front(), offset, n) << "\"/>\n";
      offset += n;
    }
    offset = 0;
    for (std::size_t k = 0; k < bodies.size(); ++k) {
      const std::size_t n = bodies[k].at("points").get<std::size_t>();
      const char* c = colours[k % 8];
      o_ << "<polygon id=\"body-" << k << "\" fill=\"" << c << "\" fill-opacity=\"0.15\" stroke=\"" << c << "\" stroke-width=\""
         << num(stroke, "%.4g") << "\" points=\"" << points(frames.front(), offset, n) << "\"><title>" << esc(bodies[k].at("name").get<std::string>())
         << "</title></polygon>\n";
      offset += n;
    }
    for (const json& g : d.at("ground")) {
      o_ << "<circle class=\"ground\" cx=\"" << num(g.at(0).get<double>(), "%.6g") << "\" cy=\"" << num(g.at(1).get<double>(), "%.6g") << "\" r=\""
         << num(1.2 * stroke, "%.4g") << "\" fill=\"#333\"/>\n";
    }
    o_ << "</g>\n</svg>\n<div class=\"controls\"><button type=\"button\" id=\"linkage-play\">Play</button>"
       << "<input type=\"range\" id=\"linkage-slider\" min=\"0\" max=\"" << frames.size() - 1 << "\" value=\"0\" step=\"1\"/>"
       << "<span id=\"linkage-time\">t = " << num(frames.front().at(0).get<double>(), "%.3f") << " s</span></div>\n"
       << "<figcaption>The mechanism as the " << (d.value("plant", "dae") == "ode" ? "ODE" : "DAE") << " plant moved it (" << frames.size()
       << " frames evenly over its rows): each body the outline of the points its joints, closures and springs attach at, one colour "
          "each (hover for its name); ground points black; the start in grey. Play or drag the slider.</figcaption>\n</figure>\n";
    o_ << "<script type=\"application/json\" id=\"linkage-data\">{\"sizes\":[";
    for (std::size_t k = 0; k < bodies.size(); ++k) o_ << (k ? "," : "") << bodies[k].at("points").get<std::size_t>();
    o_ << "],\"frames\":[";
    for (std::size_t k = 0; k < frames.size(); ++k) {
      o_ << (k ? "," : "") << "[";
      for (std::size_t i = 0; i < frames[k].size(); ++i) o_ << (i ? "," : "") << num(frames[k][i].get<double>(), "%.6g");
      o_ << "]";
    }
    o_ << "]}</script>\n</section>\n";
  }

  void script() {
    o_ << "<script>//<![CDATA[\n" << R"JS((function () {
  'use strict';
  var body = document.body;
  window.addEventListener('error', function (e) { body.setAttribute('data-js-error', String(e.message)); });
  var node = document.getElementById('linkage-data');
  if (!node) { body.setAttribute('data-animation', 'none'); return; }
  var data = JSON.parse(node.textContent);
  var frames = data.frames, sizes = data.sizes;
  var slider = document.getElementById('linkage-slider');
  var button = document.getElementById('linkage-play');
  var label = document.getElementById('linkage-time');
  function show(k) {
    var f = frames[k], at = 1;
    for (var b = 0; b < sizes.length; ++b) {
      var pts = [];
      for (var i = 0; i < sizes[b]; ++i, at += 2) pts.push(f[at] + ',' + f[at + 1]);
      document.getElementById('body-' + b).setAttribute('points', pts.join(' '));
    }
  }
)JS" << linkage_player_script() << R"JS(})();
)JS" << "//]]></script>\n";
  }
};

}  // namespace

std::string render_mechanism_report(const MechanismRunFiles& run, const std::vector<FigureSpec>& specs, const DrawResult& figures) {
  return Page(run).render(specs, figures);
}

fs::path write_mechanism_report(const fs::path& dir, const std::string& gnuplot) {
  const MechanismRunFiles run = read_mechanism_run(dir);
  return write_run_page(
      dir, [&] { return mechanism_figure_specs(run); },
      [&](const std::vector<FigureSpec>& specs, const DrawResult& figures) { return render_mechanism_report(run, specs, figures); }, gnuplot);
}

}  // namespace fivebar::report
