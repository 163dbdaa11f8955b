#include "validation/controller_types.hpp"

#include <algorithm>
#include <deque>
#include <mutex>
#include <set>
#include <stdexcept>

#include "controller/baselines.hpp"
#include "controller/gain_design.hpp"
#include "controller/output_feedback.hpp"

namespace fivebar::validation {
namespace {

using nlohmann::json;

json vec(const Vec2& v) { return json::array({v(0), v(1)}); }

// ---- output_feedback: the paper's compensator --------------------------------

void parse_output_feedback(const ControllerParams& p, ControllerSpec* c) {
  if (p.has("L")) c->gains.L = p.positive("L");
  if (p.has("a")) c->gains.a = p.positive("a");
  if (p.has("b")) c->gains.b = p.positive("b");
  if (p.has("c1") && p.has("velocity_bound")) p.fail("velocity_bound", "give either 'c1' or 'velocity_bound', not both");
  if (p.has("c1")) c->gains.c1 = p.positive("c1");
  if (p.has("velocity_bound")) c->velocity_bound = p.positive("velocity_bound");
  if (c->gains.L <= 1.0) p.fail("L", "must be > 1 (the proof's L > 1)");
  if (p.has("observer_input")) {
    const std::string v = p.text("observer_input");
    if (v == "commanded") c->observer_input = controller::ObserverInput::commanded;
    else if (v == "applied") c->observer_input = controller::ObserverInput::applied;
    else p.fail("observer_input", "expected 'commanded' or 'applied', got '" + v + "'");
  }
  if (p.has("law")) {
    const std::string v = p.text("law");
    if (v == "first_line") c->law = controller::ControlLaw::first_line;
    else if (v == "printed_second_line") c->law = controller::ControlLaw::printed_second_line;
    else p.fail("law", "expected 'first_line' or 'printed_second_line', got '" + v + "'");
  }
  if (c->observer_input == controller::ObserverInput::applied && !c->torque_limit) {
    p.fail("observer_input", "'applied' needs a 'torque_limit'");
  }
}

std::unique_ptr<controller::Controller> make_output_feedback(const Scenario& s) {
  const ControllerSpec& c = s.controller;
  controller::OutputFeedbackGains gains = c.gains;
  if (c.velocity_bound) gains = controller::design_gains(s.robot, gains, {}, c.velocity_bound).gains;
  controller::OutputFeedbackOptions o;
  o.law = c.law;
  o.observer_input = c.observer_input;
  o.torque_limit = c.torque_limit;
  return std::make_unique<controller::OutputFeedback>(s.robot, s.target, gains, o);
}

json echo_output_feedback(const ControllerSpec& c) {
  json j = {{"L", c.gains.L}, {"a", c.gains.a}, {"b", c.gains.b}};
  if (c.velocity_bound) j["velocity_bound"] = *c.velocity_bound;
  else j["c1"] = c.gains.c1;
  j["observer_input"] = c.observer_input == controller::ObserverInput::applied ? "applied" : "commanded";
  j["law"] = c.law == controller::ControlLaw::first_line ? "first_line" : "printed_second_line";
  return j;
}

/// The proof's premises on the DAE rows: k_v (given, or implied by c1) and
/// V2 between consecutive rows, until V2 falls to 1e-14 of its start
/// (round-off beyond).
class CompensatorPremises final : public TypeMetrics {
 public:
  explicit CompensatorPremises(const Scenario& s)
      : target_(s.target), design_(controller::design_gains(s.robot, s.controller.gains, {}, s.controller.velocity_bound)) {}

  void add_dae(const Row& r) override {
    if (done_) return;
    double v2 = 0.0;
    if (r.xi.size() >= 4) {
      v2 = controller::calc_lyapunov_v2(design_.gains, design_.p_matrix, r.q.head<2>() - target_, r.dq.head<2>(),
                                        Vec2(r.xi[0], r.xi[1]), Vec2(r.xi[2], r.xi[3]));
    }
    if (!prev_) {
      floor_ = 1e-14 * std::max(v2, 1e-300);
    } else if (*prev_ < floor_) {
      done_ = true;
      return;
    } else {
      worst_ = std::max(worst_, (v2 - *prev_) / *prev_);
    }
    prev_ = v2;
  }

