#pragma once
/// A run of a mechanism file on both general plants side by side
/// (docs/mechanisms.md, "fivebar mechanism"): the DAE (MechanismDae) and the
/// reduced ODE (MechanismOde) from rest at the file's configuration, passive
/// or under a joint PD law on the actuated coordinates, judged by the
/// checks a five-bar run has (closure drift, agreement of the plants, the
/// energy balance E - E0 = W of each plant) with limits set from the
/// tolerance.

#include <functional>
#include <memory>
#include <atomic>
#include <optional>
#include <string>
#include <vector>

#include "controller/output_feedback.hpp"
#include "dae/options.hpp"
#include "model/mechanism.hpp"
#include "model/planar_linkage.hpp"
#include "ode/dense_stepper.hpp"
#include "plant/row.hpp"
#include "validation/mechanism_file.hpp"
#include "validation/plants.hpp"

namespace fivebar::validation {

/// One output row of a plant (plant/row.hpp; runner.hpp names it too).
using Row = plant::Row;

/// u = kp (target - q_a) - kd v_a on the actuated coordinates, one gain
/// and target per actuator [N m/rad, N m s/rad, rad] (N/m, N s/m, m for a
/// prismatic joint); with gravity, plus the static load at q
/// (model::calc_static_load: gravity, springs and constant torques), which
/// makes the target an equilibrium of a fully actuated mechanism.
struct MechanismPd {
  std::vector<double> kp, kd, target;
  bool gravity = false;
};

/// The paper's output-feedback compensator (controller::MechanismCompensator)
/// on a fully actuated mechanism: its set point, one per independent
/// coordinate [rad or m], and its gains (L, a, b, c1).
struct MechanismCompensatorSpec {
  std::vector<double> target;
  controller::OutputFeedbackGains gains;
};

/// What the input law must achieve, judged on the DAE plant's rows (the
/// reference plant, as the five-bar's requirements are; the ODE's in a run
/// of the ODE alone): the controller verdict. Each is optional.
struct MechanismRequirements {
  /// settled (MechanismMetrics::settling_time) no later than this [s]; needs a target
  std::optional<double> settle_within;
  /// MechanismMetrics::final_error at most this [rad or m]; needs a target
  std::optional<double> final_error;
  /// the peak input max |u_k| at most this [N m or N]
  std::optional<double> max_input;
  bool any() const { return settle_within || final_error || max_input; }
};

struct MechanismRunOptions {
  double t_end = 1.0;       ///< [s]
  double output_dt = 1e-3;  ///< [s]
  double rtol = 1e-8;       ///< both plants; atol = rtol / 100
  long max_steps = 200000;  ///< each plant's budget of accepted steps (a stop, step_limit, past it)
  /// Wall-clock limit [s] from the run's start (`--timeout`): both plants
  /// stop at their next step, status timeout, the rows so far kept.
  std::optional<double> timeout_s;
  /// Once true (a signal handler's flag), both plants stop at their next
  /// step, status interrupted (`fivebar mechanism`'s SIGINT and SIGTERM).
  /// Borrowed; null: none.
  const std::atomic<bool>* interrupt = nullptr;
  /// The plants to integrate. With one, the other's status is "not_run",
  /// the checks that need it are not_checked, and the requirements are
  /// judged on the plant that ran (`fivebar mechanism --plants`, a sweep's
  /// `plants: dae | ode`).
  Plants plants = Plants::both;
  /// the DAE plant's form: ggl (default), index1 or index3 (dae::MechanismDaeOptions)
  dae::Formulation formulation = dae::Formulation::ggl;
  /// The ODE plant's stepper (a scenario's `simulation.stepper`, `--stepper`);
  /// none: ode_stepper_of's default.
  std::optional<ode::DenseStepperKind> ode_stepper;
  std::optional<MechanismPd> pd;
  /// the paper's compensator instead of the PD (not with pd or input)
  std::optional<MechanismCompensatorSpec> compensator;
  /// the controller verdict's requirements (none: no controller verdict)
  MechanismRequirements requirements;
  /// A law of the caller's instead of the PD (u from t, q, v: every
  /// coordinate, nu inputs), e.g. a Python controller; not with pd. Each
  /// plant calls its own copy, at its trial states. Its model::InputError
  /// stops the run: run_mechanism passes it on.
  model::MechanismInput input;
  /// A law of the caller's with a state of its own (model::MechanismLaw;
  /// each plant runs its own clone), instead of input; summary.json calls
  /// it, as input, law "user".
  std::shared_ptr<const model::MechanismLaw> law;
  /// The model the PD's static load and the compensator are designed on
  /// (a scenario's `controller.model`): the same joints, closures and
  /// actuators as the run's mechanism, other parameters; both plants run
  /// the run's mechanism, so a model error is the difference. Null: the
  /// run's mechanism itself.
  std::shared_ptr<const model::PlanarLinkage> controller_model;
};

/// The ODE plant's stepper for these options: the one named, else
/// rosenbrock4 under the compensator (its observer's poles grow as L a and
/// L^2 b: stiff) and dopri5 otherwise.
ode::DenseStepperKind ode_stepper_of(const MechanismRunOptions& o);

struct MechanismCheck {
  std::string name, label;
  double value = 0.0, limit = 0.0;  ///< value is +inf for a requirement that was never met (never settled)
  std::string status;  ///< pass | fail | not_checked
  std::string note;
  std::string kind = "simulation";  ///< simulation (the plants' consistency) | controller (a requirement)
};

/// The error band a PD run counts as settled in: 1e-3 of the coordinate's
/// unit (rad, or m for a prismatic joint), the five-bar runs' tolerance.
inline constexpr double kMechanismSettleTolerance = 1e-3;

/// How one plant's motion served the input law, over its rows.
struct MechanismMetrics {
  double peak_input = 0.0;  ///< max |u_k| [N m or N]
  /// max over the rows of the norm of the actuated coordinates' rates [rad/s or m/s]
  double peak_velocity = 0.0;
  /// min over the rows of the singularity measure (Mechanism::singularity_measure)
  double min_margin = 1.0;
  /// with a target (PD or compensator): max_k |target_k - q_a,k| at the last row [rad or m]
  std::optional<double> final_error;
  /// with a target: the first output time from which that error stays
  /// within kMechanismSettleTolerance to the last row; none if it never does
  std::optional<double> settling_time;
};

struct MechanismRunResult {
  /// complete | solver_failure | singular | assembly_failure | not_run
  /// (each plant; singular and assembly_failure the ODE's: below the
  /// singularity threshold, Newton lost the branch; not_run: not among
  /// MechanismRunOptions::plants)
  std::string dae_status = "complete", ode_status = "complete";
  std::string dae_reason, ode_reason;
  double dae_t = 0.0, ode_t = 0.0;  ///< last output time reached [s]
  long rows = 0;
  MechanismMetrics dae_metrics, ode_metrics;
  std::vector<MechanismCheck> checks;  ///< the simulation checks, then the requirements (kind controller)
  /// none (no requirement given) | pass | fail | not_checked (the DAE plant
  /// stopped before the end, so settling and the final error say nothing)
  std::string controller_verdict = "none";
  std::string verdict;  ///< pass | fail (a check or a requirement failed) | aborted
};

/// Refuses options the run cannot use (std::invalid_argument naming the
/// option): t_end, output_dt, rtol, a PD or a compensator with the wrong
/// number of entries, more than one law.
void validate_mechanism_run(const MechanismFile& file, const MechanismRunOptions& options);

/// The run's input law (the PD, the compensator or the caller's input),
/// null for a passive run: what each plant clones. The mechanism is
/// borrowed. Validates the options first.
std::unique_ptr<model::MechanismLaw> make_mechanism_law(const MechanismFile& file, const MechanismRunOptions& options);

/// Runs both plants to t_end, handing each row to on_row (plant "dae" or
/// "ode") as it is produced, and judges the run. An input law's
/// model::InputError ends it, thrown on.
MechanismRunResult run_mechanism(const MechanismFile& file, const MechanismRunOptions& options,
                                 const std::function<void(const std::string& plant, const Row&)>& on_row);

}  // namespace fivebar::validation
