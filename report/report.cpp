#include "report/report.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>
#include <set>
#include <sstream>

#include "model/kinematics.hpp"
#include "report/text.hpp"
#include "validation/output.hpp"

namespace fivebar::report {
namespace {

using nlohmann::json;

std::string esc(const std::string& s) { return escape_xml(s); }

std::string num(double v, const char* fmt = "%.3g") { return format_number(v, fmt); }

/// An angle as the page gives every angle: radians (the checks' unit) with
/// degrees beside them (the figures' unit), "1e-03 rad (0.0573 deg)".
std::string rad_deg(double v, const char* fmt = "%.3g") {
  return num(v, fmt) + " rad (" + num(v * 180.0 / std::numbers::pi, fmt) + " deg)";
}

std::string num_or_dash(const json& v, const char* fmt = "%.3g") { return v.is_number() ? num(v.get<double>(), fmt) : "&#8212;"; }

std::string vec_deg(const json& v) {
  std::string s = "(";  // appended: GCC 12 -O3 warns falsely (-Wrestrict) on "(" + std::string
  s += num(v.at(0).get<double>(), "%g");
  s += ", ";
  s += num(v.at(1).get<double>(), "%g");
  return s + ") deg";
}

model::Parameters robot_of(const json& scenario) {
  model::Parameters p;  // Table I when the summary predates the robot echo
  if (!scenario.contains("robot")) return p;
  const json& r = scenario.at("robot");
  for (std::size_t i = 0; i < 4; ++i) {
    const json& l = r.at("links").at(i);
    p.links[i] = {l.at("mass").get<double>(), l.at("length").get<double>(), l.at("com").get<double>(), l.at("inertia").get<double>()};
  }
  p.base_distance = r.at("base_distance").get<double>();
  p.gravity = r.at("gravity").get<double>();
  return p;
}

/// Per-plant quantities the tables give directly.
struct PlantFigures {
  bool ran = false;
  double peak_torque = 0, peak_velocity = 0, min_margin = 1, final_error = 0;
};

/// From the plant's rows, and its velocity peak over the solver's steps
/// from summary.json where the summary has it (a transient shorter than the
/// output step shows only there).
PlantFigures plant_figures(const Table& t, const json& solver, const Vec2& target) {
  PlantFigures f;
  if (t.rows() == 0) return f;
  f.ran = true;
  // over every row of the file (read_run folds them; the table is thinned)
  f.peak_velocity = std::max(solver.value("step_peak_velocity", 0.0), t.folds.peak_velocity);
  f.peak_torque = t.folds.peak_torque;
  f.min_margin = t.folds.min_margin;
  const std::size_t last = t.rows() - 1;
  // the same measure as the final_error requirement: the larger joint error
  f.final_error = std::max(std::abs(t["q1"][last] - target(0)), std::abs(t["q2"][last] - target(1)));
  return f;
}

/// A failed check (an entry of summary.json's failed_checks) as a sentence.
/// Runs written before the entries were objects have "name = value > limit"
/// strings: shown as they are.
std::string in_words(const json& check) {
  if (check.is_string()) return esc(check.get<std::string>());
  const std::string name = check.at("name").get<std::string>();
  const std::string value = check.at("value").is_number() ? num(check.at("value").get<double>(), "%g") : "never";
  const std::string limit = num(check.at("limit").get<double>(), "%g");
  struct Phrase {
    const char* name;
    const char* what;
    const char* unit;
  };
  static const Phrase phrases[] = {
      {"max_constraint_drift_position", "the DAE plant's position closure |phi| drifted to", " m"},
      {"max_constraint_drift_velocity", "the DAE plant's velocity closure |Phi_q dq'| drifted to", " m/s"},
      {"max_model_disagreement_q", "the joint angles of the two models differ by up to", " rad"},
      {"energy_balance_dae", "the DAE plant's energy balance over one output interval is off by", " of the interval's scale"},
      {"energy_balance_ode", "the ODE plant's energy balance over one output interval is off by", " of the interval's scale"},
      {"settle_within", "the requirement settle_within: the joints settled at", " s"},
      {"final_error", "the requirement final_error: the run ended off target by", " rad"},
      {"max_torque", "the requirement max_torque: the torque reached", " N m"},
      {"max_velocity", "the requirement max_velocity: the velocity reached", " rad/s"},
      {"min_singularity_margin", "the requirement min_singularity_margin: the margin fell to", ""},
      {"assumption1", "the requirement assumption1: the peak velocity reached", " rad/s"},
      {"v2_nonincreasing", "the requirement v2_nonincreasing: V2 rose between two rows by", " (relative)"},
  };
  for (const Phrase& p : phrases) {
    if (name == p.name) {
      const std::string said = value == "never" ? "the requirement " + name + ": never, the joints did not settle for good"
                                                : std::string(p.what) + " " + value + p.unit;
      return std::string("<b>") + esc(said) + "</b>; the check allows " + esc(limit) +
             " <span class=\"muted\">(" + esc(name) + ")</span>";
    }
  }
  return "<b>" + esc(name) + " = " + esc(value) + "</b>; the check allows " + esc(limit);
}

class Page {
 public:
  explicit Page(const RunFiles& run) : run_(run), s_(run.summary), sc_(s_.at("scenario")) {}

