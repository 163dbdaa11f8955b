#pragma once
/// Running a sweep into a directory (docs/sweeps.md): samples on threads,
/// one shard of them, appended to samples.csv in index order as they
/// finish, resumable, and summarised; shards merged into one directory.
///
/// The directory holds sweep.json (what sweep this is: its description,
/// fingerprint and shard), samples.csv, summary.json and the report.html
/// the command line writes from them (report/sweep_report.hpp), and
/// nothing else (.lock, the advisory lock that keeps a second run out).

#include <atomic>
#include <chrono>
#include <cstddef>
#include <filesystem>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "validation/sweep.hpp"

namespace fivebar::validation {

struct SweepProgress {
  std::size_t done = 0;      ///< samples of this shard on disk (resumed ones included)
  std::size_t total = 0;     ///< samples of this shard
  std::size_t resumed = 0;   ///< found on disk at the start
  double elapsed_s = 0.0;    ///< since this run started
  std::map<Outcome, std::size_t> counts;
};

/// Where the samples of a run go: rows delivered from any thread in any
/// order, written to samples.csv in the order of the run's todo list.
class SampleSink {
 public:
  virtual ~SampleSink() = default;
  /// Any thread: the sample at position p of the todo list, as its
  /// samples.csv row (samples_csv_row) and outcome.
  virtual void deliver(std::size_t p, std::string row, Outcome outcome) = 0;
  /// run_sweep's thread only: waits up to `wait` for a delivery, writes the
  /// rows that are next in order (synced per the flush policy) and reports
  /// progress.
  virtual void pump(std::chrono::milliseconds wait) = 0;
  /// true once the run is asked to stop (SweepRunOptions::interrupt)
  virtual bool stop_requested() const = 0;
};

/// Computes the samples todo[p] (sweep indices, ascending), delivering each
/// to the sink and pumping it on the calling thread. Returns when every one
/// is delivered, or early once stop_requested(). Throws what stops the
/// sweep (a sample's unexpected failure). The default engine runs threads
/// (SweepRunOptions::jobs); the MPI engine (sweep_mpi.hpp) deals chunks of
/// them to other processes.
using SampleEngine = std::function<void(const SweepSpec& spec, const std::vector<std::size_t>& todo, SampleSink& sink)>;

struct SweepRunOptions {
  /// worker threads; 0: one per core
  unsigned jobs = 0;
  /// run the samples i with i % shards == shard - 1 (shard in 1..shards)
  std::size_t shard = 1, shards = 1;
  /// continue a run of the same sweep and shard in the directory
  bool resume = false;
  /// replace a sweep in the directory
  bool force = false;
  /// once true, no new sample starts; those running finish and are written
  const std::atomic<bool>* interrupt = nullptr;
  /// called on the calling thread after samples are written
  std::function<void(const SweepProgress&)> progress;
  /// rows buffered before samples.csv is written and synced (at least once
  /// a second while samples finish)
  std::size_t flush_rows = 64;
  /// computes the samples; empty: `jobs` threads in this process
  SampleEngine engine;
  /// what summary.json's "engine" says ran them (by default
  /// {"kind": "threads", "jobs": N})
  nlohmann::json engine_description;
};

struct SweepRunResult {
  SweepProgress progress;
  bool complete = false;  ///< every sample of the shard is on disk
  nlohmann::json summary;
};

/// One sample, start to record: its scenario built and run. A start that
/// cannot be assembled, is singular or that a plant refuses is an
/// infeasible_start record; other failures throw (they stop the sweep).
SampleRecord run_sweep_sample(const SweepSpec& spec, const SampleBuilder& builder, std::size_t index);

/// Runs the samples indices[k] on `jobs` threads (each with its own
/// SampleBuilder); done(k, record) is called on those threads. No sample
/// starts once stop() is true. The calling thread calls idle() until every
/// thread has ended (idle must block briefly). Rethrows the first exception
/// of a sample or of idle() after every thread has ended.
void run_samples_on_threads(const SweepSpec& spec, const std::vector<std::size_t>& indices, unsigned jobs,
                            const std::function<bool()>& stop, const std::function<void(std::size_t, SampleRecord)>& done,
                            const std::function<void()>& idle);

/// Runs the shard of the sweep into dir. Throws SweepError / OutputDirError
/// before anything runs (a directory holding something else, another sweep
/// without --force, a different sweep or shard on --resume), WriteError
/// when a file cannot be written (the samples already synced stay).
SweepRunResult run_sweep(const SweepSpec& spec, const std::filesystem::path& dir, const SweepRunOptions& options);

/// A sweep directory's JSON file (sweep.json, summary.json), read within
/// 16 MiB. Throws SweepError naming the file.
nlohmann::json read_sweep_json(const std::filesystem::path& p);

/// The summary of a directory's samples.csv under its sweep.json
/// description (what summary.json holds).
nlohmann::json summarize_sweep(const std::filesystem::path& dir);

/// Combines the shard directories of one sweep into out (samples in index
/// order, one summary). Throws SweepError when they are not shards of one
/// sweep (fingerprints differ, a shard twice, a sample in two of them).
nlohmann::json merge_sweeps(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out, bool force);

}  // namespace fivebar::validation
