#pragma once
/// The files of a run: summary.json, dae.csv, ode.csv (docs/validation.md).
/// Each is written to "<name>.tmp" and renamed, so no reader sees half a file.

#include <filesystem>
#include <string>

#include <nlohmann/json.hpp>

#include "validation/runner.hpp"

namespace fivebar::validation {

/// Thrown when the output directory exists and holds files, without force.
class OutputExistsError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// summary.json: scenario echo, metrics, verdict, failed checks, solver
/// statistics under solver.dae and solver.ode, completeness.
nlohmann::json make_summary(const Result& r);

/// The CSV text of one plant's rows (dae: with lambda, phi, dphi).
std::string make_csv(const PlantRun& run, const std::vector<std::string>& state_names);

/// Writes summary.json, dae.csv and ode.csv into dir (created if needed).
/// Refuses a directory that already holds any of them unless force.
void write_outputs(const Result& r, const std::filesystem::path& dir, bool force);

/// Writes text to path through a temporary file and a rename.
void write_file_atomically(const std::filesystem::path& path, const std::string& text);

}  // namespace fivebar::validation
