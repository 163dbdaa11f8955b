#pragma once
/// The files of a run: summary.json, dae.csv, ode.csv (docs/validation.md),
/// written into a RunDirectory so that they appear together or not at all.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "validation/run_directory.hpp"
#include "validation/runner.hpp"

namespace fivebar::validation {

/// summary.json: scenario echo, metrics, verdict, failed checks, solver
/// statistics under solver.dae and solver.ode, completeness.
nlohmann::json make_summary(const Result& r);

/// The CSV text of one plant's rows (dae: with lambda, phi, dphi).
std::string make_csv(const PlantRun& run, const std::vector<std::string>& state_names);

/// The CSV header line of a plant ("dae" has lambda, phi, dphi), with '\n'.
std::string csv_header(const std::string& plant, const std::vector<std::string>& state_names);
/// Appends one row as a CSV line (shortest round-trip numbers) to out.
void append_csv_row(std::string* out, const Row& r, bool dae, std::size_t state_count);

/// What summary.json says of the files beside it: the run id, and for each
/// CSV its rows, bytes and FNV-1a digest (`fivebar report` checks them).
struct RunRecord {
  std::string run_id;
  struct File {
    std::string name;
    long rows = 0;
    std::uint64_t bytes = 0;
    std::string fnv1a64;
  };
  std::vector<File> files;
};
/// The "run" entry of summary.json.
nlohmann::json run_record_json(const RunRecord& record);

/// Writes summary.json, dae.csv and ode.csv from a finished Result (rows
/// kept) as one RunDirectory. Refuses a directory that already holds a run
/// unless force (OutputExistsError), and any other unusable one
/// (OutputDirError); WriteError when writing fails.
void write_outputs(const Result& r, const std::filesystem::path& dir, bool force);

}  // namespace fivebar::validation
