#include "validation/scenario.hpp"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <limits>
#include <map>
#include <numbers>
#include <set>
#include <sstream>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "controller/saturation.hpp"
#include "model/errors.hpp"
#include "model/kinematics.hpp"
#include "validation/controller_types.hpp"
#include "validation/input_file.hpp"
#include "validation/yaml_reader.hpp"

namespace fivebar::validation {
namespace {


/// A robot section at `at` (robot, or controller.model).
void read_robot(const Reader& r, const YAML::Node& n, model::Parameters* p, const std::string& at = "robot") {
  r.require_map(n, at, {"links", "base_distance", "gravity", "singularity_threshold"});
  // Each link's fields override the defaults (Table I) one by one: either a
  // list of all four links, or a mapping from the link's index 0..3 (the
  // paper's links 1..4) to the fields that change.
  auto read_link = [&](const YAML::Node& l, std::size_t i) {
    const std::string path = at + ".links[" + std::to_string(i) + "]";
    if (l.IsNull()) return;  // `{}` written as an empty entry
    r.require_map(l, path, {"mass", "length", "com", "inertia"});
    model::Link& link = p->links[i];
    if (l["mass"]) link.mass = r.positive(l["mass"], path + ".mass");
    if (l["length"]) link.length = r.positive(l["length"], path + ".length");
    if (l["com"]) link.com = r.nonnegative(l["com"], path + ".com");
    if (l["inertia"]) link.inertia = r.positive(l["inertia"], path + ".inertia");
  };
  if (const YAML::Node links = n["links"]) {
    if (links.IsSequence()) {
      if (links.size() != 4) r.fail(links, at + ".links", "expected a list of 4 links, or a mapping from a link's index (0..3) to its fields");
      for (std::size_t i = 0; i < 4; ++i) read_link(links[i], i);
    } else if (links.IsMap()) {
      r.require_map(links, at + ".links", {"0", "1", "2", "3"});
      for (std::size_t i = 0; i < 4; ++i) {
        if (const YAML::Node l = links[std::to_string(i)]) read_link(l, i);
      }
    } else {
      r.fail(links, at + ".links", "expected a list of 4 links, or a mapping from a link's index (0..3) to its fields");
    }
  }
  if (n["base_distance"]) p->base_distance = r.positive(n["base_distance"], at + ".base_distance");
  if (n["gravity"]) p->gravity = r.nonnegative(n["gravity"], at + ".gravity");
  if (n["singularity_threshold"]) p->singularity_threshold = r.positive(n["singularity_threshold"], at + ".singularity_threshold");
  try {
    p->validate();
  } catch (const std::invalid_argument& e) {
    r.fail(n, at, e.what());
  }
}

/// A type's own keys, read through the Reader (its messages and locations).
class YamlControllerParams final : public ControllerParams {
 public:
  YamlControllerParams(const Reader& r, const YAML::Node& n) : r_(r), n_(n) {}
  bool has(const std::string& key) const override { return static_cast<bool>(n_[key]); }
  double number(const std::string& key) const override { return r_.number(n_[key], path(key)); }
  double positive(const std::string& key) const override { return r_.positive(n_[key], path(key)); }
  double nonnegative(const std::string& key) const override { return r_.nonnegative(n_[key], path(key)); }
  Vec2 pair(const std::string& key) const override { return r_.pair(n_[key], path(key)); }
  std::string text(const std::string& key) const override { return r_.text(n_[key], path(key)); }
  [[noreturn]] void fail(const std::string& key, const std::string& what) const override {
    if (key.empty() || !n_[key]) r_.fail(n_, "controller", what);
    r_.fail(n_[key], path(key), what);
  }

