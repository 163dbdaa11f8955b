/// The fault-injection suite: one realistic bug at a time in one route of
/// the code (model/fault_injection.hpp), and the default run (the paper's
/// Fig. 3, L = 800, as `fivebar validate` with no arguments runs it) must
/// not pass. The table it prints is the one in docs/validation.md.
///
/// Two faults are invisible to every check by construction; their tests
/// say why and assert exactly that (if one starts failing, a check learnt to
/// see it: move it to the caught list and update the docs).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "model/fault_injection.hpp"
#include "validation/runner.hpp"
#include "validation/scenario.hpp"

namespace fivebar::validation {
namespace {

using fault::Fault;

/// Switches a fault on for the lifetime of the guard.
class Injected {
 public:
  explicit Injected(Fault f) { fault::active() = f; }
  ~Injected() { fault::active() = Fault::none; }
  Injected(const Injected&) = delete;
  Injected& operator=(const Injected&) = delete;
};

/// The default run, bounded in wall time so that a fault which stalls a
/// solver ends as a judged stop instead of a hang.
Result default_run() {
  RunOptions o;
  o.keep_rows = false;
  o.timeout_s = 120.0;
  return run_scenario(builtin_paper_fig3(), o);
}

/// Every failed check with its value / limit, furthest over first:
/// "energy_balance_ode 370, model_self_check 1.4e+05"; the stop class when none.
std::string failures(const Result& r) {
  constexpr double kInf = std::numeric_limits<double>::infinity();
  std::vector<std::pair<double, std::string>> over;
  for (const Check& c : r.checks) {
    if (c.status != "fail") continue;
    over.emplace_back(c.at_most ? (c.limit > 0.0 ? c.value / c.limit : kInf) : (c.value > 0.0 ? c.limit / c.value : kInf), c.name);
  }
  std::sort(over.begin(), over.end(), [](const auto& a, const auto& b) { return a.first > b.first; });
  std::string out;
  for (const auto& [factor, name] : over) {
    char buf[32];
    std::snprintf(buf, sizeof buf, " %.2g", factor);
    out += (out.empty() ? "" : ", ") + name + buf;
  }
  return out.empty() ? "(none)" : out;
}

struct Case {
  Fault fault;
  const char* name;
  const char* route;
};

const Case kVisible[] = {
    {Fault::gravity_lever_arm, "gravity_lever_arm", "g' (serial gravity)"},
    {Fault::gravity_distal_angle, "gravity_distal_angle", "g' (serial gravity)"},
    {Fault::mass_coupling_factor, "mass_coupling_factor", "D' (serial inertia)"},
    {Fault::inertia_about_joint, "inertia_about_joint", "D' (serial inertia, consistent everywhere)"},
    {Fault::coriolis_sign, "coriolis_sign", "C' dq' (serial Coriolis)"},
    {Fault::potential_com, "potential_com", "V (energy)"},
    {Fault::kinetic_inertia_dropped, "kinetic_inertia_dropped", "T (energy)"},
    {Fault::constraint_relative_angle, "constraint_relative_angle", "phi"},
    {Fault::jacobian_absolute_angle, "jacobian_absolute_angle", "Phi_q"},
    {Fault::bias_term_dropped, "bias_term_dropped", "gamma"},
    {Fault::rho_sign, "rho_sign", "rho"},
    {Fault::rho_dot_sign, "rho_dot_sign", "rho-dot dq"},
    {Fault::reduced_gravity_top_rows, "reduced_gravity_top_rows", "g = rho^T g'"},
    {Fault::dae_multiplier_rows, "dae_multiplier_rows", "DAE residual"},
    {Fault::dae_work_integrand, "dae_work_integrand", "DAE work"},
    {Fault::ode_torque_swapped, "ode_torque_swapped", "ODE right-hand side"},
    {Fault::observer_innovation_sign, "observer_innovation_sign", "controller (observer)"},
    {Fault::observer_printed_line, "observer_printed_line", "controller (control law)"},
};

TEST(Faults, TheCorrectCodePassesTheDefaultRun) {
  const Result r = default_run();
  EXPECT_EQ(r.verdict, "pass");
}

TEST(Faults, TheDefaultRunFailsForEveryVisibleFault) {
  std::printf("| fault | route | verdict | stop | failed checks, value / limit |\n|---|---|---|---|---|\n");
  int caught = 0;
  for (const Case& c : kVisible) {
    Result r;
    {
      const Injected on(c.fault);
      r = default_run();
    }
    const std::string check = failures(r);
    std::printf("| `%s` | %s | %s | %s | %s |\n", c.name, c.route, r.verdict.c_str(), r.stop ? r.stop->cls.c_str() : "-",
                check.c_str());
    EXPECT_EQ(r.verdict, "fail") << c.name << ": " << check;
    caught += r.verdict == "fail" ? 1 : 0;
  }
  const double share = static_cast<double>(caught) / static_cast<double>(std::size(kVisible));
  std::printf("caught %d of %zu visible faults (%.0f %%)\n", caught, std::size(kVisible), 100.0 * share);
  EXPECT_GE(share, 0.95);
}

// --- invisible by construction ---------------------------------------------

TEST(Faults, AWrongNewtonMatrixChangesTheCostNotTheSolution) {
  // The DAE's Jacobian only steers Newton; IDA converges to the residual's
  // root whatever the matrix, as long as it converges. The answer moves by
  // no more than the integration error (the disagreement limit, 1e3 rtol).
  const Result right = default_run();
  Result wrong;
  {
    const Injected on(Fault::dae_jacobian_mass);
    wrong = default_run();
  }
  EXPECT_EQ(wrong.verdict, "pass");
  EXPECT_NEAR(wrong.metrics.max_model_disagreement_q, right.metrics.max_model_disagreement_q,
              limits_in_force(builtin_paper_fig3()).max_model_disagreement);
  EXPECT_GE(wrong.dae.stats.rhs_evals, right.dae.stats.rhs_evals);
}

TEST(Faults, ADriftMetricReadingOneComponentIsInvisibleOnACorrectPlant) {
  // A correct plant's drift is far below the limit in every component, so
  // the default run passes with or without the fault; the metric's own test
  // (Metrics.EachMetricReadsEveryComponent) is what catches it.
  const Injected on(Fault::drift_metric_one_component);
  const Result r = default_run();
  EXPECT_EQ(r.verdict, "pass");
}

}  // namespace
}  // namespace fivebar::validation
