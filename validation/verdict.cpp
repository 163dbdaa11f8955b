/// The verdict of a run: every check evaluated on what was computed, two
/// verdicts (simulation: can the run be trusted; controller: does it meet
/// the scenario's requirements) and the class of an early stop.

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "model/cross_check.hpp"
#include "model/self_check.hpp"
#include "validation/controller_types.hpp"
#include "validation/runner.hpp"

namespace fivebar::validation {
namespace {

constexpr double kNever = std::numeric_limits<double>::infinity();

Check not_checked(Check c, std::string why) {
  c.status = "not_checked";
  c.note = std::move(why);
  return c;
}

/// The first plant to stop early, and why, in classes a user can act on.
std::optional<StopInfo> stop_of(const Result& r) {
  const PlantRun* first = nullptr;
  for (const PlantRun* p : {&r.dae, &r.ode}) {
    if (p->status == "complete" || p->status == "not_run" || p->status == "partner_stopped") continue;
    if (!first || p->t_reached < first->t_reached) first = p;
  }
  if (!first) return std::nullopt;
  StopInfo s;
  s.plant = first->plant;
  s.t = first->t_reached;
  s.reason = first->reason;
  s.flag = first->flag;
  s.q = first->last_q.head<2>();
  s.cls = first->status;
  if (first->status == "solver_failure" && first->row_count <= 1) s.cls = "solver_failure_at_start";
  return s;
}

}  // namespace

void judge(Result* r, Plants plants) {
  const Scenario& s = r->scenario;
  const Checks& c = s.checks;
  const Limits l = limits_in_force(s);
  const Metrics& m = r->metrics;
  r->checks.clear();
  r->failed_checks.clear();
  std::vector<Check>& out = r->checks;
  const std::string sim = "simulation", ctl = "controller";
  {
    Check k = make_check("model_self_check", sim, "model terms against independent routes (start, target)", m.model_self_check.value_or(0.0),
                   model::kSelfCheckLimit, "");
    if (!m.model_self_check_term.empty()) k.note = "worst term: " + m.model_self_check_term;
    out.push_back(m.model_self_check ? k : not_checked(k, "the start cannot be assembled"));
  }
  {
    Check k = make_check("model_cross_check", sim, "reduced terms: closed forms against the general linkage (rows)",
                         m.model_cross_check.value_or(0.0), model::kModelCrossCheckLimit, "");
    k.note = "on " + std::to_string(m.model_cross_check_rows) + " rows";
    out.push_back(m.model_cross_check ? k : not_checked(k, "no row could be evaluated"));
  }
  if (plants != Plants::ode_only) {
    Check k = make_check("dae_start_residual", sim, "DAE residual at its consistent start", m.dae_start_residual.value_or(0.0),
                   kStartResidualLimit, "");
    out.push_back(m.dae_start_residual ? k : not_checked(k, "the start cannot be evaluated"));
    out.push_back(make_check("max_constraint_drift_position", sim, "DAE position closure |phi|", m.max_constraint_drift_position,
                       l.max_constraint_drift, "m"));
    out.push_back(make_check("max_constraint_drift_velocity", sim, "DAE velocity closure |Phi_q dq'|", m.max_constraint_drift_velocity,
                       l.max_velocity_drift, "m/s"));
    out.push_back(make_check("energy_balance_dae", sim, "DAE energy balance per output interval", m.energy_balance_dae,
                       l.max_energy_balance_dae, ""));
  }
  if (plants == Plants::both) {
    out.push_back(make_check("max_model_disagreement_q", sim, "DAE vs ODE joint angles", m.max_model_disagreement_q,
                       l.max_model_disagreement, "rad"));
  }
  if (plants != Plants::dae_only) {
    out.push_back(make_check("energy_balance_ode", sim, "ODE energy balance per output interval", m.energy_balance_ode,
                       l.max_energy_balance_ode, ""));
  }

  const Requirements& q = s.requirements;
  r->stop = stop_of(*r);
  // The motion requirements need the whole run, unless the stop is the
  // motion's own end: a linkage at the singularity or a diverged loop did
  // not settle and holds its last state. Other stops (interrupt, timeout,
  // budget, a solver failure) say nothing about the controller.
  const bool judged_to_end = r->complete || (r->stop && (r->stop->cls == "singular" || r->stop->cls == "diverged"));
  std::ostringstream stopped, tolerance;
  if (r->stop) stopped << "the run stopped (" << r->stop->cls << ") at t = " << r->stop->t << " s";
  tolerance << "settling time (|q - qd| < " << c.settle_tolerance << " rad for good)";
  auto motion = [&](Check k) {
    if (!judged_to_end) return not_checked(k, stopped.str());
    if (!r->complete) k.note = stopped.str();
    return k;
  };
  if (q.settle_within) {
    const std::optional<double>& t = plants == Plants::ode_only ? m.settling_time_ode : m.settling_time_dae;
    out.push_back(motion(make_check("settle_within", ctl, tolerance.str(), t.value_or(kNever), *q.settle_within, "s")));
  }
  if (q.final_error) {
    out.push_back(motion(make_check("final_error", ctl, "final error max |q_i - qd_i|", m.final_error.value_or(kNever), *q.final_error, "rad")));
  }
  if (q.max_torque) out.push_back(make_check("max_torque", ctl, "peak torque max |u_i|", m.peak_torque, *q.max_torque, "N m"));
  if (q.max_velocity) {
    out.push_back(make_check("max_velocity", ctl, "peak velocity ||(dq1, dq2)||", m.peak_velocity, *q.max_velocity, "rad/s"));
  }
  if (q.min_singularity_margin) {
    out.push_back(make_check("min_singularity_margin", ctl, "smallest singularity margin", m.min_singularity_margin,
                       *q.min_singularity_margin, "", false));
  }
  // premise checks belong to the controller type that defines them: judged
  // when that type ran, not checked on any other controller
  const ControllerType* mine = find_controller_type(s.controller.type);
  for (const std::string& key : q.premises) {
    const ControllerType* owner = premise_owner(key);
    if (!owner) throw std::invalid_argument("requirements.premise." + key + ": no controller type defines it");
    const PremiseCheck& premise = *std::find_if(owner->premises.begin(), owner->premises.end(), [&](const PremiseCheck& p) { return p.key == key; });
    std::optional<Check> k;
    if (mine == owner) k = premise.judge(s, m);
    if (k) {
      out.push_back(*k);
      continue;
    }
    const std::string why = mine == owner ? "no rows"
                                          : "a premise of " + owner->premise_owner + "; the controller is " + s.controller.type +
                                                (s.controller.name.empty() ? "" : " '" + s.controller.name + "'");
    out.push_back(not_checked(make_check(key, ctl, premise.label, 0.0, 0.0, ""), why));
  }

  auto verdict_of = [&](const std::string& kind) {
    bool any = false, failed = false, unchecked = false;
    for (const Check& k : out) {
      if (k.kind != kind) continue;
      any = true;
      failed = failed || k.status == "fail";
      unchecked = unchecked || k.status == "not_checked";
    }
    if (failed) return std::string("fail");
    return any && !unchecked ? std::string("pass") : std::string("not_checked");
  };
  // the plant each check reads (Metrics documents where each value comes from)
  const std::string judged_plant = plants == Plants::ode_only ? "ode" : "dae";
  for (Check& k : out) {
    if (k.name == "model_self_check" || k.name == "model_cross_check") k.plant = "model";
    else if (k.name == "max_model_disagreement_q" || k.name == "min_singularity_margin") k.plant = plants == Plants::both ? "both" : judged_plant;
    else if (k.name == "energy_balance_ode") k.plant = "ode";
    else k.plant = judged_plant;
  }
  for (const Check& k : out) {
    if (k.status == "fail") r->failed_checks.push_back(k);
  }
  r->simulation_verdict = verdict_of(sim);
  r->controller_verdict = verdict_of(ctl);
  // a failed check is a failure whether or not the run went on to t_end
  if (r->simulation_verdict == "fail" || r->controller_verdict == "fail") {
    r->verdict = "fail";
  } else {
    r->verdict = r->complete ? "pass" : "aborted";
  }
}

}  // namespace fivebar::validation
