#include "validation/linkage_scenario.hpp"

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "validation/input_file.hpp"
#include "validation/mechanism_output.hpp"
#include "validation/scenario.hpp"
#include "validation/yaml_reader.hpp"

namespace fivebar::validation {
namespace {

/// q or q_deg under node for the coordinates `which` of the file's mechanism, in SI.
std::vector<double> coordinates(const Reader& r, const YAML::Node& node, const std::string& path, const MechanismFile& f,
                                const std::vector<int>& which, const std::string& what) {
  std::vector<bool> revolute;
  for (int j : which) revolute.push_back(is_revolute(f, j));
  return r.coordinates(node, path, revolute, what);
}

/// kp or kd: one number per actuator.
std::vector<double> gains(const Reader& r, const YAML::Node& c, const std::string& key, std::size_t nu) {
  const YAML::Node n = c[key];
  if (!n) r.fail(c, "controller", "missing '" + key + "' (one value per actuated coordinate)");
  if (!n.IsSequence() || n.size() != nu) r.fail(n, "controller." + key, "expected a list of " + std::to_string(nu) + " numbers, one per actuated coordinate");
  std::vector<double> out;
  for (std::size_t k = 0; k < nu; ++k) out.push_back(r.number(n[k], "controller." + key + "[" + std::to_string(k) + "]"));
  return out;
}

}  // namespace

bool is_linkage_scenario_node(const YAML::Node& root) {
  return root.IsMap() && root["robot"] && root["robot"].IsMap() && root["robot"]["kind"] && root["robot"]["kind"].IsScalar() &&
         root["robot"]["kind"].Scalar() == "linkage";
}

bool is_linkage_scenario(const std::string& path) {
  try {
    return is_linkage_scenario_node(YAML::Load(read_bounded_file(path, kMaxScenarioBytes, "scenario file")));
  } catch (const std::exception&) {
    return false;  // the five-bar's reader says what is wrong with it
  }
}

LinkageScenario parse_linkage_scenario_file(const std::string& path) {
  std::string text;
  try {
    text = read_bounded_file(path, kMaxScenarioBytes, "scenario file");
  } catch (const InputFileError& e) {
    throw ScenarioError(e.what());
  }
  return parse_linkage_scenario_node(load_single_document(text, path, "a scenario file"), path, std::filesystem::path(path).parent_path());
}

LinkageScenario parse_linkage_scenario_node(const YAML::Node& root, const std::string& path, const std::filesystem::path& dir) {
  const Reader r(path);
  r.require_map(root, "", {"name", "robot", "initial", "target", "controller", "simulation", "requirements"});
  LinkageScenario s;
  s.source = path;
  if (!root["name"]) r.fail(root, "", "missing 'name'");
  s.name = r.run_name(root["name"]);
  // the robot: a mechanism file, relative to this file's directory, or the
  // mechanism file's keys inline
  const YAML::Node robot = root["robot"];
  if (robot["file"]) {
    r.require_map(robot, "robot", {"kind", "file"});
    const std::string file = r.text(robot["file"], "robot.file");
    const std::filesystem::path resolved = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : dir / file;
    try {
      s.mechanism = parse_mechanism_file(resolved.string());
    } catch (const ScenarioError& e) {
      r.fail(robot["file"], "robot.file", e.what());
    }
  } else {
    s.mechanism = parse_mechanism_node(robot, path, "robot");
  }
  const model::PlanarLinkage& m = *s.mechanism.mechanism;
  const std::vector<int>& ind = m.independent();
  const std::vector<int> actuated(ind.begin(), ind.begin() + m.nu());
  // the start: the file's configuration with the scenario's independent coordinates, assembled on the file's branch
  if (const YAML::Node initial = root["initial"]) {
    const std::vector<double> q0 = coordinates(r, initial, "initial", s.mechanism, ind, "independent coordinate (actuated, then free)");
    model::VecX q = s.mechanism.configuration;
    bool same = true;
    for (std::size_t k = 0; k < ind.size(); ++k) same = same && q(ind[k]) == q0[k];
    auto d = m.make_data();
    // the file's own start is kept as the file assembled it; another is
    // reached by continuation from it, so that it is on the file's branch
    // (Newton from the file's configuration alone can land on another)
    model::AssemblyReport a = s.mechanism.assembly;
    if (!same) {
      a = model::assemble_along(m, s.mechanism.configuration, Eigen::Map<const model::VecX>(q0.data(), static_cast<Eigen::Index>(q0.size())),
                                s.mechanism.singularity_threshold, *d, &q);
    }
    if (a.outcome == model::AssemblyOutcome::singular) {
      r.fail_start(initial, "initial", "the straight path from the file's configuration to this start passes a singular configuration "
                                       "(measure below the singularity threshold " + std::to_string(s.mechanism.singularity_threshold) +
                                       "): no branch to follow there");
    }
    if (a.outcome != model::AssemblyOutcome::ok) {
      r.fail_start(initial, "initial", "the mechanism cannot be assembled there from the file's configuration (max |phi| = " +
                                           std::to_string(a.residual) + " after " + std::to_string(a.iterations) + " Newton iterations)");
    }
    s.mechanism.configuration = q;
    s.mechanism.assembly = a;
  }
  std::optional<std::vector<double>> target;
  if (const YAML::Node t = root["target"]) target = coordinates(r, t, "target", s.mechanism, actuated, "actuated coordinate");
  // the controller
  MechanismRunOptions& o = s.options;
  std::string type = "none";
  if (const YAML::Node c = root["controller"]) {
    if (!c.IsMap() || !c["type"]) r.fail(c, "controller", "missing 'type' (none, pd, pd_gravity or output_feedback)");
    type = r.text(c["type"], "controller.type");
    if (type == "none") {
      r.require_map(c, "controller", {"type"});
    } else if (type == "pd" || type == "pd_gravity") {
      r.require_map(c, "controller", {"type", "kp", "kd", "model"}, {{"L", "L is the output_feedback compensator's gain"}});
      if (!target) r.fail(c, "controller", "a " + type + " controller needs 'target'");
      o.pd = MechanismPd{gains(r, c, "kp", actuated.size()), gains(r, c, "kd", actuated.size()), *target, type == "pd_gravity"};
    } else if (type == "output_feedback") {
      r.require_map(c, "controller", {"type", "L", "a", "b", "c1", "model"}, {{"kp", "the compensator has no kp: its gains are L, a, b, c1"}});
      if (!target) r.fail(c, "controller", "the output_feedback controller needs 'target'");
      MechanismCompensatorSpec spec;
      spec.target = *target;
      for (const auto& [key, field] : {std::pair{"L", &spec.gains.L}, {"a", &spec.gains.a}, {"b", &spec.gains.b}, {"c1", &spec.gains.c1}}) {
        if (c[key]) *field = r.positive(c[key], std::string("controller.") + key);
      }
      o.compensator = spec;
    } else {
      r.fail(c["type"], "controller.type", "unknown type '" + type + "' for a linkage: expected none, pd, pd_gravity or output_feedback");
    }
    // the controller's own model: a mechanism file (relative to this file) or its keys inline
    if (const YAML::Node mn = c["model"]) {
      if (mn.IsScalar()) {
        const std::string file = r.text(mn, "controller.model");
        const std::filesystem::path resolved = std::filesystem::path(file).is_absolute() ? std::filesystem::path(file) : dir / file;
        try {
          s.controller_model = parse_mechanism_file(resolved.string());
        } catch (const ScenarioError& e) {
          r.fail(mn, "controller.model", e.what());
        }
      } else {
        s.controller_model = parse_mechanism_node(mn, path, "controller.model");
      }
      o.controller_model = s.controller_model->mechanism;
      // at the scenario's start, on the model's own branch (where it has the robot's coordinates)
      MechanismFile& cm = *s.controller_model;
      if (cm.mechanism->independent() == ind) {
        model::VecX qi(static_cast<Eigen::Index>(ind.size()));
        for (std::size_t k = 0; k < ind.size(); ++k) qi(static_cast<Eigen::Index>(k)) = s.mechanism.configuration(ind[k]);
        auto md = cm.mechanism->make_data();
        model::VecX q = cm.configuration;
        const model::AssemblyReport a = model::assemble_along(*cm.mechanism, cm.configuration, qi, cm.singularity_threshold, *md, &q);
        if (a.outcome != model::AssemblyOutcome::ok) r.fail_start(mn, "controller.model", "the controller's model cannot be assembled at the scenario's start");
        cm.configuration = q;
        cm.assembly = a;
      }
    }
  }
  if (target && type == "none") r.fail(root["target"], "target", "a target needs a controller that drives to it (pd, pd_gravity or output_feedback)");
  // the run
  if (const YAML::Node sim = root["simulation"]) {
    r.require_map(sim, "simulation", {"t_end", "output_dt", "rtol", "formulation", "stepper", "max_steps"});
    if (sim["t_end"]) o.t_end = r.positive(sim["t_end"], "simulation.t_end");
    if (sim["output_dt"]) o.output_dt = r.positive(sim["output_dt"], "simulation.output_dt");
    if (sim["rtol"]) o.rtol = r.positive(sim["rtol"], "simulation.rtol");
    if (sim["max_steps"]) o.max_steps = r.count(sim["max_steps"], "simulation.max_steps", kMaxStepCount);
    if (sim["formulation"]) {
      try {
        o.formulation = dae::parse_formulation(r.text(sim["formulation"], "simulation.formulation"));
      } catch (const std::invalid_argument& e) {
        r.fail(sim["formulation"], "simulation.formulation", e.what());
      }
    }
    if (sim["stepper"]) {
      try {
        o.ode_stepper = ode::parse_dense_stepper(r.text(sim["stepper"], "simulation.stepper"));
      } catch (const std::invalid_argument& e) {
        r.fail(sim["stepper"], "simulation.stepper", e.what());
      }
    }
  } else {
    r.fail(root, "", "missing 'simulation' (at least t_end)");
  }
  if (!root["simulation"]["t_end"]) r.fail(root["simulation"], "simulation", "missing 't_end' [s]");
  if (const YAML::Node q = root["requirements"]) {
    r.require_map(q, "requirements", {"settle_within", "final_error", "max_input"},
                  {{"max_torque", "a linkage's inputs are torques or forces: the key is max_input"}});
    if (q["settle_within"]) o.requirements.settle_within = r.nonnegative(q["settle_within"], "requirements.settle_within");
    if (q["final_error"]) o.requirements.final_error = r.nonnegative(q["final_error"], "requirements.final_error");
    if (q["max_input"]) o.requirements.max_input = r.nonnegative(q["max_input"], "requirements.max_input");
  }
  try {
    validate_mechanism_run(s.mechanism, o);
  } catch (const std::invalid_argument& e) {
    throw ScenarioError(path + ": " + e.what());
  }
  return s;
}

}  // namespace fivebar::validation
