#pragma once
/// The lockstep runner: one scenario, both plants, each closing its own loop
/// with its own controller instance, advanced together to every output time
/// and compared (docs/validation.md).

#include <atomic>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "controller/controller.hpp"
#include "plant/plant.hpp"
#include "plant/row.hpp"
#include "validation/plants.hpp"
#include "validation/scenario.hpp"

namespace fivebar::validation {

/// One output row of either plant (plant/row.hpp: the DAE-only fields are
/// empty in the ODE's rows).
using Row = plant::Row;

/// How one plant's run ended.
struct PlantRun {
  std::string plant;            ///< "dae" or "ode"
  std::string method;           ///< formulation or stepper
  /// why this method, when it was chosen automatically (the ODE's `auto`
  /// stepper: the rule and the pole it read), else empty
  std::string method_choice;
  /// complete | singular | diverged | interrupted | timeout | step_limit |
  /// solver_failure | model_error | not_run (docs/validation.md)
  std::string status = "complete";
  std::string reason;           ///< empty when complete
  double t_reached = 0.0;       ///< last output time written [s]
  plant::SolverStats stats;
  /// the velocity peak over the plant's accepted steps (finer than the rows in a fast transient)
  plant::StepPeaks step_peaks;
  /// rows written (emitted), kept or not
  long row_count = 0;
  /// q' of the last row written [rad]
  Vec4 last_q = Vec4::Zero();
  /// the solver's name for a solver_failure (IDA's flag, ODE_...), else empty
  std::string flag;
  /// the rows, when RunOptions::keep_rows (the default)
  std::vector<Row> rows;
};

/// Every metric of a run, by the names summary.json uses.
struct Metrics {
  /// the model self-check at the start configuration (model/self_check.hpp):
  /// the largest relative mismatch of an analytic term against its
  /// independent route, and that term's name; empty if not evaluated
  std::optional<double> model_self_check;
  std::string model_self_check_term;
  /// the model cross-check (model/cross_check.hpp) on up to 64 output rows
  /// evenly spread (the DAE's; the ODE's in an ODE-only run): the largest relative difference of the
  /// reduced terms between the closed forms and the general linkage; empty
  /// if no row could be evaluated
  std::optional<double> model_cross_check;
  long model_cross_check_rows = 0;             ///< the rows it was evaluated on
  /// the DAE's force rows at its consistent start, relative (KKT route vs residual route)
  std::optional<double> dae_start_residual;
  double max_constraint_drift_position = 0.0;  ///< DAE, max |phi| [m]
  double max_constraint_drift_velocity = 0.0;  ///< DAE, max |Phi_q dq'| [m/s]
  double max_model_disagreement_q = 0.0;       ///< max |q'_DAE - q'_ODE| over q1..q4 [rad]
  double max_model_disagreement_dq = 0.0;      ///< max |dq'_DAE - dq'_ODE| [rad/s]
  double max_torque_disagreement = 0.0;        ///< max |u_DAE - u_ODE| [N m]
  /// the checked energy balance: over each output interval k, the residual
  /// |dE_k - dW_k| relative to E_ref + |E_k - E_0| + |dE_k| + |dW_k|, the
  /// largest over the run (energy_interval_residual, docs/validation.md)
  double energy_balance_dae = 0.0;
  double energy_balance_ode = 0.0;
  double energy_reference = 0.0;               ///< E_ref of the robot (energy_reference) [J]
  double energy_balance_residual_dae = 0.0;    ///< max |E - E0 - W| over the run, a figure [J]
  double energy_balance_residual_ode = 0.0;
  std::optional<double> settling_time_dae;     ///< [s]; empty if it never settles
  std::optional<double> settling_time_ode;
  double peak_torque = 0.0;                    ///< max |u_i|, DAE, over the rows [N m]
  double peak_velocity = 0.0;                  ///< max ||(dq1, dq2)||, DAE, over rows and accepted steps [rad/s]
  double min_singularity_margin = 1.0;         ///< over both plants
  // premise checks of the paper's compensator (output_feedback only)
  std::optional<double> velocity_bound;        ///< k_v implied by c1 (or given) [rad/s]
  std::optional<bool> assumption1_holds;       ///< peak_velocity <= velocity_bound
  std::optional<double> max_v2_increase;       ///< largest relative increase of V2 between samples (DAE)
  /// replay: the DAE run's torques applied open loop to the ODE plant,
  /// max |q'_DAE - q'_replay| [rad]; small while the closed-loop
  /// disagreement is large means closed-loop sensitivity, not a model error
  std::optional<double> replay_disagreement_q;
  std::string replay_status;                   ///< how the replay run ended (empty if not run)
  /// max_i |q_i - qd_i| over the actuated joints at the last row (DAE, or
  /// the ODE when the DAE did not run) [rad]; empty without rows
  std::optional<double> final_error;
};

/// One judged check of the verdict (docs/validation.md, "Verdict").
struct Check {
  std::string name;        ///< "max_constraint_drift_position", "settle_within", ...
  std::string kind;        ///< "simulation" (can the run be trusted) or "controller" (the requirements)
  std::string label;       ///< a few words for people: "DAE position closure |phi|"
  double value = 0.0;      ///< measured (infinity: never, e.g. a run that never settles)
  double limit = 0.0;
  std::string unit;        ///< "m", "rad", "" ...
  bool at_most = true;     ///< passes when value <= limit (false: value >= limit)
  /// whose rows it reads: "dae", "ode", "both" (compared or over both
  /// plants) or "model" (the model itself, before the run)
  std::string plant;
  std::string status;      ///< pass | fail | not_checked
  std::string note;        ///< why not checked, or a remark
};

/// Why a run stopped before t_end, in classes a user can act on.
struct StopInfo {
  /// singular | solver_failure_at_start | solver_failure | diverged |
  /// model_error | interrupted | timeout | step_limit
  std::string cls;
  std::string plant;       ///< the plant that stopped first ("dae" or "ode")
  double t = 0.0;          ///< its last output time [s]
  std::string reason;      ///< the plant's reason
  std::string flag;        ///< the solver's flag for solver failures
  Vec2 q = Vec2::Zero();   ///< actuated angles at the stop [rad]
};

/// A finished (or aborted) run.
struct Result {
  Scenario scenario;
  PlantRun dae;
  PlantRun ode;
  std::vector<std::string> state_names;  ///< controller state column names
  Metrics metrics;
  bool complete = true;                  ///< both plants reached t_end
  /// fail when any check failed (stopped or not), else aborted when a plant
  /// stopped early, else pass
  std::string verdict = "pass";
  std::string simulation_verdict = "pass";      ///< pass | fail | not_checked
  std::string controller_verdict = "not_checked";  ///< pass | fail | not_checked
  std::vector<Check> checks;
  /// the checks that failed, in the order of `checks` (copies)
  std::vector<Check> failed_checks;
  /// set when a plant stopped before t_end
  std::optional<StopInfo> stop;
};

/// Evaluates every check of r.scenario on r.metrics and fills checks,
/// failed_checks, the three verdicts and stop (validation/verdict.cpp).
/// run_scenario calls it; call it again after changing thresholds.
void judge(Result* r, Plants plants);

/// Called after every output time with (t, t_end).
using Progress = std::function<void(double, double)>;

/// Called with every row as it is produced, with the plant's run (its
/// `plant` says which). May throw (a write error): the run then ends with
/// that exception.
using RowCallback = std::function<void(const PlantRun&, const Row&)>;


struct RunOptions {
  Plants plants = Plants::both;
  /// called after every output time with (t, t_end); for progress lines
  Progress progress;
  /// a different robot for the ODE plant only: a deliberately wrong model,
  /// to show that the disagreement check catches it (tests)
  std::optional<model::Parameters> ode_robot;
  /// run the replay comparison (both plants only)
  bool replay = true;
  /// keep every row in the result (false: memory stays flat, rows reach
  /// only on_row; metrics are folded as the rows come either way)
  bool keep_rows = true;
  /// every row of the DAE and the ODE plant, in order (not the replay's)
  RowCallback on_row;
  /// a wall-clock limit for the whole run [s]; a clean stop with status
  /// `timeout` when it passes
  std::optional<double> timeout_s;
  /// once true, every plant stops at its next step with status
  /// `interrupted` (set it from a signal handler)
  const std::atomic<bool>* interrupt = nullptr;
};

/// The CSV column names of a controller's state (the inner controller's for
/// a SampledController), as Result::state_names gives them.
std::vector<std::string> controller_state_names(const controller::Controller& c);

/// Checks what a run needs from its scenario before anything integrates:
/// the controller can be built and both plants start with a finite state,
/// torque and energy. Throws ScenarioError naming the quantity ("the DAE
/// plant's energy is not finite at the start").
void preflight(const Scenario& s);

/// Runs the scenario with its own controller (make_controller).
Result run_scenario(const Scenario& s, const RunOptions& options = {});

/// Runs the scenario with a user's controller; each plant gets a clone. A
/// SampledController prototype is driven at its sample instants.
Result run_scenario(const Scenario& s, const controller::Controller& prototype, const RunOptions& options = {});

}  // namespace fivebar::validation