  std::string render(const std::vector<FigureSpec>& specs, const DrawResult& figures) {
    o_ << page_head("fivebar report: " + sc_.at("name").get<std::string>());
    verdict();
    scenario();
    metrics();
    o_ << figure_section(specs, figures);
    linkage();
    solver();
    o_ << "<footer><p>Made by <code>fivebar report</code> from <a href=\"summary.json\">summary.json</a>, "
          "<a href=\"dae.csv\">dae.csv</a> and <a href=\"ode.csv\">ode.csv</a> in this run's directory (the full-resolution "
          "data behind every figure). Figures: gnuplot. Metrics and checks: docs/validation.md.</p></footer>\n";
    script();
    o_ << "</body>\n</html>\n";
    return o_.str();
  }

 private:
  const RunFiles& run_;
  const json& s_;
  const json& sc_;
  std::ostringstream o_;

  std::string failed_class(const char* name) const {
    for (const json& f : s_.at("failed_checks")) {
      const std::string n = f.is_string() ? f.get<std::string>() : f.at("name").get<std::string>();
      if (n.rfind(name, 0) == 0) return "fail";
    }
    return "pass";
  }

  void verdict() {
    const std::string v = s_.at("verdict").get<std::string>();
    o_ << verdict_heading(v, sc_.at("name").get<std::string>());
    const double t_end = sc_.at("simulation").at("t_end").get<double>();
    if (s_.contains("simulation_verdict")) {
      o_ << "<p id=\"verdicts\">Simulation (can the run be trusted): <b>" << esc(s_.at("simulation_verdict").get<std::string>())
         << "</b>. Controller (the scenario's requirements): <b>" << esc(s_.at("controller_verdict").get<std::string>())
         << "</b>.</p>\n";
    }
    const bool complete = s_.value("complete", true);
    if (v == "pass") {
      o_ << "<p>Both plants reached t_end = " << num(t_end, "%g") << " s and every check holds.</p>\n";
    } else if (v == "fail") {
      if (complete) {
        o_ << "<p>Both plants reached t_end = " << num(t_end, "%g") << " s, but these checks fail:</p>\n";
      } else {
        const json& st = s_.at("stop");
        o_ << "<p>The run stopped (<b>" << esc(st.at("class").get<std::string>()) << "</b>, " << esc(st.at("plant").get<std::string>())
           << " plant at t = " << num(st.at("t").get<double>(), "%.4g") << " s) and these checks fail on what was computed:</p>\n";
      }
      o_ << "<ul id=\"failed-checks\">\n";
      for (const json& f : s_.at("failed_checks")) o_ << "<li>" << in_words(f) << "</li>\n";
      o_ << "</ul>\n";
    } else {
      o_ << "<p>The run aborted before t_end = " << num(t_end, "%g") << " s:</p>\n<ul id=\"failed-checks\">\n";
      for (const char* plant : {"dae", "ode"}) {
        const json& p = s_.at("solver").at(plant);
        if (p.at("status") == "complete") continue;
        o_ << "<li>the " << (std::string(plant) == "dae" ? "DAE" : "ODE") << " plant stopped at t = " << num(p.at("t_reached").get<double>(), "%.4g")
           << " s: <b>" << esc(p.at("status").get<std::string>()) << "</b>" << (p.at("reason").get<std::string>().empty() ? "" : ": ")
           << esc(p.at("reason").get<std::string>()) << "</li>\n";
      }
      for (const json& f : s_.at("failed_checks")) o_ << "<li>" << in_words(f) << " (up to the stop)</li>\n";
      o_ << "</ul>\n";
    }
    o_ << "</header>\n";
  }

