#pragma once
/// A finished run read back from its directory: summary.json, dae.csv and
/// ode.csv as `fivebar validate` wrote them (docs/validation.md). The
/// report is made from these files alone, so `fivebar report DIR` and
/// `fivebar validate` produce the same page.

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace fivebar::report {

/// Thrown when a directory holds no run, or a file of it is malformed.
/// The message names the file (and line and column where it applies).
class RunFilesError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Folds over every row of a plant's file, whether the row is kept or not.
struct RowFolds {
  long rows = 0;              ///< rows in the file
  double peak_torque = 0.0;   ///< max |u_i| [N m]
  double peak_velocity = 0.0; ///< max ||(dq1, dq2)|| [rad/s]
  double min_margin = 1.0;    ///< min |sin(q1 + q3 - q2 - q4)|
};

/// One CSV file, column by column: every row, or (read_run) a thinned set
/// that always holds the first and the last row.
struct Table {
  std::vector<std::string> names;
  /// columns[i] holds the values of names[i], one per kept row
  std::vector<std::vector<double>> columns;
  /// over all rows of the file (filled where the columns exist)
  RowFolds folds;

  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  bool has(const std::string& name) const;
  /// The column called name; throws RunFilesError when there is none.
  const std::vector<double>& operator[](const std::string& name) const;
};

/// Which rows a read keeps: every stride-th, every dense_stride-th while
/// t <= dense_until (the report's start-of-run zoom), and the last. A
/// stride of 1 keeps all.
struct RowPlan {
  std::size_t stride = 1;
  double dense_until = -1.0;
  std::size_t dense_stride = 1;
  /// E_ref of the run [J] (summary metrics.energy_reference), or <= 0 for
  /// none: with it, a file with energy and work columns gains the column
  /// kEnergyIntervalColumn
  double energy_reference = 0.0;
};

/// The derived column holding, at each kept row, the largest per-interval
/// energy-balance residual (validation::energy_interval_residual) of the
/// intervals since the kept row before: thinning keeps the check's envelope.
inline constexpr const char* kEnergyIntervalColumn = "energy_interval";

/// Parses CSV text with a header line of column names and numeric cells.
/// `what` names the source in error messages ("DIR/dae.csv").
Table parse_csv(const std::string& text, const std::string& what, const RowPlan& plan = {});

/// The whole of a small file (summary.json, linkage.json). Throws
/// RunFilesError naming the path when it cannot be read.
std::string read_text_file(const std::filesystem::path& path);
/// The same parsed as JSON; RunFilesError naming the path when it is not.
nlohmann::json read_json_file(const std::filesystem::path& path);
/// text (read from path) parsed as JSON; RunFilesError naming path when it is not.
nlohmann::json parse_json_text(const std::string& text, const std::filesystem::path& path);

/// The record of the files a run wrote, as summary.json's "run" entry holds
/// it (validation::run_record_json: {"id", "files": {name: {rows, bytes,
/// fnv1a64}}}), for checking that a file is the one the run wrote.
struct FileRecord {
  /// the run entry's "files" object, or null for a summary from before the record
  const nlohmann::json* files = nullptr;
  std::filesystem::path summary;  ///< the summary.json holding it, for messages
  std::string run_id;
  std::string rerun;  ///< the command that remakes the run ("fivebar validate")
  /// Throws RunFilesError when `name` has an entry whose size or digest
  /// differs from (bytes, digest): the directory mixes runs' files.
  void check(const std::string& name, const std::filesystem::path& path, std::uint64_t bytes, const std::string& digest) const;
};

/// Reads the CSV at path in one streamed pass (folds over every row, rows
/// kept by plan) and checks it against the record. Throws RunFilesError.
Table read_csv_file(const std::filesystem::path& path, const RowPlan& plan, const FileRecord& record);

/// Rows kept per file by read_run, at most about this many (plus as many
/// again in the start-of-run zoom): the figures draw 1500 points a series.
inline constexpr std::size_t kReportRows = 6000;

struct RunFiles {
  std::filesystem::path dir;
  nlohmann::json summary;
  Table dae;
  Table ode;
};

/// Reads dir/summary.json, dir/dae.csv and dir/ode.csv, each CSV in one
/// streamed pass: folds over every row, kept rows thinned to about
/// kReportRows (memory stays flat whatever the run's length). Throws
/// RunFilesError when dir is not a directory, holds no summary.json, a file
/// is unreadable or malformed, or a CSV is not the one the summary's run
/// record describes (size and digest: files of different runs mixed). (Entries the page needs are looked up
/// with json::at later; write_report turns a missing one into a
/// RunFilesError naming summary.json.)
RunFiles read_run(const std::filesystem::path& dir);

/// The span of the report's start-of-run zoom [s]: 4 x the DAE settling
/// time when the motion settles within the first fifth of the run, else 0.
double start_zoom(const nlohmann::json& summary);

}  // namespace fivebar::report
