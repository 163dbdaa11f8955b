#pragma once
/// Sweeps: one base scenario, axes over its keys, many samples
/// (docs/sweeps.md). This part is the sweep file, the samples it defines and
/// what one sample's run becomes (an outcome and a row of samples.csv); the
/// runner over threads, shards and resumed runs is validation/sweep_run.hpp.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "validation/linkage_scenario.hpp"
#include "validation/runner.hpp"
#include "validation/scenario.hpp"

namespace YAML {
class Node;
}

namespace fivebar::validation {

/// Most samples a sweep may define (grid points x count); more is refused
/// before anything runs.
inline constexpr std::size_t kMaxSweepSamples = 1'000'000;
/// Largest sweep file read [bytes].
inline constexpr std::size_t kMaxSweepBytes = 1 << 20;

/// A sweep file that cannot be used: "<file>:<line>:<column>: <key path>:
/// <what is wrong>", as for scenarios (exit 2).
class SweepError : public ScenarioError {
 public:
  using ScenarioError::ScenarioError;
};

/// A grid axis: every value, full factorial with the other grid axes. A
/// path with [*] sets every element to the value.
struct GridAxis {
  std::string path;
  std::vector<double> values;
};

enum class Distribution { uniform, normal, relative_uniform };

/// A random axis, drawn `count` times per grid point. A path with [*] is
/// expanded into one axis per element, each drawn on its own.
struct RandomAxis {
  std::string path;
  Distribution distribution = Distribution::uniform;
  /// uniform: low, high; normal: mean, std; relative_uniform: the fraction
  /// f (base (1 + f (2U - 1))) and the base value (from the base scenario)
  double a = 0.0, b = 0.0;
  double base = 0.0;
};

/// How one sample ended (exactly one).
enum class Outcome {
  converged,            ///< settled by t_end on every plant run
  not_converged,        ///< ran to t_end without settling, or diverged
  singular,             ///< reached the parallel singularity
  solver_failure,       ///< a solver or model failure, a step limit
  verification_failed,  ///< the simulation verdict failed: the run cannot be trusted
  infeasible_start,     ///< the start cannot be assembled or is singular (not the controller's failure)
};
inline constexpr Outcome kOutcomes[] = {Outcome::converged,      Outcome::not_converged,       Outcome::singular,
                                        Outcome::solver_failure, Outcome::verification_failed, Outcome::infeasible_start};
std::string to_string(Outcome o);
/// Throws std::invalid_argument for an unknown name.
Outcome parse_outcome(const std::string& name);

struct SweepSpec {
  std::string source;       ///< the sweep file (or the name given to parse_sweep_text)
  std::string name;
  std::string base_source;  ///< the base scenario's file, or "<source> (inline base)"
  std::vector<GridAxis> grid;
  std::vector<RandomAxis> random;  ///< [*] expanded
  std::size_t count = 1;           ///< draws per grid point
  std::uint64_t seed = 1;
  Plants plants = Plants::both;
  std::vector<std::string> group_by;  ///< grid axis paths
  /// `set:`: key paths of the base given one value for every sample, in
  /// the file's order (path, value as written)
  std::vector<std::pair<std::string, std::string>> set;
  /// the base scenario as YAML with what the axes need made explicit (the
  /// robot in full when an axis names robot.*, controller.model, angles in
  /// the unit the axes use)
  std::string prepared_base;
  /// the base scenario as parsed (its name, t_end, checks); unused when
  /// the base is a scenario on a linkage
  Scenario base;
  /// the base when it is a scenario on a linkage (robot: {kind: linkage}):
  /// its samples run on the general plants (run_mechanism), its robot is
  /// written inline in prepared_base
  std::optional<LinkageScenario> linkage;
  /// FNV-1a 64 of the description (axes, seed, count, plants, group_by) and
  /// the prepared base, not of the files' paths: runs of the same sweep agree
  /// wherever they were started
  std::string fingerprint;