  /// The controller as summary.json echoes it: its type (and a user's
  /// controller's name), then every parameter its type reports, then
  /// saturation and sampling. Read from the echo alone, so every type,
  /// a user's too, is shown the same way.
  std::string controller_text() const {
    const json& c = sc_.at("controller");
    std::ostringstream os;
    os << "<code>" << esc(c.at("type").get<std::string>()) << "</code>";
    if (c.contains("name")) os << " '" << esc(c.at("name").get<std::string>()) << "'";
    const std::set<std::string> later = {"type", "name", "parameters", "torque_limit", "period", "noise_std", "seed"};
    auto value = [](const json& v) { return v.is_number() ? num(v.get<double>(), "%g") : v.is_string() ? esc(v.get<std::string>()) : esc(v.dump()); };
    std::string sep = ": ";
    for (const auto& [key, v] : c.items()) {
      if (later.count(key)) continue;
      os << sep << esc(key) << " = " << value(v);
      sep = ", ";
    }
    if (c.contains("parameters")) {
      for (const auto& [key, v] : c.at("parameters").items()) {
        os << sep << esc(key) << " = " << value(v);
        sep = ", ";
      }
    }
    if (c.contains("torque_limit")) os << "; saturated at |u| &#8804; " << esc(c.at("torque_limit").dump()) << " N m";
    if (c.contains("period")) {
      os << "; sampled every " << num(c.at("period").get<double>() * 1e3, "%g") << " ms, noise std " << num(c.at("noise_std").get<double>(), "%g")
         << " rad";
    }
    return os.str();
  }

  /// ", Newton coefficient 0.02" where the summary records it (summaries
  /// written before 2026-12-22 do not: nothing is shown for them).
  static std::string newton_coefficient_text(const json& dae) {
    if (!dae.contains("newton_coefficient") || !dae.at("newton_coefficient").is_number()) return "";
    return ", Newton coefficient " + num(dae.at("newton_coefficient").get<double>(), "%g");
  }

  void scenario() {
    const json& sim = sc_.at("simulation");
    o_ << "<section id=\"scenario\">\n<h2>Scenario</h2>\n<table>\n"
       << "<tr><th>source</th><td>" << esc(sc_.at("source").get<std::string>()) << "</td></tr>\n"
       << "<tr><th>start, target</th><td>q = " << vec_deg(sc_.at("initial").at("q_deg")) << ", dq = " << esc(sc_.at("initial").at("dq").dump())
       << " rad/s &#8594; q_d = " << vec_deg(sc_.at("target").at("q_deg")) << "</td></tr>\n"
       << "<tr><th>controller</th><td>" << controller_text() << "</td></tr>\n"
       << "<tr><th>simulation</th><td>t_end = " << num(sim.at("t_end").get<double>(), "%g") << " s, output every "
       << num(sim.at("output_dt").get<double>() * 1e3, "%g") << " ms</td></tr>\n"
       << "<tr><th>DAE plant</th><td>IDA, " << esc(sim.at("dae").at("formulation").get<std::string>()) << ", rtol "
       << num(sim.at("dae").at("rtol").get<double>(), "%g") << ", atol " << num(sim.at("dae").at("atol").get<double>(), "%g")
       << newton_coefficient_text(sim.at("dae")) << "</td></tr>\n"
       << "<tr><th>ODE plant</th><td>Boost.Odeint " << esc(sim.at("ode").at("stepper").get<std::string>()) << ", rtol "
       << num(sim.at("ode").at("rtol").get<double>(), "%g") << ", atol " << num(sim.at("ode").at("atol").get<double>(), "%g") << "</td></tr>\n"
       << "</table>\n</section>\n";
  }

  void row(const std::string& what, const std::string& dae, const std::string& ode, const std::string& limit, const std::string& result) {
    o_ << "<tr><th>" << what << "</th><td class=\"num\">" << dae << "</td><td class=\"num\">" << ode << "</td><td class=\"num\">" << limit
       << "</td><td class=\"" << result << "\">" << result << "</td></tr>\n";
  }
  void shared_row(const std::string& what, const std::string& value, const std::string& limit, const std::string& result) {
    o_ << "<tr><th>" << what << "</th><td class=\"num\" colspan=\"2\">" << value << "</td><td class=\"num\">" << limit << "</td><td class=\""
       << result << "\">" << result << "</td></tr>\n";
  }

