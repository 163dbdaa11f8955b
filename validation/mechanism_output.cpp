#include "validation/mechanism_output.hpp"

#include <algorithm>
#include <cmath>
#include <memory>
#include <sstream>
#include <vector>

#include "model/planar_linkage.hpp"
#include "validation/output.hpp"
#include "validation/run_directory.hpp"

namespace fivebar::validation {
namespace {

using nlohmann::json;

std::string csv_row(const validation::Row& r) {
  std::ostringstream os;
  os.precision(17);
  os << r.t;
  for (Eigen::Index i = 0; i < r.q.size(); ++i) os << "," << r.q(i);
  for (Eigen::Index i = 0; i < r.dq.size(); ++i) os << "," << r.dq(i);
  for (Eigen::Index i = 0; i < r.u.size(); ++i) os << "," << r.u(i);
  for (const double x : r.xi) os << "," << x;
  os << "," << r.energy << "," << r.work << "," << r.closure() << "," << r.velocity_closure();
  for (Eigen::Index i = 0; i < r.lambda.size(); ++i) os << "," << r.lambda(i);  // the DAE's rows only
  os << "\n";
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

  void add(const Row& r) {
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

bool is_revolute(const MechanismFile& f, int i) {
  return f.mechanism->description().joints[model::ix(i)].type == model::LinkageJointType::revolute;
}

std::string coordinate_role(const MechanismFile& f, int i) {
  const std::vector<int>& ind = f.mechanism->independent();
  for (std::size_t k = 0; k < ind.size(); ++k) {
    if (ind[k] == i) return static_cast<int>(k) < f.mechanism->nu() ? "actuated" : "free";
  }
  return "dependent";
}

json describe_mechanism(const MechanismFile& f) {
  const model::PlanarLinkage& m = *f.mechanism;
  auto d = m.make_data();
  json j;
  j["kind"] = "mechanism";
  j["file"] = f.source;
  j["nq"] = m.nq();
  j["nc"] = m.nc();
  j["nu"] = m.nu();
  j["bodies"] = m.description().bodies.size();
  json coords = json::array();
  for (int i = 0; i < m.nq(); ++i) {
    coords.push_back({{"name", m.coordinate_names()[model::ix(i)]},
                      {"joint", is_revolute(f, i) ? "revolute" : "prismatic"},
                      {"role", coordinate_role(f, i)},
                      {"value", f.configuration(i)},
                      {"unit", is_revolute(f, i) ? "rad" : "m"}});
  }
  j["coordinates"] = coords;
  j["assembly"] = {{"newton_iterations", f.assembly.iterations}, {"max_abs_phi", f.assembly.residual}};
  j["singularity_measure"] = m.nc() > 0 ? m.singularity_measure(f.configuration, *d) : 1.0;
  j["potential_energy"] = m.potential_energy(f.configuration, *d);
  return j;
}

std::string mechanism_csv_header(const MechanismFile& f, const MechanismRunOptions& o, bool dae) {
  const model::PlanarLinkage& m = *f.mechanism;
  std::string h = "t";
  for (const std::string& n : m.coordinate_names()) h += ",q_" + n;
  for (const std::string& n : m.coordinate_names()) h += ",v_" + n;
  for (int k = 0; k < m.nu(); ++k) h += ",u_" + m.coordinate_names()[model::ix(m.independent()[model::ix(k)])];
  if (const auto law = make_mechanism_law(f, o)) {
    for (int k = 0; k < law->state_size(); ++k) h.append(",").append(law->state_name(k));
  }
  h += ",energy,work,closure,velocity_closure";
  if (dae) {
    for (int k = 0; k < m.nc(); ++k) h += plant::numbered_name(",lambda", k + 1);
  }
  return h + "\n";
}

json make_mechanism_summary(const MechanismFile& f, const MechanismRunOptions& o, const MechanismRunResult& r) {
  json summary = describe_mechanism(f);
  summary["run"] = {{"t_end", o.t_end}, {"output_dt", o.output_dt}, {"rtol", o.rtol}, {"rows", r.rows},
                    {"formulation", dae::to_string(o.formulation)}, {"ode_stepper", ode::to_string(ode_stepper_of(o))}};
  // the input law, in SI units (rad or m for the targets)
  if (o.pd) {
    summary["input"] = {{"law", o.pd->gravity ? "pd_gravity" : "pd"}, {"kp", o.pd->kp}, {"kd", o.pd->kd}, {"target", o.pd->target}};
  } else if (o.compensator) {
    const controller::OutputFeedbackGains& g = o.compensator->gains;
    summary["input"] = {{"law", "compensator"}, {"L", g.L}, {"a", g.a}, {"b", g.b}, {"c1", g.c1}, {"target", o.compensator->target}};
  } else {
    summary["input"] = {{"law", o.input || o.law ? "user" : "none"}};
  }
  // a model-based law on a model of its own (a scenario's controller.model)
  if (o.controller_model) summary["input"]["own_model"] = true;
  summary["plants"] = {{"dae", {{"status", r.dae_status}, {"reason", r.dae_reason}, {"t_reached", r.dae_t}}},
                       {"ode", {{"status", r.ode_status}, {"reason", r.ode_reason}, {"t_reached", r.ode_t}}}};
  auto metrics = [](const MechanismMetrics& m) {
    auto value = [](const std::optional<double>& x) { return x ? json(*x) : json(nullptr); };
    return json{{"peak_input", m.peak_input},
                {"peak_velocity", m.peak_velocity},
                {"min_margin", m.min_margin},
                {"final_error", value(m.final_error)},
                {"settling_time", value(m.settling_time)}};
  };
  // a plant that did not run has no metrics (null)
  summary["metrics"] = {{"dae", r.dae_status == "not_run" ? json(nullptr) : metrics(r.dae_metrics)},
                        {"ode", r.ode_status == "not_run" ? json(nullptr) : metrics(r.ode_metrics)},
                        {"settle_tolerance", kMechanismSettleTolerance}};
  json checks = json::array();
  for (const MechanismCheck& c : r.checks) {
    // a requirement never met (never settled) has value +inf: null in JSON
    checks.push_back({{"name", c.name},
                      {"kind", c.kind},
                      {"label", c.label},
                      {"value", std::isfinite(c.value) ? json(c.value) : json(nullptr)},
                      {"limit", c.limit},
                      {"status", c.status},
                      {"note", c.note}});
  }
  summary["checks"] = checks;
  summary["controller_verdict"] = r.controller_verdict;
  summary["verdict"] = r.verdict;
  return summary;
}

MechanismOutputs write_mechanism_run(const MechanismFile& f, const MechanismRunOptions& o, const std::filesystem::path& dir, bool force,
                                     const std::function<void(const std::filesystem::path&)>& finish,
                                     const std::function<void(const std::string&, const Row&)>& on_row) {
  validate_mechanism_run(f, o);
  RunDirectory out(dir, force);
  OutputFile dae_csv(out.staging() / "dae.csv"), ode_csv(out.staging() / "ode.csv");
  dae_csv.write(mechanism_csv_header(f, o, true));
  ode_csv.write(mechanism_csv_header(f, o, false));
  const long expected_rows = std::lround(o.t_end / o.output_dt) + 1;
  FrameRecorder dae_frames(*f.mechanism, expected_rows), ode_frames(*f.mechanism, expected_rows);
  MechanismOutputs result;
  MechanismRunResult& r = result.result;
  r = run_mechanism(f, o, [&](const std::string& plant, const Row& row) {
    const bool dae = plant == "dae";
    (dae ? dae_csv : ode_csv).write(csv_row(row));
    (dae ? dae_frames : ode_frames).add(row);
    if (on_row) on_row(plant, row);
  });
  dae_csv.close();
  ode_csv.close();
  // the drawing follows the plant that got further (the DAE on a tie)
  const bool dae_drawn = dae_frames.rows() >= ode_frames.rows();
  OutputFile drawing(out.staging() / "linkage.json");
  drawing.write((dae_drawn ? dae_frames.to_json("dae") : ode_frames.to_json("ode")).dump() + "\n");
  drawing.close();
  json& summary = result.summary;
  summary = make_mechanism_summary(f, o, r);
  // the files' sizes and digests, so that `fivebar report` can tell a file of another run
  const RunRecord record{out.run_id(), {{"dae.csv", dae_frames.rows(), dae_csv.bytes(), dae_csv.digest()},
                                        {"ode.csv", ode_frames.rows(), ode_csv.bytes(), ode_csv.digest()},
                                        {"linkage.json", 0, drawing.bytes(), drawing.digest()}}};
  summary["run"].update(run_record_json(record));
  OutputFile s(out.staging() / "summary.json");
  s.write(summary.dump(2) + "\n");
  s.close();
  if (finish) finish(out.staging());
  out.commit();
  return result;
}

}  // namespace fivebar::validation