  std::size_t grid_points() const;
  std::size_t samples() const { return grid_points() * count; }
  /// the CSV column names of the axes: grid paths, then random paths
  std::vector<std::string> axis_columns() const;
  /// the echo in sweep.json and summary.json
  nlohmann::json describe() const;
};

/// Reads and checks a sweep file: every axis path names a key of the base
/// scenario, every grid value and the support of every random axis (a
/// normal's mean +- 6 std) is accepted by the scenario parser, the number
/// of samples is within kMaxSweepSamples. Throws SweepError.
SweepSpec parse_sweep_file(const std::string& path);
/// The same from text; `dir` resolves a relative base path.
SweepSpec parse_sweep_text(const std::string& text, const std::string& source, const std::filesystem::path& dir);

/// What defines sample `index` (0 .. samples() - 1): its grid point (last
/// grid axis fastest), its draw, its seed and the axis values (grid, then
/// random), from (seed, index) alone.
struct SampleAxes {
  std::size_t index = 0;
  std::size_t grid_point = 0;
  std::size_t draw = 0;
  std::uint32_t seed = 0;
  std::vector<double> values;
};
SampleAxes sample_axes(const SweepSpec& spec, std::size_t index);

/// Builds sample scenarios from a spec; one per thread (it keeps its own
/// copy of the base's YAML).
class SampleBuilder {
 public:
  explicit SampleBuilder(const SweepSpec& spec);
  ~SampleBuilder();
  SampleBuilder(const SampleBuilder&) = delete;
  SampleBuilder& operator=(const SampleBuilder&) = delete;

  /// The sample's scenario file (what `fivebar sweep extract` writes).
  std::string yaml(const SampleAxes& a) const;
  /// The sample's scenario document: the base with the axis values written
  /// in (yaml() emits it; scenario() reads it without a text round trip).
  YAML::Node node(const SampleAxes& a) const;
  /// The sample's scenario. Throws ScenarioError if the values are refused.
  Scenario scenario(const SampleAxes& a) const;
  /// The same for a sweep over a linkage scenario (SweepSpec::linkage).
  LinkageScenario linkage(const SampleAxes& a) const;

 private:
  const SweepSpec& spec_;
  std::unique_ptr<YAML::Node> base_;
  /// the axis columns' paths, split once (not per sample)
  struct Paths;
  std::unique_ptr<Paths> paths_;
};

/// One finished sample: a row of samples.csv.
struct SampleRecord {
  SampleAxes axes;
  Outcome outcome = Outcome::infeasible_start;
  std::string simulation_verdict = "not_checked";
  std::string controller_verdict = "not_checked";
  std::optional<double> settling_time;  ///< [s], the DAE's (the ODE's when the DAE did not run)
  std::optional<double> final_error;    ///< [rad]
  std::optional<double> peak_torque, peak_velocity, min_margin;
  std::optional<double> drift;          ///< DAE max |phi| [m]
  std::optional<double> disagreement;   ///< max |q'_DAE - q'_ODE| [rad]
  std::optional<double> energy_dae, energy_ode;
  /// the names of the checks that failed, in the verdict's order, joined by
  /// ';' (empty when none did): which check a verification_failed sample failed
  std::string failed_checks;
  double wall_s = 0.0;
};

/// The outcome of a finished run (not an interrupted one).
Outcome classify(const Result& r, Plants plants);
/// The record of a run of sample a.
SampleRecord make_record(const SampleAxes& a, const Result& r, Plants plants, double wall_s);

/// The outcome of a linkage run (both plants): as classify, with the
/// general plants' statuses (singular; solver_failure or assembly_failure)
/// and settled meaning within kMechanismSettleTolerance of the target on both.
Outcome classify(const MechanismRunResult& r);
/// The record of a linkage run of sample a.
SampleRecord make_record(const SampleAxes& a, const MechanismRunResult& r, double wall_s);

/// samples.csv: its header and one row (both end in '\n'; empty cells for
/// absent values, never NaN).
std::string samples_csv_header(const SweepSpec& spec);
std::string samples_csv_row(const SampleRecord& r);
/// The index and the cells of a row as written (for resume and merge).
/// Throws std::invalid_argument naming what is wrong.
std::vector<std::string> split_csv_row(const std::string& line);
/// The position of a fixed column (outcome, settling_time ...) in a header
/// split by split_csv_row. Throws SweepError when it is missing.
std::size_t csv_column(const std::vector<std::string>& columns, const std::string& name);

/// Statistics of one group of samples (docs/sweeps.md, "Statistics").
struct GroupStats {
  std::map<std::string, double> key;  ///< the group_by axes' values
  std::map<Outcome, std::size_t> counts;
  std::size_t n = 0;                  ///< samples judged: all but infeasible_start
  std::optional<double> converged_fraction, standard_error;
  std::optional<double> wilson_low, wilson_high;
  /// the 95 % upper bound of the failure fraction when none failed (3 / n)
  std::optional<double> failure_upper_95;
  nlohmann::json to_json() const;
};
/// Counts and fraction from the counts; Wilson's 95 % interval
/// (z = 1.959964) for converged / n.
void finish_stats(GroupStats* g);

/// z of the two-sided 95 % normal interval.
inline constexpr double kZ95 = 1.959963984540054;

}  // namespace fivebar::validation