  /// Every judged check with its value, limit and mark (summaries from
  /// before the two verdicts have none: the section is left out).
  void checks_table() {
    if (!s_.contains("checks") || !s_.at("checks").is_array()) return;
    o_ << "<section id=\"checks\">\n<h2>Checks</h2>\n<table id=\"checks-table\">\n"
       << "<tr><th>kind</th><th>check</th><th>value</th><th>limit</th><th>result</th></tr>\n";
    for (const json& c : s_.at("checks")) {
      const std::string unit = c.at("unit").get<std::string>();
      const double v = c.at("value").is_null() ? 0.0 : c.at("value").get<double>(), lim = c.at("limit").get<double>();
      const std::string value = c.at("value").is_null() ? std::string("never")
                                : unit == "rad"          ? rad_deg(v, "%.4g")
                                                         : num(v, "%.4g") + (unit.empty() ? "" : " " + unit);
      const std::string limit = unit == "rad" ? rad_deg(lim, "%.4g") : num(lim, "%.4g") + (unit.empty() ? "" : " " + unit);
      const std::string bound = c.at("bound").get<std::string>() == "at_most" ? "&#8804; " : "&#8805; ";
      const std::string status = c.at("status").get<std::string>();
      o_ << "<tr><td>" << esc(c.at("kind").get<std::string>()) << "</td><td>" << esc(c.at("label").get<std::string>())
         << " <span class=\"muted\">(" << esc(c.at("name").get<std::string>()) << ")</span></td><td class=\"num\">" << esc(value)
         << "</td><td class=\"num\">" << bound << esc(limit)
         << "</td><td class=\"" << (status == "not_checked" ? "muted" : status) << "\">" << esc(status)
         << (c.contains("note") ? " <span class=\"muted\">(" + esc(c.at("note").get<std::string>()) + ")</span>" : "") << "</td></tr>\n";
    }
    o_ << "</table>\n</section>\n";
  }

