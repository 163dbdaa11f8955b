#pragma once
/// A finished run read back from its directory: summary.json, dae.csv and
/// ode.csv as `fivebar validate` wrote them (docs/validation.md). The
/// report is made from these files alone, so `fivebar report DIR` and
/// `fivebar validate` produce the same page.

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

/// One CSV file, column by column.
struct Table {
  std::vector<std::string> names;
  /// columns[i] holds the values of names[i], one per row
  std::vector<std::vector<double>> columns;

  std::size_t rows() const { return columns.empty() ? 0 : columns.front().size(); }
  bool has(const std::string& name) const;
  /// The column called name; throws RunFilesError when there is none.
  const std::vector<double>& operator[](const std::string& name) const;
};

/// Parses CSV text with a header line of column names and numeric cells.
/// `what` names the source in error messages ("DIR/dae.csv").
Table parse_csv(const std::string& text, const std::string& what);

struct RunFiles {
  std::filesystem::path dir;
  nlohmann::json summary;
  Table dae;
  Table ode;
};

/// Reads dir/summary.json, dir/dae.csv and dir/ode.csv. Throws
/// RunFilesError when dir is not a directory, holds no summary.json, or a
/// file is unreadable or malformed. (Entries the page needs are looked up
/// with json::at later; write_report turns a missing one into a
/// RunFilesError naming summary.json.)
RunFiles read_run(const std::filesystem::path& dir);

}  // namespace fivebar::report
