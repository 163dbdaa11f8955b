#pragma once
/// `fivebar sweep`: run a sweep file into a directory, extract one sample
/// as a scenario, merge shard directories (docs/sweeps.md).

#include <cstddef>
#include <string>
#include <vector>

namespace fivebar::app {

struct SweepArgs {
  std::string file;       ///< the sweep file
  std::string out;        ///< output directory; empty: runs/<sweep name>/
  unsigned jobs = 0;      ///< worker threads; 0: one per core
  std::string shard;      ///< "K/N", empty: the whole sweep
  bool resume = false;
  bool force = false;
};

/// Returns the exit code: 0 complete, 1 a sample's simulation verdict
/// failed, 3 interrupted or a write failed. Throws SweepError /
/// OutputDirError for bad input (exit 2 in main).
int run_sweep(const SweepArgs& args);

/// Writes sample `index` of the sweep as a standalone scenario file to out
/// (stdout when empty or "-").
int run_sweep_extract(const std::string& file, std::size_t index, const std::string& out);

/// Combines shard directories into out.
int run_sweep_merge(const std::vector<std::string>& dirs, const std::string& out, bool force);

}  // namespace fivebar::app