  void metrics() {
    const json& m = s_.at("metrics");
    const json& checks = sc_.at("checks");
    const json& dae_stats = s_.at("solver").at("dae");
    const json& ode_stats = s_.at("solver").at("ode");
    constexpr double kDegToRad = std::numbers::pi / 180.0;
    const Vec2 target(sc_.at("target").at("q_deg").at(0).get<double>() * kDegToRad, sc_.at("target").at("q_deg").at(1).get<double>() * kDegToRad);
    const PlantFigures pd = plant_figures(run_.dae, dae_stats, target), po = plant_figures(run_.ode, ode_stats, target);
    const std::string dash = "&#8212;";
    auto ran = [&](const PlantFigures& f, double v, const char* fmt = "%.3g") { return f.ran ? num(v, fmt) : dash; };

    checks_table();
    o_ << "<section id=\"metrics\">\n<h2>Metrics</h2>\n<table id=\"metric-table\">\n"
       << "<tr><th>quantity</th><th>DAE plant</th><th>ODE plant</th><th>threshold</th><th>check</th></tr>\n";
    row("status", esc(dae_stats.at("status").get<std::string>()), esc(ode_stats.at("status").get<std::string>()), "complete",
        s_.at("complete").get<bool>() ? "pass" : "fail");
    row("t reached [s]", num(dae_stats.at("t_reached").get<double>(), "%g"), num(ode_stats.at("t_reached").get<double>(), "%g"),
        num(sc_.at("simulation").at("t_end").get<double>(), "%g"), "");
    row("position drift max |phi| [m]", num(m.at("max_constraint_drift_position").get<double>()), "exact by construction",
        num(checks.at("max_constraint_drift").get<double>()), failed_class("max_constraint_drift_position"));
    row("velocity drift max |Phi_q dq'| [m/s]", num(m.at("max_constraint_drift_velocity").get<double>()), "exact by construction",
        num(checks.at("max_velocity_drift").get<double>()), failed_class("max_constraint_drift_velocity"));
    shared_row("model disagreement max |q'_DAE - q'_ODE|", rad_deg(m.at("max_model_disagreement_q").get<double>()),
               rad_deg(checks.at("max_model_disagreement").get<double>()), failed_class("max_model_disagreement_q"));
    shared_row("velocity disagreement max |dq'_DAE - dq'_ODE| [rad/s]", num(m.at("max_model_disagreement_dq").get<double>()), dash, "");
    shared_row("torque disagreement max |u_DAE - u_ODE| [N m]", num(m.at("max_torque_disagreement").get<double>()), dash, "");
    const std::string energy_check = worst(failed_class("energy_balance_dae"), failed_class("energy_balance_ode"));
    row("energy balance, worst output interval |dE - dW| / (E_ref + |E - E0| + |dE| + |dW|)",
        num(m.at("energy_balance_dae").get<double>()), num(m.at("energy_balance_ode").get<double>()),
        "DAE " + num(checks.at("max_energy_balance_dae").get<double>()) + ", ODE " + num(checks.at("max_energy_balance_ode").get<double>()),
        energy_check);
    row("energy residual over the whole run max |E - E0 - W| [J]", num(m.at("energy_balance_residual_dae").get<double>()),
        num(m.at("energy_balance_residual_ode").get<double>()), dash, "");
    row("energy reference E_ref [J]", num(m.at("energy_reference").get<double>()), num(m.at("energy_reference").get<double>()), dash, "");
    const std::string tol = rad_deg(checks.at("settle_tolerance").get<double>(), "%g");
    row("settling time to |q - q_d| &#8804; " + tol + " [s]", settle(m.at("settling_time_dae")), settle(m.at("settling_time_ode")), dash, "");
    auto ran_angle = [&](const PlantFigures& f, double v) { return f.ran ? rad_deg(v) : dash; };
    row("final error max_i |q_i - q_d,i| at the last row", ran_angle(pd, pd.final_error), ran_angle(po, po.final_error), dash, "");
    row("peak torque max |u_i| [N m]", ran(pd, pd.peak_torque), ran(po, po.peak_torque), dash, "");
    row("peak joint velocity max ||(dq1, dq2)|| [rad/s]", ran(pd, pd.peak_velocity), ran(po, po.peak_velocity), dash, "");
    row("least singularity margin |sin(q1 + q3 - q2 - q4)|", ran(pd, pd.min_margin), ran(po, po.min_margin),
        num(sc_.contains("robot") ? sc_.at("robot").at("singularity_threshold").get<double>() : model::Parameters{}.singularity_threshold, "%g"),
        "");
    if (m.contains("premise")) {
      const json& p = m.at("premise");
      const bool holds = p.at("assumption1_holds").get<bool>();
      shared_row("Assumption 1: peak ||dq|| against the design's k_v [rad/s]",
                 num(p.at("peak_velocity").get<double>()) + " against " + num(p.at("velocity_bound").get<double>()) + (holds ? " (holds)" : " (violated)"),
                 "&#8804; k_v", holds ? "pass" : "premise violated");
      shared_row("largest relative increase of V2 between samples", num(p.at("max_v2_increase").get<double>()), "&#8804; 0", "");
    }
    if (m.contains("replay")) {
      shared_row("replay: ODE driven by the DAE's torques, max |q' difference| [rad]",
                 num_or_dash(m.at("replay").at("disagreement_q")) + " (" + esc(m.at("replay").at("status").get<std::string>()) + ")", dash, "");
    }
    o_ << "</table>\n<p class=\"muted\">Thresholds are the scenario's <code>checks</code>; only the rows with a check decide the "
          "verdict. The peak velocity is over each plant's rows and accepted solver steps; the other figures are read from its "
          "rows.</p>\n</section>\n";
  }

  static std::string worst(const std::string& a, const std::string& b) { return a == "fail" || b == "fail" ? "fail" : "pass"; }
  static std::string settle(const json& v) { return v.is_number() ? num(v.get<double>(), "%.4g") : "never"; }