 private:
  static std::string path(const std::string& key) { return "controller." + key; }
  const Reader& r_;
  const YAML::Node& n_;
};

/// "a, b or c"
std::string one_of(const std::vector<std::string>& names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) out += (i == 0 ? "" : i + 1 == names.size() ? " or " : ", ") + names[i];
  return out;
}

/// A type's own key as the file gives it: a number, a string, or a list of
/// numbers (ControllerSpec::params).
nlohmann::json param_value(const Reader& r, const YAML::Node& n, const std::string& path) {
  if (n.IsSequence()) {
    nlohmann::json a = nlohmann::json::array();
    for (std::size_t i = 0; i < n.size(); ++i) a.push_back(r.number(n[i], path + "[" + std::to_string(i) + "]"));
    return a;
  }
  if (!n.IsScalar()) r.fail(n, path, "expected a number, a string or a list of numbers");
  double v = 0.0;
  if (YAML::convert<double>::decode(n, v) && std::isfinite(v)) return v;
  return r.text(n, path);
}

void read_controller(const Reader& r, const YAML::Node& n, ControllerSpec* c) {
  const std::vector<std::string> names = controller_type_names();
  if (!n.IsMap()) r.fail(n, "controller", "expected a mapping of keys");
  if (!n["type"]) r.fail(n, "controller", "missing 'type' (" + one_of(names) + ")");
  c->type = r.text(n["type"], "controller.type");
  const ControllerType* type = find_controller_type(c->type);
  if (!type) r.fail(n["type"], "controller.type", "unknown controller type '" + c->type + "' (expected " + one_of(names) + ")");
  std::set<std::string> allowed = kCommonControllerKeys;
  allowed.insert(type->keys.begin(), type->keys.end());
  // the other types' keys, each named with the types it belongs to
  std::map<std::string, std::string> elsewhere;
  for (const std::string& other : names) {
    for (const std::string& k : find_controller_type(other)->keys) {
      if (allowed.count(k)) continue;
      std::string& why = elsewhere[k];
      why += why.empty() ? "it belongs to controller type " : " and ";
      why += other;
    }
  }
  for (auto& [k, why] : elsewhere) why += ", not " + c->type;
  r.require_map(n, "controller", allowed, elsewhere);
  // the common keys
  if (n["torque_limit"]) {
    c->torque_limit = r.pair(n["torque_limit"], "controller.torque_limit");
    if (c->torque_limit->minCoeff() <= 0.0) r.fail(n["torque_limit"], "controller.torque_limit", "limits must be > 0 [N m]");
  }
  if (n["model"]) {
    model::Parameters m;
    read_robot(r, n["model"], &m, "controller.model");
    c->model = m;
  }
  if (n["period"]) c->period = r.positive(n["period"], "controller.period");
  if (n["noise_std"]) c->noise_std = r.nonnegative(n["noise_std"], "controller.noise_std");
  if (c->noise_std > 0.0 && !c->period) r.fail(n["noise_std"], "controller.noise_std", "measurement noise needs a sampled controller ('period')");
  if (n["delay"]) {
    const double d = r.nonnegative(n["delay"], "controller.delay");
    if (d != std::floor(d) || d > controller::kMaxDelaySamples) {
      r.fail(n["delay"], "controller.delay", "must be a whole number of sample periods from 0 to " + std::to_string(controller::kMaxDelaySamples));
    }
    if (!c->period) r.fail(n["delay"], "controller.delay", "an input delay needs a sampled controller ('period')");
    c->delay = static_cast<int>(d);
  }
  if (n["seed"]) {
    const double s = r.nonnegative(n["seed"], "controller.seed");
    if (s != std::floor(s) || s > 4294967295.0) r.fail(n["seed"], "controller.seed", "must be a whole number below 2^32");
    c->seed = static_cast<unsigned>(s);
  }
  // the type's own
  for (const std::string& k : type->keys) {
    if (n[k]) c->params[k] = param_value(r, n[k], "controller." + k);
  }
  if (type->parse) type->parse(YamlControllerParams(r, n), c);
}

void read_simulation(const Reader& r, const YAML::Node& n, Scenario* s) {
  r.require_map(n, "simulation", {"t_end", "output_dt", "max_steps", "dae", "ode"});
  if (n["t_end"]) s->t_end = r.positive(n["t_end"], "simulation.t_end");
  if (n["max_steps"]) s->max_steps = r.count(n["max_steps"], "simulation.max_steps", kMaxStepCount);
  if (n["output_dt"]) s->output_dt = r.positive(n["output_dt"], "simulation.output_dt");
  if (s->output_dt > s->t_end) r.fail(n["output_dt"], "simulation.output_dt", "must not exceed simulation.t_end");
  if (s->t_end / s->output_dt + 1.0 > kMaxOutputRows) {
    std::ostringstream os;
    os << "t_end / output_dt = " << s->t_end / s->output_dt << " rows exceeds the limit of " << kMaxOutputRows
       << " (raise simulation.output_dt or lower simulation.t_end)";
    r.fail(n["output_dt"] ? n["output_dt"] : n, "simulation.output_dt", os.str());
  }
  if (const YAML::Node d = n["dae"]) {
    r.require_map(d, "simulation.dae", {"formulation", "rtol", "atol", "baumgarte_alpha", "baumgarte_beta", "max_steps", "initial_step",
                                          "newton_coefficient"});
    if (d["formulation"]) {
      try {
        s->dae.formulation = dae::parse_formulation(r.text(d["formulation"], "simulation.dae.formulation"));
      } catch (const std::invalid_argument& e) {
        r.fail(d["formulation"], "simulation.dae.formulation", e.what());
      }
    }
    if (d["rtol"]) s->dae.rtol = r.positive(d["rtol"], "simulation.dae.rtol");
    if (d["atol"]) s->dae.atol = r.positive(d["atol"], "simulation.dae.atol");
    if (d["baumgarte_alpha"]) s->dae.baumgarte_alpha = r.nonnegative(d["baumgarte_alpha"], "simulation.dae.baumgarte_alpha");
    if (d["baumgarte_beta"]) s->dae.baumgarte_beta = r.nonnegative(d["baumgarte_beta"], "simulation.dae.baumgarte_beta");
    if (d["max_steps"]) s->dae.max_steps = r.count(d["max_steps"], "simulation.dae.max_steps", kMaxStepCount);
    if (d["initial_step"]) s->dae.initial_step = r.positive(d["initial_step"], "simulation.dae.initial_step");
    if (d["newton_coefficient"]) {
      s->dae.newton_coefficient = r.positive(d["newton_coefficient"], "simulation.dae.newton_coefficient");
      if (s->dae.newton_coefficient > 1.0) {
        r.fail(d["newton_coefficient"], "simulation.dae.newton_coefficient",
               "must be <= 1 (a fraction of the error test's tolerance; leave the key out for the rule of docs/dae.md)");
      }
    }
    try {
      s->dae.validate();
    } catch (const std::invalid_argument& e) {
      r.fail(d, "simulation.dae", e.what());
    }
  }
  if (const YAML::Node o = n["ode"]) {
    r.require_map(o, "simulation.ode", {"stepper", "jacobian", "rtol", "atol", "max_steps"});
    if (o["stepper"]) {
      try {
        s->ode.stepper = ode::parse_stepper(r.text(o["stepper"], "simulation.ode.stepper"));
      } catch (const std::invalid_argument& e) {
        r.fail(o["stepper"], "simulation.ode.stepper", e.what());
      }
    }
    if (o["jacobian"]) {
      try {
        s->ode.jacobian = ode::parse_jacobian(r.text(o["jacobian"], "simulation.ode.jacobian"));
      } catch (const std::invalid_argument& e) {
        r.fail(o["jacobian"], "simulation.ode.jacobian", e.what());
      }
    }
    if (o["rtol"]) s->ode.rtol = r.positive(o["rtol"], "simulation.ode.rtol");
    if (o["atol"]) s->ode.atol = r.positive(o["atol"], "simulation.ode.atol");
    if (o["max_steps"]) s->ode.max_steps = r.count(o["max_steps"], "simulation.ode.max_steps", kMaxStepCount);
    try {
      s->ode.validate();
    } catch (const std::invalid_argument& e) {
      r.fail(o, "simulation.ode", e.what());
    }
  }
}

void read_checks(const Reader& r, const YAML::Node& n, Checks* c) {
  if (n["max_energy_balance"]) {
    r.fail(n["max_energy_balance"], "checks.max_energy_balance",
           "the energy balance is judged per plant now: give checks.max_energy_balance_dae and/or "
           "checks.max_energy_balance_ode (docs/validation.md)");
  }
  r.require_map(n, "checks", {"max_constraint_drift", "max_velocity_drift", "max_model_disagreement", "max_energy_balance_dae",
                              "max_energy_balance_ode", "settle_tolerance"});
  if (n["max_constraint_drift"]) c->max_constraint_drift = r.positive(n["max_constraint_drift"], "checks.max_constraint_drift");
  if (n["max_velocity_drift"]) c->max_velocity_drift = r.positive(n["max_velocity_drift"], "checks.max_velocity_drift");
  if (n["max_model_disagreement"]) c->max_model_disagreement = r.positive(n["max_model_disagreement"], "checks.max_model_disagreement");
  if (n["max_energy_balance_dae"]) c->max_energy_balance_dae = r.positive(n["max_energy_balance_dae"], "checks.max_energy_balance_dae");
  if (n["max_energy_balance_ode"]) c->max_energy_balance_ode = r.positive(n["max_energy_balance_ode"], "checks.max_energy_balance_ode");
  if (n["settle_tolerance"]) c->settle_tolerance = r.positive(n["settle_tolerance"], "checks.settle_tolerance");
}

void read_requirements(const Reader& r, const YAML::Node& n, Scenario* s) {
  r.require_map(n, "requirements",
                {"settle_within", "settle_tolerance", "final_error", "max_torque", "max_velocity", "min_singularity_margin", "premise"});
  Requirements& q = s->requirements;
  if (n["settle_within"]) q.settle_within = r.positive(n["settle_within"], "requirements.settle_within");
  if (n["final_error"]) q.final_error = r.positive(n["final_error"], "requirements.final_error");
  if (n["max_torque"]) q.max_torque = r.positive(n["max_torque"], "requirements.max_torque");
  if (n["max_velocity"]) q.max_velocity = r.positive(n["max_velocity"], "requirements.max_velocity");
  if (n["min_singularity_margin"]) {
    q.min_singularity_margin = r.positive(n["min_singularity_margin"], "requirements.min_singularity_margin");
    if (*q.min_singularity_margin > 1.0) r.fail(n["min_singularity_margin"], "requirements.min_singularity_margin", "must be <= 1 (the margin is |sin|)");
  }
  if (n["settle_tolerance"]) s->checks.settle_tolerance = r.positive(n["settle_tolerance"], "requirements.settle_tolerance");
  if (const YAML::Node p = n["premise"]) {
    const std::vector<std::string> keys = premise_keys();
    r.require_map(p, "requirements.premise", std::set<std::string>(keys.begin(), keys.end()));
    for (const auto& kv : p) {
      const std::string key = kv.first.Scalar(), path = "requirements.premise." + key;
      const ControllerType* owner = premise_owner(key);
      if (owner->name != s->controller.type) {
        r.fail(p, "requirements.premise", "the premise checks belong to " + owner->premise_owner + " (controller.type " + owner->name + ")");
      }
      const std::string v = r.text(kv.second, path);
      if (v == "true") q.premises.insert(key);
      else if (v != "false") r.fail(kv.second, path, "expected true or false, got '" + v + "'");
    }
  }
}

/// The start and the target must be configurations the robot can take, in
/// the assembly mode of the model, away from the singularity.
void check_start(const Reader& r, const YAML::Node& at, const Scenario& s, const char* path, const Vec2& q) {
  if (q.cwiseAbs().maxCoeff() > kMaxAngle) {
    std::ostringstream os;
    os << "angles must lie within +-360 deg (+-2 pi rad), got (" << q(0) << ", " << q(1) << ") rad";
    r.fail(at, path, os.str());
  }
  try {
    model::calc_rho(s.robot, model::calc_sigma(s.robot, q));
  } catch (const model::AssemblyError& e) {
    r.fail_start(at, path, e.what());
  } catch (const model::SingularityError& e) {
    r.fail_start(at, path, e.what());
  }
}

Scenario parse(const YAML::Node& root, const std::string& source) {
  const Reader r(source);
  if (!root || root.IsNull()) r.fail(root, "", "the file is empty");
  r.require_map(root, "", {"name", "robot", "initial", "target", "controller", "simulation", "checks", "requirements"});
  Scenario s;
  s.source = source;
  for (const char* key : {"name", "initial", "target"}) {
    if (!root[key]) r.fail(root, "", std::string("missing '") + key + "'");
  }
  s.name = r.run_name(root["name"]);
  if (root["robot"]) read_robot(r, root["robot"], &s.robot);
  const YAML::Node initial = root["initial"];
  r.require_map(initial, "initial", {"q", "q_deg", "dq"},
                {{"dq_deg", "the initial velocities are given in rad/s as 'dq' (there is no dq_deg)"},
                 {"ddq", "the start is a position and a velocity ('q' or 'q_deg', and 'dq')"}});
  s.q0 = r.angles(initial, "initial", "q", true);
  if (initial["dq"]) s.dq0 = r.pair(initial["dq"], "initial.dq");
  const YAML::Node target = root["target"];
  r.require_map(target, "target", {"q", "q_deg"});
  s.target = r.angles(target, "target", "q", true);
  check_start(r, initial, s, "initial", s.q0);
  check_start(r, target, s, "target", s.target);
  // no controller section: no torque (`fivebar validate` runs the robot
  // unactuated; a user's controller handed to run_scenario ignores it anyway)
  if (root["controller"]) read_controller(r, root["controller"], &s.controller);
  else s.controller.type = "none";
  if (root["simulation"]) read_simulation(r, root["simulation"], &s);
  if (s.controller.period && s.t_end / *s.controller.period > kMaxSamples) {
    std::ostringstream os;
    os << "t_end / period = " << s.t_end / *s.controller.period << " samples exceeds the limit of " << kMaxSamples
       << " (raise controller.period or lower simulation.t_end)";
    r.fail(root["controller"]["period"], "controller.period", os.str());
  }
  if (root["checks"]) read_checks(r, root["checks"], &s.checks);
  if (root["requirements"]) {
    if (root["checks"] && root["checks"]["settle_tolerance"] && root["requirements"]["settle_tolerance"]) {
      r.fail(root["requirements"]["settle_tolerance"], "requirements.settle_tolerance",
             "also given as checks.settle_tolerance; give it once");
    }
    read_requirements(r, root["requirements"], &s);
  }
  return s;
}

}  // namespace

