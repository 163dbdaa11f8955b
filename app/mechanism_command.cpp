#include "app/mechanism_command.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <numbers>
#include <sstream>

#include <nlohmann/json.hpp>

#include "app/exit_codes.hpp"
#include "report/mechanism_report.hpp"
#include "validation/mechanism_file.hpp"
#include "validation/mechanism_run.hpp"
#include "validation/output.hpp"
#include "validation/run_directory.hpp"

namespace fivebar::app {
namespace {

using nlohmann::json;
using validation::MechanismFile;

constexpr double kRadToDeg = 180.0 / std::numbers::pi;

bool revolute(const MechanismFile& f, int i) {
  return f.mechanism->description().joints[model::ix(i)].type == model::LinkageJointType::revolute;
}

std::string role(const MechanismFile& f, int i) {
  const std::vector<int>& ind = f.mechanism->independent();
  for (std::size_t k = 0; k < ind.size(); ++k) {
    if (ind[k] == i) return static_cast<int>(k) < f.mechanism->nu() ? "actuated" : "free";
  }
  return "dependent";
}

json describe(const MechanismFile& f) {
  const model::PlanarLinkage& m = *f.mechanism;
  auto d = m.make_data();
  json j;
  j["file"] = f.source;
  j["nq"] = m.nq();
  j["nc"] = m.nc();
  j["nu"] = m.nu();
  j["bodies"] = m.description().bodies.size();
  json coords = json::array();
  for (int i = 0; i < m.nq(); ++i) {
    coords.push_back({{"name", m.coordinate_names()[model::ix(i)]},
                      {"joint", revolute(f, i) ? "revolute" : "prismatic"},
                      {"role", role(f, i)},
                      {"value", f.configuration(i)},
                      {"unit", revolute(f, i) ? "rad" : "m"}});
  }
  j["coordinates"] = coords;
  j["assembly"] = {{"newton_iterations", f.assembly.iterations}, {"max_abs_phi", f.assembly.residual}};
  j["singularity_measure"] = m.nc() > 0 ? m.singularity_measure(f.configuration, *d) : 1.0;
  j["potential_energy"] = m.potential_energy(f.configuration, *d);
  return j;
}

void print_description(const json& j) {
  std::cout << "mechanism " << j["file"].get<std::string>() << ": " << j["nq"] << " coordinates, " << j["nc"]
            << " closure equations, " << j["nu"] << " actuators, " << j["bodies"] << " bodies\n";
  std::cout << "  assembled in " << j["assembly"]["newton_iterations"] << " Newton iterations, max |phi| = "
            << j["assembly"]["max_abs_phi"].get<double>() << "\n";
  std::cout << "  singularity measure " << j["singularity_measure"].get<double>() << ", potential energy "
            << j["potential_energy"].get<double>() << " J\n";
  for (const json& c : j["coordinates"]) {
    const bool deg = c["unit"] == "rad";
    std::cout << "  " << std::left << std::setw(12) << c["name"].get<std::string>() << std::setw(11)
              << c["joint"].get<std::string>() << std::setw(10) << c["role"].get<std::string>() << std::right << std::setw(14)
              << (deg ? c["value"].get<double>() * kRadToDeg : c["value"].get<double>()) << (deg ? " deg" : " m") << "\n";
  }
}

std::string csv_header(const MechanismFile& f) {
  const model::PlanarLinkage& m = *f.mechanism;
  std::string h = "t";
  for (const std::string& n : m.coordinate_names()) h += ",q_" + n;
  for (const std::string& n : m.coordinate_names()) h += ",v_" + n;
  for (int k = 0; k < m.nu(); ++k) h += ",u_" + m.coordinate_names()[model::ix(m.independent()[model::ix(k)])];
  return h + ",energy,work,closure,velocity_closure\n";
}

std::string csv_row(const validation::MechanismRow& r) {
  std::ostringstream os;
  os.precision(17);
  os << r.t;
  for (Eigen::Index i = 0; i < r.q.size(); ++i) os << "," << r.q(i);
  for (Eigen::Index i = 0; i < r.v.size(); ++i) os << "," << r.v(i);
  for (Eigen::Index i = 0; i < r.u.size(); ++i) os << "," << r.u(i);
  os << "," << r.energy << "," << r.work << "," << r.closure << "," << r.velocity_closure << "\n";
  return os.str();
}

/// The linkage's drawing over a run (linkage.json, docs/mechanisms.md): the
/// outline's world points at every stride-th row of one plant and at its
/// last row, for the report's animation.
class FrameRecorder {
 public:
  FrameRecorder(const model::PlanarLinkage& m, long expected_rows)
      : m_(m), outline_(model::linkage_outline(m.description())), data_(m.make_data()),
        stride_(std::max(1L, (expected_rows + kFrames - 1) / kFrames)) {}

  void add(const validation::MechanismRow& r) {
    if (rows_++ % stride_ == 0) {
      frames_.push_back(frame(r.t, r.q));
      last_in_ = true;
    } else {
      last_t_ = r.t;  // only what a frame needs: the row's time and coordinates
      last_q_ = r.q;
      last_in_ = false;
    }
  }
  long rows() const { return rows_; }

  json to_json(const std::string& plant) {
    if (!last_in_) frames_.push_back(frame(last_t_, last_q_));
    last_in_ = true;
    json bodies = json::array();
    for (std::size_t b = 0; b < outline_.bodies.size(); ++b) {
      bodies.push_back({{"name", m_.description().bodies[b].name}, {"points", outline_.bodies[b].size()}});
    }
    json ground = json::array();
    for (const Vec2& p : outline_.ground) ground.push_back({p(0), p(1)});
    return {{"plant", plant}, {"bodies", bodies}, {"ground", ground}, {"frames", frames_}};
  }