  void linkage() {
    const Table& t = run_.dae.rows() > 0 ? run_.dae : run_.ode;
    const model::Parameters p = robot_of(sc_);
    const std::size_t n = t.rows();
    o_ << "<section id=\"linkage\">\n<h2>The linkage</h2>\n";
    if (n == 0) {
      o_ << "<p class=\"notice\">No rows to animate.</p>\n</section>\n";
      return;
    }
    // every row as t, A1, A2, E along arm A, E along arm B (world frame, y up)
    using Pose = std::array<double, 9>;
    auto pose = [&](double time, const Vec4& q) {
      const Vec2 ea = model::calc_effector_position(p, q, model::Arm::a);
      const Vec2 eb = model::calc_effector_position(p, q, model::Arm::b);
      return Pose{time, p.links[0].length * std::cos(q(0)), p.links[0].length * std::sin(q(0)),
                  p.base_distance + p.links[1].length * std::cos(q(1)), p.links[1].length * std::sin(q(1)), ea(0), ea(1), eb(0), eb(1)};
    };
    std::vector<Pose> rows;
    double xmin = -0.05, xmax = p.base_distance + 0.05, ymin = -0.05, ymax = 0.05;
    for (std::size_t k = 0; k < n; ++k) {
      rows.push_back(pose(t["t"][k], Vec4(t["q1"][k], t["q2"][k], t["q3"][k], t["q4"][k])));
      const Pose& r = rows.back();
      xmin = std::min({xmin, r[1], r[3], r[5]}), xmax = std::max({xmax, r[1], r[3], r[5]});
      ymin = std::min({ymin, r[2], r[4], r[6]}), ymax = std::max({ymax, r[2], r[4], r[6]});
    }
    // Frames by motion, not by time: 80 % of them evenly along the path of
    // the elbows and the end effector, 20 % evenly in time, so a 12 ms move
    // in a 1 s run gets most frames and a hold still shows its clock.
    std::vector<double> progress(n, 0.0);
    {
      std::vector<double> moved(n, 0.0);
      for (std::size_t k = 1; k < n; ++k) {
        double d = 0.0;
        for (std::size_t i = 1; i < 7; i += 2) d += std::hypot(rows[k][i] - rows[k - 1][i], rows[k][i + 1] - rows[k - 1][i + 1]);
        moved[k] = moved[k - 1] + d;
      }
      const double span = rows.back()[0] - rows.front()[0];
      for (std::size_t k = 0; k < n; ++k) {
        const double by_motion = moved.back() > 0.0 ? moved[k] / moved.back() : 0.0;
        const double by_time = span > 0.0 ? (rows[k][0] - rows.front()[0]) / span : 0.0;
        progress[k] = 0.8 * by_motion + 0.2 * by_time;
      }
      if (moved.back() <= 0.0 && span > 0.0) {
        for (std::size_t k = 0; k < n; ++k) progress[k] = (rows[k][0] - rows.front()[0]) / span;
      }
    }
    std::vector<Pose> frames;
    std::ostringstream path;
    path.precision(5);
    constexpr std::size_t kFrames = 400;
    for (std::size_t k = 0, next = 0; k < n; ++k) {
      const bool due = k == 0 || k + 1 == n || progress[k] * static_cast<double>(kFrames - 1) >= static_cast<double>(next);
      if (!due) continue;
      frames.push_back(rows[k]);
      path << (frames.size() == 1 ? "M" : " L") << rows[k][5] << "," << rows[k][6];
      next = static_cast<std::size_t>(std::floor(progress[k] * static_cast<double>(kFrames - 1))) + 1;
    }
    const double pad = 0.06;
    xmin -= pad, xmax += pad, ymin -= pad, ymax += pad;
    o_ << "<figure id=\"fig-linkage\">\n<svg id=\"linkage-svg\" xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"" << num(xmin, "%.4f") << " "
       << num(-ymax, "%.4f") << " " << num(xmax - xmin, "%.4f") << " " << num(ymax - ymin, "%.4f") << "\">\n"
       << "<title>The five-bar over the run</title>\n<g transform=\"scale(1,-1)\" stroke-linecap=\"round\">\n"
       << "<line x1=\"0\" y1=\"0\" x2=\"" << num(p.base_distance, "%.4f") << "\" y2=\"0\" stroke=\"#999\" stroke-width=\"0.012\"/>\n";
    // five ghost snapshots, evenly spaced along the end effector's path
    // (evenly in time they would all sit at the set point of a fast move)
    std::vector<double> travelled(frames.size(), 0.0);
    for (std::size_t k = 1; k < frames.size(); ++k) {
      travelled[k] = travelled[k - 1] + std::hypot(frames[k][5] - frames[k - 1][5], frames[k][6] - frames[k - 1][6]);
    }
    for (int g = 0; g < 5; ++g) {
      const double at = travelled.back() * g / 4.0;
      const auto k = static_cast<std::size_t>(std::lower_bound(travelled.begin(), travelled.end(), at) - travelled.begin());
      const auto& f = frames[std::min(k, frames.size() - 1)];
      o_ << "<polyline class=\"ghost\" fill=\"none\" stroke=\"#bbb\" stroke-width=\"0.006\" points=\"0,0 " << num(f[1], "%.4f") << ","
         << num(f[2], "%.4f") << " " << num(f[5], "%.4f") << "," << num(f[6], "%.4f") << " " << num(f[3], "%.4f") << "," << num(f[4], "%.4f")
         << " " << num(p.base_distance, "%.4f") << ",0\"/>\n";
    }
    // the target configuration, dashed green, where it can be assembled
    try {
      const Vec2 qd(sc_.at("target").at("q_deg").at(0).get<double>() * std::numbers::pi / 180.0,
                    sc_.at("target").at("q_deg").at(1).get<double>() * std::numbers::pi / 180.0);
      const Pose g = pose(0.0, model::calc_sigma(p, qd));
      o_ << "<polyline id=\"linkage-target\" fill=\"none\" stroke=\"#2e7d32\" stroke-width=\"0.007\" stroke-dasharray=\"0.02 0.012\" "
            "points=\"0,0 "
         << num(g[1], "%.4f") << "," << num(g[2], "%.4f") << " " << num(g[5], "%.4f") << "," << num(g[6], "%.4f") << " " << num(g[3], "%.4f")
         << "," << num(g[4], "%.4f") << " " << num(p.base_distance, "%.4f") << ",0\"/>\n";
    } catch (const std::exception&) {
      // a target that cannot be assembled was refused before the run; nothing to draw
    }
    o_ << "<path id=\"effector-path\" d=\"" << path.str() << "\" fill=\"none\" stroke=\"#ff7f0e\" stroke-width=\"0.005\"/>\n";
    // a 0.1 m scale bar at the lower left
    o_ << "<line id=\"linkage-scale\" x1=\"" << num(xmin + 0.03, "%.4f") << "\" y1=\"" << num(ymin + 0.03, "%.4f") << "\" x2=\""
       << num(xmin + 0.13, "%.4f") << "\" y2=\"" << num(ymin + 0.03, "%.4f") << "\" stroke=\"#333\" stroke-width=\"0.004\"/>\n";
    const auto& f0 = frames.front();
    auto line = [&](const char* id, const char* colour, double x1, double y1, double x2, double y2) {
      o_ << "<line id=\"" << id << "\" x1=\"" << num(x1, "%.4f") << "\" y1=\"" << num(y1, "%.4f") << "\" x2=\"" << num(x2, "%.4f") << "\" y2=\""
         << num(y2, "%.4f") << "\" stroke=\"" << colour << "\" stroke-width=\"0.014\"/>\n";
    };
    line("link1", "#1f77b4", 0, 0, f0[1], f0[2]);
    line("link2", "#d62728", p.base_distance, 0, f0[3], f0[4]);
    line("link3", "#1f77b4", f0[1], f0[2], f0[5], f0[6]);
    line("link4", "#d62728", f0[3], f0[4], f0[7], f0[8]);
    o_ << "<circle cx=\"0\" cy=\"0\" r=\"0.012\" fill=\"#333\"/><circle cx=\"" << num(p.base_distance, "%.4f")
       << "\" cy=\"0\" r=\"0.012\" fill=\"#333\"/>\n"
       << "<circle id=\"effector\" cx=\"" << num(f0[5], "%.4f") << "\" cy=\"" << num(f0[6], "%.4f") << "\" r=\"0.012\" fill=\"#ff7f0e\"/>\n"
       << "</g>\n<text x=\"" << num(xmin + 0.08, "%.4f") << "\" y=\"" << num(-(ymin + 0.045), "%.4f")
       << "\" font-size=\"0.03\" text-anchor=\"middle\" fill=\"#333\">0.1 m</text>\n</svg>\n"
       << "<div class=\"controls\"><button type=\"button\" id=\"linkage-play\">Play</button>"
       << "<input type=\"range\" id=\"linkage-slider\" min=\"0\" max=\"" << frames.size() - 1 << "\" value=\"0\" step=\"1\"/>"
       << "<span id=\"linkage-time\">t = " << num(f0[0], "%.3f") << " s</span></div>\n"
       << "<figcaption>The robot as the " << (&t == &run_.dae ? "DAE" : "ODE") << " plant moved it (" << frames.size()
       << " frames, spaced by motion: most along the move, a fifth evenly in time, so Play runs at an even pace of "
          "motion and the clock shows the simulated time): links 1, 3 blue, links 2, 4 red, the end-effector path orange, "
          "the target configuration dashed green, five snapshots in grey. Play or drag the slider.</figcaption>\n</figure>\n";
    o_ << "<script type=\"application/json\" id=\"linkage-data\">{\"c\":" << num(p.base_distance, "%.6g") << ",\"frames\":[";
    for (std::size_t k = 0; k < frames.size(); ++k) {
      o_ << (k ? "," : "") << "[";
      for (std::size_t i = 0; i < 9; ++i) o_ << (i ? "," : "") << num(frames[k][i], "%.6g");
      o_ << "]";
    }
    o_ << "]}</script>\n</section>\n";
  }