Scenario parse_scenario_text(const std::string& text, const std::string& source) {
  if (text.size() > kMaxScenarioBytes) {
    throw ScenarioError(source + ": " + std::to_string(text.size()) + " bytes exceeds the limit of " +
                        std::to_string(kMaxScenarioBytes) + " bytes for a scenario file");
  }
  const YAML::Node root = load_single_document(text, source, "a scenario file");
  return parse_scenario_node(root, source);
}

Scenario parse_scenario_node(const YAML::Node& root, const std::string& source) {
  try {
    return parse(root, source);
  } catch (const YAML::Exception& e) {
    // a structure the reader did not expect, caught by yaml-cpp itself
    std::ostringstream os;
    os << source << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": unexpected YAML structure: " << e.msg;
    throw ScenarioError(os.str());
  }
}

Scenario parse_scenario_file(const std::string& path) {
  // the path is echoed into summary.json and every message
  if (const std::string bad = text_problem(path); !bad.empty()) {
    throw ScenarioError("the scenario file's path " + bad + "; rename the file");
  }
  try {
    return parse_scenario_text(read_bounded_file(path, kMaxScenarioBytes, "scenario file"), path);
  } catch (const InputFileError& e) {
    throw ScenarioError(e.what());
  }
}

namespace {

// Each default is a multiple of the tolerance of the plant it judges, set
// about 30 times above the largest value a correct run of a shipped
// scenario reaches at rtol 1e-8 (docs/validation.md, "Default limits",
// measured with bench/threshold_margins.py). IDA's BDF with its WRMS error
// test over all components leaves ~100 times the energy error of the
// one-step ODE methods at the same rtol.
struct DefaultLimit {
  const char* name;
  std::optional<double> Checks::*given;  // the scenario's value, if it gives one
  double per_rtol;
  enum Rtol { dae, ode, larger } rtol;   // whose rtol
  bool capped;                           // a relative energy measure: at most kEnergyBalanceCap
};
constexpr DefaultLimit kDefaults[] = {
    {"max_constraint_drift", &Checks::max_constraint_drift, 10.0, DefaultLimit::dae, false},
    {"max_velocity_drift", &Checks::max_velocity_drift, 200.0, DefaultLimit::dae, false},
    {"max_model_disagreement", &Checks::max_model_disagreement, 1e3, DefaultLimit::larger, false},
    {"max_energy_balance_dae", &Checks::max_energy_balance_dae, 1e4, DefaultLimit::dae, true},
    {"max_energy_balance_ode", &Checks::max_energy_balance_ode, 1e2, DefaultLimit::ode, true}};

/// The scenario's value of a limit and its default rule, by name.
std::pair<std::optional<double>, const DefaultLimit*> limit_entry(const Scenario& s, const std::string& name) {
  for (const DefaultLimit& d : kDefaults) {
    if (name == d.name) return {s.checks.*d.given, &d};
  }
  throw std::invalid_argument("no limit named '" + name + "'");
}

double rtol_of(const Scenario& s, const DefaultLimit& d) {
  return d.rtol == DefaultLimit::dae ? s.dae.rtol : d.rtol == DefaultLimit::ode ? s.ode.rtol : std::max(s.dae.rtol, s.ode.rtol);
}

const char* rtol_name(const DefaultLimit& d) {
  return d.rtol == DefaultLimit::dae ? "DAE" : d.rtol == DefaultLimit::ode ? "ODE" : "the larger";
}

double limit_value(const Scenario& s, const std::string& name) {
  const auto [given, d] = limit_entry(s, name);
  if (given) return *given;
  const double v = d->per_rtol * rtol_of(s, *d);
  return d->capped ? std::min(v, kEnergyBalanceCap) : v;
}

}  // namespace