 private:
  static constexpr long kFrames = 400;
  json frame(double t, const model::VecX& q) {
    json f = json::array({t});
    for (const std::vector<Vec2>& body : m_.outline_positions(q, outline_, *data_)) {
      for (const Vec2& p : body) f.push_back(p(0)), f.push_back(p(1));
    }
    return f;
  }
  const model::PlanarLinkage& m_;
  model::LinkageOutline outline_;
  std::unique_ptr<model::MechanismData> data_;
  long stride_;
  long rows_ = 0;
  json frames_ = json::array();
  double last_t_ = 0.0;
  model::VecX last_q_;
  bool last_in_ = true;
};

}  // namespace

int run_mechanism_command(const MechanismArgs& args) {
  const MechanismFile f = validation::parse_mechanism_file(args.file);
  json summary = describe(f);
  summary["kind"] = "mechanism";
  if (args.t_end <= 0.0) {
    if (!args.out.empty()) throw std::invalid_argument("--out needs --t-end (a run to write)");
    if (args.as_json) std::cout << summary.dump(2) << "\n";
    else print_description(summary);
    return kExitOk;
  }
  validation::MechanismRunOptions o;
  o.t_end = args.t_end;
  o.output_dt = args.dt;
  o.rtol = args.rtol;
  o.max_steps = args.max_steps;
  if (!args.kp.empty() || !args.kd.empty() || !args.target_deg.empty()) {
    validation::MechanismPd pd{args.kp, args.kd, args.target_deg};
    // targets in degrees for revolute joints, metres for prismatic ones
    for (std::size_t k = 0; k < pd.target.size() && k < static_cast<std::size_t>(f.mechanism->nu()); ++k) {
      if (revolute(f, f.mechanism->independent()[k])) pd.target[k] /= kRadToDeg;
    }
    o.pd = pd;
  }
  validation::validate_mechanism_run(f, o);
  if (args.out.empty()) throw std::invalid_argument("--t-end needs --out DIR (where dae.csv, ode.csv and summary.json go)");
  validation::RunDirectory dir(args.out, args.force);
  validation::OutputFile dae_csv(dir.staging() / "dae.csv"), ode_csv(dir.staging() / "ode.csv");
  const std::string header = csv_header(f);
  dae_csv.write(header);
  ode_csv.write(header);
  const long expected_rows = std::lround(o.t_end / o.output_dt) + 1;
  FrameRecorder dae_frames(*f.mechanism, expected_rows), ode_frames(*f.mechanism, expected_rows);
  const validation::MechanismRunResult r = validation::run_mechanism(f, o, [&](const std::string& plant, const validation::MechanismRow& row) {
    const bool dae = plant == "dae";
    (dae ? dae_csv : ode_csv).write(csv_row(row));
    (dae ? dae_frames : ode_frames).add(row);
  });
  dae_csv.close();
  ode_csv.close();
  // the drawing follows the plant that got further (the DAE on a tie)
  const bool dae_drawn = dae_frames.rows() >= ode_frames.rows();
  validation::OutputFile drawing(dir.staging() / "linkage.json");
  drawing.write((dae_drawn ? dae_frames.to_json("dae") : ode_frames.to_json("ode")).dump() + "\n");
  drawing.close();
  // the files' sizes and digests, so that `fivebar report` can tell a file of another run
  validation::RunRecord record{dir.run_id(), {{"dae.csv", dae_frames.rows(), dae_csv.bytes(), dae_csv.digest()},
                                              {"ode.csv", ode_frames.rows(), ode_csv.bytes(), ode_csv.digest()},
                                              {"linkage.json", 0, drawing.bytes(), drawing.digest()}}};
  summary["run"] = validation::run_record_json(record);
  summary["run"].update({{"t_end", o.t_end}, {"output_dt", o.output_dt}, {"rtol", o.rtol}, {"rows", r.rows}});
  summary["plants"] = {{"dae", {{"status", r.dae_status}, {"reason", r.dae_reason}, {"t_reached", r.dae_t}}},
                       {"ode", {{"status", r.ode_status}, {"reason", r.ode_reason}, {"t_reached", r.ode_t}}}};
  json checks = json::array();
  for (const validation::MechanismCheck& c : r.checks) {
    checks.push_back({{"name", c.name}, {"label", c.label}, {"value", c.value}, {"limit", c.limit}, {"status", c.status}, {"note", c.note}});
  }
  summary["checks"] = checks;
  summary["verdict"] = r.verdict;
  validation::OutputFile s(dir.staging() / "summary.json");
  s.write(summary.dump(2) + "\n");
  s.close();
  report::write_mechanism_report(dir.staging());
  dir.commit();
  if (args.as_json) {
    std::cout << summary.dump(2) << "\n";
  } else {
    print_description(summary);
    for (const validation::MechanismCheck& c : r.checks) {
      std::cout << "  " << std::left << std::setw(34) << c.name << std::setw(12) << c.status << std::right << std::setw(12)
                << c.value << " <= " << c.limit << (c.note.empty() ? "" : "  (" + c.note + ")") << "\n";
    }
    if (r.dae_status != "complete") std::cout << "  DAE stopped at t = " << r.dae_t << " s: " << r.dae_reason << "\n";
    if (r.ode_status != "complete") std::cout << "  ODE stopped at t = " << r.ode_t << " s: " << r.ode_reason << "\n";
    std::cout << "verdict: " << r.verdict << " (" << (std::filesystem::path(args.out) / "report.html").string() << ")\n";
  }
  if (r.verdict == "fail") return kExitVerificationFailed;
  return r.verdict == "pass" ? kExitOk : kExitAborted;
}

}  // namespace fivebar::app