  void solver() {
    o_ << "<section id=\"solver\">\n<h2>Solver statistics</h2>\n<table id=\"solver-table\">\n"
       << "<tr><th>plant</th><th>method</th><th>status</th><th>t reached [s]</th><th>steps</th><th>residual / RHS evaluations</th>"
       << "<th>Jacobian evaluations</th><th>error-test failures</th><th>nonlinear failures</th><th>wall time [ms]</th></tr>\n";
    for (const char* plant : {"dae", "ode"}) {
      const json& p = s_.at("solver").at(plant);
      const bool dae = std::string(plant) == "dae";
      o_ << "<tr><th>" << (dae ? "DAE (IDA)" : "ODE (Odeint)") << "</th><td>" << esc(p.at("method").get<std::string>()) << "</td><td>"
         << esc(p.at("status").get<std::string>()) << "</td><td class=\"num\">" << num(p.at("t_reached").get<double>(), "%g") << "</td><td class=\"num\">"
         << p.at("steps").dump() << "</td><td class=\"num\">" << p[dae ? "residual_evals" : "rhs_evals"].dump() << "</td><td class=\"num\">"
         << p.at("jacobian_evals").dump() << "</td><td class=\"num\">" << (dae ? p.at("error_test_failures").dump() : "&#8212;")
         << "</td><td class=\"num\">" << (dae ? p.at("nonlinear_failures").dump() : "&#8212;") << "</td><td class=\"num\">"
         << num(p.at("wall_time_s").get<double>() * 1e3, "%.3g") << "</td></tr>\n";
    }
    o_ << "</table>\n<p class=\"muted\">Wall time is the integration alone, as measured during this run; "
          "docs/benchmarks.md has medians.</p>\n</section>\n";
  }