  void finish(const PlantRun& dae, Metrics* m) const override {
    if (dae.row_count == 0) return;
    m->velocity_bound = design_.velocity_bound ? *design_.velocity_bound : design_.gains.c1 / (6.0 * design_.p_norm * design_.k_phi);
    m->assumption1_holds = m->peak_velocity <= *m->velocity_bound;
    m->max_v2_increase = worst_;
  }

 private:
  Vec2 target_;
  controller::GainDesign design_;
  std::optional<double> prev_;
  double floor_ = 0.0, worst_ = 0.0;
  bool done_ = false;
};

ControllerType output_feedback_type() {
  ControllerType t;
  t.name = "output_feedback";
  t.keys = {"L", "a", "b", "c1", "velocity_bound", "observer_input", "law"};
  t.parse = parse_output_feedback;
  t.make = make_output_feedback;
  t.echo = echo_output_feedback;
  t.premise_owner = "the paper's compensator";
  t.premises = {
      {"assumption1", "Assumption 1: peak velocity <= k_v",
       [](const Scenario&, const Metrics& m) -> std::optional<Check> {
         if (!m.velocity_bound) return std::nullopt;
         return make_check("assumption1", "controller", "Assumption 1: peak velocity <= k_v", m.peak_velocity, *m.velocity_bound, "rad/s");
       }},
      {"v2_nonincreasing", "largest relative increase of V2 between rows",
       [](const Scenario&, const Metrics& m) -> std::optional<Check> {
         if (!m.max_v2_increase) return std::nullopt;
         return make_check("v2_nonincreasing", "controller", "largest relative increase of V2 between rows", *m.max_v2_increase,
                           kV2Tolerance, "");
       }}};
  t.metrics = [](const Scenario& s) -> std::unique_ptr<TypeMetrics> { return std::make_unique<CompensatorPremises>(s); };
  return t;
}

// ---- the baselines -----------------------------------------------------------

void parse_pd_gains(const ControllerParams& p, ControllerSpec* c) {
  if (p.has("kp")) c->pd.kp = p.pair("kp");
  if (p.has("kd")) c->pd.kd = p.pair("kd");
  for (const char* key : {"kp", "kd"}) {
    if (p.has(key) && (c->pd.kp.minCoeff() < 0 || c->pd.kd.minCoeff() < 0)) p.fail(key, "gains must be >= 0");
  }
}

json echo_pd(const ControllerSpec& c) { return {{"kp", vec(c.pd.kp)}, {"kd", vec(c.pd.kd)}}; }

ControllerType pd_gravity_type() {
  ControllerType t;
  t.name = "pd_gravity";
  t.keys = {"kp", "kd"};
  t.parse = parse_pd_gains;
  t.make = [](const Scenario& s) -> std::unique_ptr<controller::Controller> {
    return std::make_unique<controller::PdGravity>(s.robot, s.target, s.controller.pd);
  };
  t.echo = echo_pd;
  return t;
}

ControllerType pd_filtered_type() {
  ControllerType t;
  t.name = "pd_filtered";
  t.keys = {"kp", "kd", "filter_tau"};
  t.parse = [](const ControllerParams& p, ControllerSpec* c) {
    parse_pd_gains(p, c);
    if (p.has("filter_tau")) c->filter_tau = p.positive("filter_tau");
  };
  t.make = [](const Scenario& s) -> std::unique_ptr<controller::Controller> {
    return std::make_unique<controller::PdFiltered>(s.robot, s.target, s.controller.pd, s.controller.filter_tau);
  };
  t.echo = [](const ControllerSpec& c) {
    json j = echo_pd(c);
    j["filter_tau"] = c.filter_tau;
    return j;
  };
  return t;
}

ControllerType constant_type() {
  ControllerType t;
  t.name = "constant";
  t.keys = {"torque"};
  t.parse = [](const ControllerParams& p, ControllerSpec* c) {
    if (p.has("torque")) c->torque = p.pair("torque");
  };
  t.make = [](const Scenario& s) -> std::unique_ptr<controller::Controller> {
    return std::make_unique<controller::ConstantTorque>(s.controller.torque);
  };
  t.echo = [](const ControllerSpec& c) { return json{{"torque", vec(c.torque)}}; };
  return t;
}

ControllerType none_type() {
  ControllerType t;
  t.name = "none";
  t.make = [](const Scenario&) -> std::unique_ptr<controller::Controller> { return std::make_unique<controller::NoTorque>(); };
  t.echo = [](const ControllerSpec&) { return json::object(); };
  return t;
}

/// The registered types, in registration order. A deque keeps every
/// entry's address while others are added.
class Registry {
 public:
  Registry() {
    for (ControllerType t : {output_feedback_type(), pd_gravity_type(), pd_filtered_type(), constant_type(), none_type()}) {
      types_.push_back(std::move(t));
    }
  }