Limits limits_in_force(const Scenario& s) {
  Limits l;
  l.max_constraint_drift = limit_value(s, "max_constraint_drift");
  l.max_velocity_drift = limit_value(s, "max_velocity_drift");
  l.max_model_disagreement = limit_value(s, "max_model_disagreement");
  l.max_energy_balance_dae = limit_value(s, "max_energy_balance_dae");
  l.max_energy_balance_ode = limit_value(s, "max_energy_balance_ode");
  return l;
}

std::string limit_origin(const Scenario& s, const std::string& name) {
  const auto [given, d] = limit_entry(s, name);
  if (given) return "scenario";
  const double rtol = rtol_of(s, *d);
  std::ostringstream os;
  os << "default: " << d->per_rtol << " x " << rtol_name(*d) << " rtol " << rtol;
  if (d->capped && d->per_rtol * rtol > kEnergyBalanceCap) os << ", capped at " << kEnergyBalanceCap;
  return os.str();
}

Scenario builtin_paper_fig3() {
  Scenario s;
  s.name = "paper-fig3";
  s.source = "built-in";
  s.q0 = Vec2(90.0, 100.0) * kDegToRad;
  s.target = Vec2(150.0, 160.0) * kDegToRad;
  s.controller.type = "output_feedback";
  s.controller.gains.L = 800.0;
  // the paper's claim, as scenarios/paper-fig3.yaml states it
  s.requirements.settle_within = 1.0;
  s.requirements.final_error = 1e-3;
  s.requirements.premises = {"v2_nonincreasing"};
  return s;
}

Scenario controller_scenario(const Scenario& s) {
  Scenario seen = s;
  if (s.controller.model) seen.robot = *s.controller.model;
  return seen;
}

std::unique_ptr<controller::Controller> make_controller(const Scenario& s) {
  const ControllerSpec& c = s.controller;
  const ControllerType* type = find_controller_type(c.type);
  if (!type) throw std::invalid_argument("unknown controller type '" + c.type + "' (expected " + one_of(controller_type_names()) + ")");
  std::unique_ptr<controller::Controller> base = type->make(c.model ? controller_scenario(s) : s);
  if (!base) throw std::invalid_argument("controller type '" + c.type + "' made no controller");
  if (c.torque_limit) base = std::make_unique<controller::SaturatedController>(std::move(base), *c.torque_limit);
  if (c.period) {
    controller::SamplingOptions so;
    so.period = *c.period;
    so.noise_std = c.noise_std;
    so.seed = c.seed;
    so.delay = c.delay;
    base = std::make_unique<controller::SampledController>(std::move(base), so);
  }
  return base;
}

}  // namespace fivebar::validation
