#include "app/sweep_command.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <limits>
#include <sstream>

#include <unistd.h>

#include "app/exit_codes.hpp"
#include "app/stop_signals.hpp"
#include "report/sweep_report.hpp"
#include "validation/run_directory.hpp"
#include "validation/sweep.hpp"
#include "validation/sweep_run.hpp"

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

int run_sweep(const SweepArgs& args) {
  const validation::SweepSpec spec = validation::parse_sweep_file(args.file);
  validation::SweepRunOptions o;
  o.jobs = args.jobs;
  if (!args.shard.empty()) std::tie(o.shard, o.shards) = parse_shard(args.shard);
  o.resume = args.resume;
  o.force = args.force;
  const fs::path out = args.out.empty() ? fs::path("runs") / spec.name : fs::path(args.out);
  const StopSignals signals;
  o.interrupt = &g_interrupted;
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
    std::cerr << "fivebar: sweep interrupted: " << r.progress.done << " of " << r.progress.total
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