  void add(ControllerType t) {
    if (t.name.empty()) throw std::invalid_argument("register_controller_type: the type needs a name");
    if (t.name == "user") throw std::invalid_argument("register_controller_type: 'user' is reserved (a controller handed to run_scenario)");
    if (!t.make) throw std::invalid_argument("register_controller_type: type '" + t.name + "' needs a make function");
    for (const std::string& k : t.keys) {
      if (kCommonControllerKeys.count(k) || k.empty()) {
        throw std::invalid_argument("register_controller_type: type '" + t.name + "': key '" + k + "' is a common controller key");
      }
    }
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const ControllerType& have : types_) {
      if (have.name == t.name) throw std::invalid_argument("register_controller_type: type '" + t.name + "' is registered already");
    }
    types_.push_back(std::move(t));
  }

  template <typename F>
  const ControllerType* find_if(F&& f) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const ControllerType& t : types_) {
      if (f(t)) return &t;
    }
    return nullptr;
  }

  template <typename F>
  void each(F&& f) const {
    const std::lock_guard<std::mutex> lock(mutex_);
    for (const ControllerType& t : types_) f(t);
  }

 private:
  mutable std::mutex mutex_;
  std::deque<ControllerType> types_;
};

Registry& registry() {
  static Registry r;
  return r;
}

}  // namespace

void register_controller_type(ControllerType type) { registry().add(std::move(type)); }

const ControllerType* find_controller_type(const std::string& name) {
  return registry().find_if([&](const ControllerType& t) { return t.name == name; });
}

std::vector<std::string> controller_type_names() {
  std::vector<std::string> names;
  registry().each([&](const ControllerType& t) { names.push_back(t.name); });
  return names;
}

const ControllerType* premise_owner(const std::string& key) {
  return registry().find_if([&](const ControllerType& t) {
    return std::any_of(t.premises.begin(), t.premises.end(), [&](const PremiseCheck& p) { return p.key == key; });
  });
}

std::vector<std::string> premise_keys() {
  std::vector<std::string> keys;
  registry().each([&](const ControllerType& t) {
    for (const PremiseCheck& p : t.premises) keys.push_back(p.key);
  });
  return keys;
}

Check make_check(std::string name, std::string kind, std::string label, double value, double limit, std::string unit, bool at_most) {
  Check c;
  c.name = std::move(name);
  c.kind = std::move(kind);
  c.label = std::move(label);
  c.value = value;
  c.limit = limit;
  c.unit = std::move(unit);
  c.at_most = at_most;
  c.status = (at_most ? value <= limit : value >= limit) ? "pass" : "fail";
  return c;
}

}  // namespace fivebar::validation
