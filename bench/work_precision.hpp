#pragma once
/// The work-precision study (docs/benchmarks.md): every solver
/// configuration of both plants at several tolerances, on four scenarios,
/// against a tight reference; and how the cost grows with simulated time
/// and with the gain L. `scripts/bench` runs it through
/// fivebar-work-precision; a smoke test runs a small slice.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "validation/scenario.hpp"

namespace fivebar::bench {

/// One solver configuration: a DAE formulation or an ODE stepper.
struct Config {
  std::string name;   ///< "dae-ggl", "dae-index1-baumgarte", "ode-rosenbrock4", ...
  bool dae = true;
  dae::Formulation formulation = dae::Formulation::ggl;
  double baumgarte = 0.0;  ///< alpha = beta [1/s], index1 only
  ode::Stepper stepper = ode::Stepper::rosenbrock4;
  /// the "before" configurations of docs/benchmarks.md: SUNDIALS' own
  /// vector and dense solver, rosenbrock4's forward-difference Jacobian
  bool fivebar_kernels = true;
  ode::Jacobian jacobian = ode::Jacobian::analytic;
};

/// ggl, index1, index1 with Baumgarte (alpha = beta = 20 1/s), index3,
/// rosenbrock4, dopri5, the automatic stepper, and the two "before"
/// configurations: ggl on SUNDIALS' kernels, rosenbrock4 with the
/// forward-difference Jacobian.
std::vector<Config> all_configs();

/// The study's scenarios by name: free_fall, pd_move, paper_L20, paper_L800
/// (scenario files free-fall, pd-gravity, paper-fig3 with L = 20, paper-fig3).
validation::Scenario study_scenario(const std::string& name, const std::filesystem::path& scenario_dir);

/// s with the configuration and the tolerance applied (atol = rtol / 100,
/// as `fivebar validate --rtol`).
validation::Scenario configured(validation::Scenario s, const Config& c, double rtol);

struct Measurement {
  std::string status;      ///< complete, singular, solver_failure, model_error, refused (at reset)
  double t_reached = 0.0;
  double wall_s = 0.0;     ///< median over the repeats of the integration's wall time [s]
  int repeats = 0;
  long steps = 0, rhs_evals = 0, jacobian_evals = 0;
  double peak_drift_position = 0.0;  ///< max |phi(q')| over the rows [m], recomputed from q'
  double peak_drift_velocity = 0.0;  ///< max |Phi_q dq'| [m/s]
  std::vector<double> t;             ///< output times
  std::vector<Vec4> q;               ///< q' at the output times
};

/// Runs one plant `repeats` times (the first run's rows are kept).
Measurement measure(const validation::Scenario& s, const Config& c, int repeats);

/// max over the shared output times and the four angles of the wrapped
/// |q' - q'_ref| [rad]; empty when the run stopped early.
std::optional<double> max_error(const Measurement& run, const Measurement& ref);

struct StudyOptions {
  std::filesystem::path scenario_dir = "scenarios";
  std::vector<std::string> scenarios = {"free_fall", "pd_move", "paper_L20", "paper_L800"};
  std::vector<double> rtols = {1e-4, 1e-6, 1e-8, 1e-10};
  std::vector<Config> configs = all_configs();
  int repeats = 5;
  /// the reference tolerance (ggl, cross-checked by rosenbrock4)
  double reference_rtol = 1e-12;
  /// progress lines on stderr
  bool verbose = false;
};

struct ReferenceInfo {
  std::string scenario;
  std::string status;     ///< of the ggl reference
  /// max |q'_ggl - q'_rosenbrock4| at reference_rtol [rad]: the reference's own accuracy
  std::optional<double> cross_check;
};

struct StudyRow {
  std::string scenario;
  Config config;
  double rtol = 0.0, atol = 0.0;
  Measurement m;
  std::optional<double> error;
};

struct Study {
  std::vector<ReferenceInfo> references;
  std::vector<StudyRow> rows;
};

Study run_study(const StudyOptions& o);

/// The CSV of the study, one row per (scenario, configuration, rtol). An
/// unknown value (the error of a run that stopped early) is an empty cell;
/// no cell is NaN. Columns: docs/benchmarks.md.
std::string study_csv(const Study& s);

/// The columns of study_csv, in order.
const std::vector<std::string>& study_columns();

struct GrowthRow {
  std::string study;      ///< "t_end" or "L"
  std::string scenario;
  std::string config;
  double t_end = 0.0;
  double gain_l = 0.0;    ///< L of the compensator, 0 for the PD move
  Measurement m;
};

/// The PD move at t_end 1, 10, 100 s (ggl, rosenbrock4) and the paper's
/// move with L = 20, 100, 800 (ggl, rosenbrock4, dopri5), at rtol 1e-8.
std::vector<GrowthRow> run_growth(const StudyOptions& o);

std::string growth_csv(const std::vector<GrowthRow>& rows);

}  // namespace fivebar::bench