  void script() {
    o_ << "<script>//<![CDATA[\n" << R"JS((function () {
  'use strict';
  var body = document.body;
  window.addEventListener('error', function (e) { body.setAttribute('data-js-error', String(e.message)); });
  var data = JSON.parse(document.getElementById('linkage-data').textContent);
  var frames = data.frames;
  var slider = document.getElementById('linkage-slider');
  var button = document.getElementById('linkage-play');
  var label = document.getElementById('linkage-time');
  function setLine(id, x1, y1, x2, y2) {
    var l = document.getElementById(id);
    l.setAttribute('x1', x1); l.setAttribute('y1', y1); l.setAttribute('x2', x2); l.setAttribute('y2', y2);
  }
  function show(k) {
    var f = frames[k];
    setLine('link1', 0, 0, f[1], f[2]);
    setLine('link2', data.c, 0, f[3], f[4]);
    setLine('link3', f[1], f[2], f[5], f[6]);
    setLine('link4', f[3], f[4], f[7], f[8]);
    var e = document.getElementById('effector');
    e.setAttribute('cx', f[5]); e.setAttribute('cy', f[6]);
  }
  // frames are spaced by motion: Play shows the next one every 40 ms
)JS" << linkage_player_script() << R"JS(})();
)JS" << "//]]></script>\n";
  }
};

}  // namespace

std::string render_report(const RunFiles& run, const std::vector<FigureSpec>& specs, const DrawResult& figures) {
  return Page(run).render(specs, figures);
}

std::filesystem::path write_report(const std::filesystem::path& dir, const std::string& gnuplot) {
  const RunFiles run = read_run(dir);
  return write_run_page(
      dir, [&] { return figure_specs(run); },
      [&](const std::vector<FigureSpec>& specs, const DrawResult& figures) { return render_report(run, specs, figures); }, gnuplot);
}

std::filesystem::path write_run_page(const std::filesystem::path& dir, const std::function<std::vector<FigureSpec>()>& specs_of,
                                     const std::function<std::string(const std::vector<FigureSpec>&, const DrawResult&)>& render,
                                     const std::string& gnuplot) {
  try {
    const std::vector<FigureSpec> specs = specs_of();
    const DrawResult figures = draw_figures(specs, gnuplot);
    const std::filesystem::path page = dir / "report.html";
    validation::write_file_atomically(page, render(specs, figures));
    return page;
  } catch (const nlohmann::json::exception& e) {
    // an entry missing from summary.json or of the wrong type
    throw RunFilesError((dir / "summary.json").string() + ": " + e.what());
  } catch (const RunFilesError& e) {
    // a column missing from one of the CSVs
    throw RunFilesError(dir.string() + ": " + e.what());
  }
}

}  // namespace fivebar::report
