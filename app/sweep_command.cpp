#include "app/sweep_command.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <functional>
#include <iostream>
#include <limits>
#include <optional>
#include <sstream>

#include <unistd.h>

#include "app/exit_codes.hpp"
#include "app/stop_signals.hpp"
#include "report/sweep_report.hpp"
#include "validation/run_directory.hpp"
#include "validation/sweep.hpp"
#include "validation/sweep_run.hpp"
#ifdef FIVEBAR_HAVE_MPI
#include "validation/sweep_mpi.hpp"
#endif

namespace fivebar::app {
namespace {

namespace fs = std::filesystem;
using validation::Outcome;

/// "K/N" with 1 <= K <= N.
std::pair<std::size_t, std::size_t> parse_shard(const std::string& text) {
  const std::size_t slash = text.find('/');
  std::size_t k = 0, n = 0;
  try {
    if (slash == std::string::npos) throw std::invalid_argument("no '/'");
    std::size_t used = 0;
    k = std::stoul(text.substr(0, slash), &used);
    if (used != slash) throw std::invalid_argument("K");
    n = std::stoul(text.substr(slash + 1), &used);
    if (used != text.size() - slash - 1) throw std::invalid_argument("N");
  } catch (const std::exception&) {
    throw std::invalid_argument("--shard '" + text + "': expected K/N, two whole numbers (e.g. 2/8)");
  }
  if (n < 1 || k < 1 || k > n) throw std::invalid_argument("--shard " + text + ": K must be from 1 to N");
  return {k, n};
}

std::string duration(double s) {
  if (!std::isfinite(s)) return "?";
  char buf[32];
  if (s < 60) std::snprintf(buf, sizeof buf, "%.0fs", s);
  else if (s < 3600) std::snprintf(buf, sizeof buf, "%.0fm%02.0fs", std::floor(s / 60), std::fmod(s, 60));
  else std::snprintf(buf, sizeof buf, "%.0fh%02.0fm", std::floor(s / 3600), std::floor(std::fmod(s, 3600) / 60));
  return buf;
}

void print_groups(const nlohmann::json& summary) {
  for (const nlohmann::json& g : summary.at("groups")) {
    std::string key;
    for (const auto& [name, value] : g.at("key").items()) key += (key.empty() ? "" : ", ") + name + " = " + value.dump();
    if (key.empty()) key = "all samples";
    std::cout << "  " << key << ": ";
    if (g.at("converged_fraction").is_null()) {
      std::cout << "no sample judged (" << g.at("counts").at("infeasible_start") << " infeasible starts)\n";
      continue;
    }
    char buf[160];
    std::snprintf(buf, sizeof buf, "converged %.4g +- %.2g (95 %% Wilson [%.4g, %.4g]) of %zu", g.at("converged_fraction").get<double>(),
                  g.at("standard_error").get<double>(), g.at("wilson_95")[0].get<double>(), g.at("wilson_95")[1].get<double>(),
                  g.at("n").get<std::size_t>());
    std::cout << buf;
    std::string rest;
    for (const auto& [name, count] : g.at("counts").items()) {
      if (name != "converged" && count.get<std::size_t>() > 0) rest += ", " + name + " " + count.dump();
    }
    std::cout << rest << "\n";
  }
}

}  // namespace

namespace {

/// How many processes an MPI launcher started this one among, read before
/// MPI_Init: Open MPI's OMPI_COMM_WORLD_SIZE, else PMI_SIZE (MPICH's
/// Hydra, Slurm's PMI); 1 when started alone.
int launched_world_size() {
  for (const char* name : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"}) {
    if (const char* v = std::getenv(name); v != nullptr && *v != '\0') {
      char* end = nullptr;
      const long n = std::strtol(v, &end, 10);
      if (end != nullptr && *end == '\0' && n >= 1 && n <= 1 << 20) return static_cast<int>(n);
    }
  }
  return 1;
}

validation::SweepRunOptions run_options(const SweepArgs& args) {
  validation::SweepRunOptions o;
  o.jobs = args.jobs;
  if (!args.shard.empty()) std::tie(o.shard, o.shards) = parse_shard(args.shard);
  o.resume = args.resume;
  o.force = args.force;
  o.interrupt = &g_interrupted;
  return o;
}

fs::path out_dir(const SweepArgs& args, const validation::SweepSpec& spec) {
  return args.out.empty() ? fs::path("runs") / spec.name : fs::path(args.out);
}

/// Runs the sweep into out with o (its engine), writes the report and
/// prints the summary; the exit code.
int run_and_report(const validation::SweepSpec& spec, validation::SweepRunOptions o, const fs::path& out, bool distributed) {
  const bool tty = ::isatty(STDERR_FILENO) != 0;
  if (tty) {
    o.progress = [&](const validation::SweepProgress& p) {
      const double rate = p.elapsed_s > 0 ? static_cast<double>(p.done - p.resumed) / p.elapsed_s : 0.0;
      const double eta = rate > 0 ? static_cast<double>(p.total - p.done) / rate : std::numeric_limits<double>::infinity();
      std::ostringstream line;
      line << "\r" << spec.name << ": " << p.done << "/" << p.total << " samples, " << std::fixed;
      line.precision(1);
      line << rate << "/s, ETA " << duration(eta);
      for (const auto& [outcome, n] : p.counts) line << ", " << validation::to_string(outcome) << " " << n;
      std::cerr << line.str() << "\x1b[K" << std::flush;
    };
  }
  const validation::SweepRunResult r = validation::run_sweep(spec, out, o);
  if (tty) std::cerr << "\n";
  std::cout << spec.name << ": " << r.progress.done << " of " << r.progress.total << " samples";
  if (o.shards > 1) std::cout << " (shard " << o.shard << "/" << o.shards << " of " << spec.samples() << ")";
  if (r.progress.resumed > 0) std::cout << ", " << r.progress.resumed << " of them from the earlier run";
  report::write_sweep_report(out);
  std::cout << " in " << out.string() << "/ (samples.csv, summary.json, report.html)\n";
  print_groups(r.summary);
  if (!r.complete) {
    std::cerr << "fivebar: sweep interrupted" << (distributed ? " (a signal, or a rank that stopped: see the launcher's message)" : "")
              << ": " << r.progress.done << " of " << r.progress.total
              << " samples on disk, summary.json marked incomplete; the same command with --resume continues\n";
    return kExitAborted;
  }
  if (r.summary.at("simulation_verdict") == "fail") {
    std::cout << "simulation verdict: FAIL (" << r.summary.at("overall").at("counts").at("verification_failed")
              << " samples cannot be trusted: verification_failed rows in samples.csv)\n";
    return kExitVerificationFailed;
  }
  return kExitOk;
}

#ifdef FIVEBAR_HAVE_MPI
/// Every rank refuses the sweep before it starts. A launcher ends the job at
/// the first rank that exits non-zero and may kill rank 0 before it has
/// printed why (seen once in CI: the message lost). So rank 0 prints the
/// error itself (root_error, as main() would print it), and every rank then
/// passes one more collective before any of them returns. Returns the exit
/// code: main()'s for that error on rank 0, bad input on the others.
int refuse_on_every_rank(const validation::mpi::Session& session, const std::exception_ptr& root_error) {
  int code = kExitBadInput;
  if (session.rank() == 0) {
    try {
      std::rethrow_exception(root_error);
    } catch (const std::invalid_argument& e) {  // ScenarioError, SweepError
      std::cerr << "fivebar: " << e.what() << std::endl;
    } catch (const std::exception& e) {
      std::cerr << "fivebar: internal error: " << e.what() << std::endl;
      code = kExitAborted;
    }
  }
  session.all(true);
  return code;
}

/// Under an MPI launcher: every rank reads the sweep file; rank 0 runs the
/// directory and deals the samples (validation/sweep_mpi.hpp); every rank
/// computes them with --jobs threads (default 1).
int run_sweep_mpi(const SweepArgs& args) {
  namespace mpi = validation::mpi;
  const mpi::Session session;
  std::optional<validation::SweepSpec> spec;
  std::exception_ptr error;
  try {
    spec = validation::parse_sweep_file(args.file);
  } catch (...) {
    error = std::current_exception();
  }
  // rank 0 reports a bad file; another rank only what rank 0 did not see
  const bool root_read = session.broadcast(error ? "failed" : "read") == "read";
  if (!session.all(error == nullptr)) {
    if (session.rank() == 0 && !error) {
      error = std::make_exception_ptr(
          validation::SweepError(args.file + ": another rank could not read the sweep file (see its message)"));
    }
    if (session.rank() != 0 && error && root_read) {
      try {
        std::rethrow_exception(error);
      } catch (const std::exception& e) {
        std::cerr << "fivebar (rank " << session.rank() << "): " << e.what() << std::endl;
      }
    }
    return refuse_on_every_rank(session, error);
  }
  const std::string root_fingerprint = session.broadcast(spec->fingerprint);
  if (!session.all(root_fingerprint == spec->fingerprint)) {
    return refuse_on_every_rank(session, std::make_exception_ptr(validation::SweepError(
                                             args.file + ": the ranks read different sweeps (their fingerprints differ): is the file "
                                                         "the same on every node?")));
  }
  const unsigned jobs = args.jobs > 0 ? args.jobs : 1;
  const StopSignals signals;
  if (session.rank() != 0) {
    mpi::serve(session, *spec, jobs, &g_interrupted);
    return kExitOk;
  }
  mpi::Dealer dealer(session, jobs);
  validation::SweepRunOptions o = run_options(args);
  o.engine = std::ref(dealer);
  o.engine_description = {{"kind", "mpi"}, {"ranks", session.size()}, {"jobs_per_rank", jobs}};
  o.flush_rows = 1;  // sync after every chunk: a rank that dies takes at most its chunk
  constexpr std::chrono::seconds patience{10};
  int code = kExitOk;
  try {
    code = run_and_report(*spec, o, out_dir(args, *spec), true);
  } catch (...) {
    if (!dealer.release(patience)) session.abort(kExitBadInput);
    throw;
  }
  if (!dealer.release(patience)) {
    std::cerr << "fivebar: some ranks did not answer within " << patience.count() << " s; ending the job\n";
    session.abort(code == kExitOk ? kExitAborted : code);
  }
  return code;
}
#endif

}  // namespace

int run_sweep(const SweepArgs& args) {
  if (const int world = launched_world_size(); world > 1) {
#ifdef FIVEBAR_HAVE_MPI
    return run_sweep_mpi(args);
#else
    throw std::invalid_argument("sweep: started by an MPI launcher as one of " + std::to_string(world) +
                                " processes, but this fivebar is built without FIVEBAR_MPI; build it with -DFIVEBAR_MPI=ON "
                                "(docs/sweeps.md) or run it alone (--jobs N)");
#endif
  }
  const validation::SweepSpec spec = validation::parse_sweep_file(args.file);
  const StopSignals signals;
  return run_and_report(spec, run_options(args), out_dir(args, spec), false);
}

int run_sweep_extract(const std::string& file, std::size_t index, const std::string& out) {
  const validation::SweepSpec spec = validation::parse_sweep_file(file);
  const validation::SampleBuilder builder(spec);
  const std::string text = builder.yaml(validation::sample_axes(spec, index));
  if (out.empty() || out == "-") {
    std::cout << text;
  } else {
    validation::write_file_atomically(out, text);
    std::cout << "sample " << index << " of " << spec.name << " written to " << out << "\n";
  }
  return kExitOk;
}

int run_sweep_merge(const std::vector<std::string>& dirs, const std::string& out, bool force) {
  std::vector<fs::path> paths(dirs.begin(), dirs.end());
  const nlohmann::json summary = validation::merge_sweeps(paths, out, force);
  report::write_sweep_report(out);
  std::cout << "merged " << dirs.size() << " directories into " << out << "/: " << summary.at("samples_done") << " of "
            << summary.at("samples_total") << " samples" << (summary.at("complete").get<bool>() ? "" : " (incomplete)") << "\n";
  print_groups(summary);
  return summary.at("complete").get<bool>() ? kExitOk : kExitAborted;
}

}  // namespace fivebar::app
