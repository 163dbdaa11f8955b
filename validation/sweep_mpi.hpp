#pragma once
/// The distributed sweep engine (docs/sweeps.md, "MPI"), built with
/// FIVEBAR_MPI: `mpirun -n P fivebar sweep FILE --out DIR`. Rank 0 owns the
/// directory and the files and deals chunks of samples to ranks 1..P-1 as
/// they ask for work, and to its own threads; the ranks compute and send
/// back their samples' rows, which rank 0 writes in index order, so
/// samples.csv is the one threads write.
///
/// Only this file's implementation includes mpi.h; everything else sees the
/// engine as a SampleEngine (sweep_run.hpp).

#include <atomic>
#include <chrono>
#include <string>
#include <vector>

#include "validation/sweep.hpp"
#include "validation/sweep_run.hpp"

namespace fivebar::validation::mpi {

/// MPI for the life of the object: MPI_Init_thread (funneled: only the
/// main thread calls MPI) and MPI_Finalize. One per process.
class Session {
 public:
  Session();
  ~Session();
  Session(const Session&) = delete;
  Session& operator=(const Session&) = delete;

  int rank() const { return rank_; }
  int size() const { return size_; }
  /// Collective: true on every rank when `ok` is true on every rank.
  bool all(bool ok) const;
  /// Collective: rank 0's text on every rank.
  std::string broadcast(const std::string& text) const;
  /// Ends every rank of the job with this exit code (MPI_Abort).
  [[noreturn]] void abort(int code) const;

 private:
  int rank_ = 0, size_ = 1;
};

/// Rank 0's engine: hands out chunks of the todo list (guided: about a
/// quarter of what is left per computing thread, 1 to 32 samples) to the
/// ranks that ask and to rank 0's own `local_jobs` threads, delivers their
/// rows to the sink, and pumps it while it waits. Returns when every sample
/// is delivered, or soon after the sink is asked to stop (rank 0's threads
/// finish the sample they run); stops dealing when a rank reports a
/// failure (then throws it, naming the rank) or that it was interrupted
/// (then returns with the run incomplete).
class Dealer {
 public:
  Dealer(const Session& session, unsigned local_jobs);
  void operator()(const SweepSpec& spec, const std::vector<std::size_t>& todo, SampleSink& sink);
  /// Answers every rank not yet told with "stop", discarding what they
  /// still send; false when some did not answer within `patience` (a rank
  /// that died: then abort the job).
  bool release(std::chrono::milliseconds patience);

 private:
  bool live() const;  // some rank 1..P-1 not yet told to stop

  const Session& session_;
  unsigned local_jobs_;
  std::vector<char> stopped_;  // per rank: told to stop (rank 0's entry unused)
};

/// Ranks 1..P-1: ask rank 0 for chunks and compute them on `jobs` threads
/// until it says stop. A sample's failure is sent to rank 0 (which stops
/// the sweep), not thrown. Once *interrupt is set no new sample starts, and
/// rank 0 is told.
void serve(const Session& session, const SweepSpec& spec, unsigned jobs, const std::atomic<bool>* interrupt);

}  // namespace fivebar::validation::mpi
