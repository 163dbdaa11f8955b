#include "validation/sweep_run.hpp"

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstring>
#include <exception>
#include <fstream>
#include <mutex>
#include <optional>
#include <set>
#include <thread>

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include "model/errors.hpp"
#include "validation/input_file.hpp"
#include "validation/run_directory.hpp"

namespace fivebar::validation {
namespace fs = std::filesystem;
namespace {

constexpr const char* kSweepFiles[] = {"sweep.json", "samples.csv", "summary.json", "report.html", ".lock"};

[[noreturn]] void write_failed(const fs::path& p, const std::string& what) {
  throw WriteError(p.string() + ": " + what + ": " + std::strerror(errno));
}

/// The advisory lock of a sweep directory, held for the run's life.
class DirLock {
 public:
  explicit DirLock(const fs::path& dir) {
    const fs::path p = dir / ".lock";
    fd_ = ::open(p.c_str(), O_RDWR | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd_ < 0) throw OutputDirError(p.string() + ": cannot create the sweep's lock file: " + std::strerror(errno));
    if (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      ::close(fd_);
      throw OutputDirError(dir.string() + ": in use by another sweep run (its lock is held)");
    }
  }
  ~DirLock() { ::close(fd_); }
  DirLock(const DirLock&) = delete;
  DirLock& operator=(const DirLock&) = delete;

 private:
  int fd_ = -1;
};

/// samples.csv, appended to and synced in chunks.
class AppendFile {
 public:
  explicit AppendFile(fs::path p) : path_(std::move(p)) {
    fd_ = ::open(path_.c_str(), O_WRONLY | O_APPEND | O_CREAT | O_CLOEXEC | O_NOFOLLOW, 0644);
    if (fd_ < 0) write_failed(path_, "cannot open for appending");
  }
  ~AppendFile() {
    if (fd_ >= 0) ::close(fd_);
  }
  AppendFile(const AppendFile&) = delete;
  AppendFile& operator=(const AppendFile&) = delete;

  void add(const std::string& text) { buffer_ += text; }
  /// Writes what is buffered and syncs it to disk.
  void sync() {
    std::size_t off = 0;
    while (off < buffer_.size()) {
      const ssize_t n = ::write(fd_, buffer_.data() + off, buffer_.size() - off);
      if (n < 0) {
        if (errno == EINTR) continue;
        write_failed(path_, "cannot write");
      }
      off += static_cast<std::size_t>(n);
    }
    buffer_.clear();
    if (::fdatasync(fd_) != 0) write_failed(path_, "cannot sync");
  }

 private:
  fs::path path_;
  int fd_ = -1;
  std::string buffer_;
};

}  // namespace

nlohmann::json read_sweep_json(const fs::path& p) {
  try {
    return nlohmann::json::parse(read_bounded_file(p.string(), std::size_t{1} << 24, "sweep description"));
  } catch (const InputFileError& e) {
    throw SweepError(e.what());
  } catch (const nlohmann::json::exception& e) {
    throw SweepError(p.string() + ": not a sweep description (" + e.what() + ")");
  }
}

namespace {

nlohmann::json sweep_json(const SweepSpec& spec, std::size_t shard, std::size_t shards) {
  return {{"fivebar_sweep", 1},
          {"fingerprint", spec.fingerprint},
          {"sweep", spec.describe()},
          {"shard", {{"k", shard}, {"n", shards}}},
          {"header", samples_csv_header(spec)}};
}

/// What write_file_atomically leaves of sweep.json, summary.json or
/// report.html when killed between writing and renaming.
bool stale_temporary(const std::string& name) {
  for (const char* file : {"sweep.json.tmp-", "summary.json.tmp-", "report.html.tmp-"}) {
    if (name.rfind(file, 0) == 0) return true;
  }
  return false;
}

void remove_stale_temporaries(const fs::path& dir) {
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    if (stale_temporary(e.path().filename().string())) fs::remove(e.path(), ec);
  }
}

/// What the directory holds: nothing, a sweep (sweep.json), or other files.
enum class DirState { empty, sweep, other };

DirState inspect(const fs::path& dir) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(dir, ec);
  if (ec || !fs::exists(st)) return DirState::empty;
  if (fs::is_symlink(st)) throw OutputDirError(dir.string() + ": is a symbolic link; give a real directory for the sweep");
  if (!fs::is_directory(st)) throw OutputDirError(dir.string() + ": exists and is not a directory");
  bool any = false, ours = true;
  for (const fs::directory_entry& e : fs::directory_iterator(dir)) {
    const std::string name = e.path().filename().string();
    if (name == ".lock") continue;
    any = true;
    ours = ours && (std::find(std::begin(kSweepFiles), std::end(kSweepFiles), name) != std::end(kSweepFiles) || stale_temporary(name));
  }
  if (!any) return DirState::empty;
  if (ours && fs::exists(dir / "sweep.json")) return DirState::sweep;
  return DirState::other;
}

/// The indices found in samples.csv; the file is cut after its last whole
/// row (a row half-written when the run was killed).
std::vector<char> finished_rows(const fs::path& csv, const std::string& header, std::size_t total, std::map<Outcome, std::size_t>* counts,
                                std::size_t* found) {
  std::vector<char> done(total, 0);
  *found = 0;
  std::ifstream in(csv, std::ios::binary);
  if (!in) return done;
  const std::size_t outcome_col = csv_column(split_csv_row(header), "outcome");
  std::uintmax_t whole = 0;  // bytes up to the end of the last complete row
  std::string line;
  bool first = true;
  while (std::getline(in, line)) {
    if (in.eof()) break;  // no newline after it: half-written
    if (first) {
      if (line + "\n" != header) throw SweepError(csv.string() + ": its header is not this sweep's; start again with --force");
      first = false;
    } else {
      const std::vector<std::string> cells = split_csv_row(line);
      std::size_t i = 0;
      try {
        i = static_cast<std::size_t>(std::stoull(cells.at(0)));
        if (i >= total) throw std::out_of_range("index");
        (*counts)[parse_outcome(cells.at(outcome_col))]++;
      } catch (const std::exception&) {
        throw SweepError(csv.string() + ": a row that is not this sweep's ('" + cells.at(0) + "'); start again with --force");
      }
      if (!done[i]) ++*found;
      done[i] = 1;
    }
    whole += line.size() + 1;
  }
  std::error_code ec;
  if (fs::file_size(csv, ec) > whole && ::truncate(csv.c_str(), static_cast<off_t>(whole)) != 0) {
    write_failed(csv, "cannot cut the half-written last row");
  }
  return done;
}


/// The in-order writer of samples.csv: rows arrive from any thread in any
/// order and leave in the order of the todo list.
class OrderedWriter final : public SampleSink {
 public:
  OrderedWriter(AppendFile& out, SweepProgress& progress, const SweepRunOptions& options)
      : out_(out), progress_(progress), options_(options), t0_(std::chrono::steady_clock::now()), last_sync_(t0_) {}

  void deliver(std::size_t p, std::string row, Outcome outcome) override {
    const std::lock_guard<std::mutex> g(mutex_);
    ready_.emplace(p, Ready{std::move(row), outcome});
    cv_.notify_one();
  }

  void pump(std::chrono::milliseconds wait) override {
    bool wrote = false;
    {
      std::unique_lock<std::mutex> lk(mutex_);
      if (wait.count() > 0) cv_.wait_for(lk, wait, [&] { return ready_.count(written_) > 0; });
      while (true) {
        auto it = ready_.find(written_);
        if (it == ready_.end()) break;
        Ready r = std::move(it->second);
        ready_.erase(it);
        ++written_;
        lk.unlock();
        out_.add(r.row);
        ++buffered_;
        progress_.counts[r.outcome]++;
        ++progress_.done;
        wrote = true;
        lk.lock();
      }
    }
    const auto now = std::chrono::steady_clock::now();
    if (buffered_ > 0 && (buffered_ >= options_.flush_rows || now - last_sync_ > std::chrono::seconds(1))) sync();
    if (wrote && options_.progress) {
      progress_.elapsed_s = std::chrono::duration<double>(now - t0_).count();
      options_.progress(progress_);
    }
  }

  bool stop_requested() const override { return options_.interrupt != nullptr && options_.interrupt->load(); }

  /// Writes and syncs what is next in order; what is left after a gap (a
  /// sample that never came: the run was stopped) is dropped.
  void finish() {
    pump(std::chrono::milliseconds(0));
    if (buffered_ > 0) sync();
  }

  double elapsed_s() const { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0_).count(); }

 private:
  struct Ready {
    std::string row;
    Outcome outcome;
  };
  void sync() {
    out_.sync();
    buffered_ = 0;
    last_sync_ = std::chrono::steady_clock::now();
  }

  AppendFile& out_;
  SweepProgress& progress_;
  const SweepRunOptions& options_;
  std::chrono::steady_clock::time_point t0_, last_sync_;
  std::mutex mutex_;
  std::condition_variable cv_;
  std::map<std::size_t, Ready> ready_;
  std::size_t written_ = 0, buffered_ = 0;
};

/// A sample of a sweep over a linkage scenario: the general plants of the
/// sweep's `plants`.
template <typename Infeasible, typename Elapsed>
SampleRecord run_linkage_sample(const SweepSpec& spec, const SampleBuilder& builder, const SampleAxes& axes, Infeasible infeasible,
                                Elapsed elapsed) {
  LinkageScenario s;
  try {
    s = builder.linkage(axes);
  } catch (const InfeasibleStartError&) {
    return infeasible();
  }
  const model::PlanarLinkage& m = *s.mechanism.mechanism;
  auto d = m.make_data();
  // the reduced ODE cannot start below its threshold: a start the
  // mechanism file's own run would refuse
  if (m.singularity_measure(s.mechanism.configuration, *d) < s.mechanism.singularity_threshold) return infeasible();
  s.options.plants = spec.plants;
  const MechanismRunResult r = run_mechanism(s.mechanism, s.options, [](const std::string&, const Row&) {});
  return make_record(axes, r, elapsed());
}

}  // namespace

SampleRecord run_sweep_sample(const SweepSpec& spec, const SampleBuilder& builder, std::size_t index) {
  const auto t0 = std::chrono::steady_clock::now();
  const SampleAxes axes = sample_axes(spec, index);
  auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
  auto infeasible = [&] {
    SampleRecord r;
    r.axes = axes;
    r.outcome = Outcome::infeasible_start;
    r.wall_s = elapsed();
    return r;
  };
  if (spec.linkage) return run_linkage_sample(spec, builder, axes, infeasible, elapsed);
  // a value the scenario refuses (past the checks of parse_sweep_text: a
  // normal draw beyond 6 std) propagates and stops the sweep, naming the sample
  Scenario s;
  try {
    s = builder.scenario(axes);
  } catch (const InfeasibleStartError&) {
    return infeasible();
  }
  try {
    preflight(s);
  } catch (const std::invalid_argument&) {  // ScenarioError: a plant cannot start
    return infeasible();
  } catch (const model::AssemblyError&) {
    return infeasible();
  } catch (const model::SingularityError&) {
    return infeasible();
  }
  RunOptions o;
  o.plants = spec.plants;
  o.replay = false;
  o.keep_rows = false;
  const Result r = run_scenario(s, o);
  return make_record(axes, r, spec.plants, elapsed());
}

void run_samples_on_threads(const SweepSpec& spec, const std::vector<std::size_t>& indices, unsigned jobs,
                            const std::function<bool()>& stop, const std::function<void(std::size_t, SampleRecord)>& done,
                            const std::function<void()>& idle) {
  std::atomic<std::size_t> next{0};
  std::atomic<bool> abort{false};
  std::atomic<unsigned> running{jobs};
  std::mutex mutex;
  std::exception_ptr failure;
  auto fail = [&] {
    const std::lock_guard<std::mutex> g(mutex);
    if (!failure) failure = std::current_exception();
    abort = true;
  };
  auto work = [&] {
    try {
      const SampleBuilder builder(spec);
      while (!abort && !stop()) {
        const std::size_t k = next.fetch_add(1);
        if (k >= indices.size()) break;
        done(k, run_sweep_sample(spec, builder, indices[k]));
      }
    } catch (...) {
      fail();
    }
    --running;
  };
  std::vector<std::thread> threads;
  for (unsigned k = 0; k < jobs; ++k) threads.emplace_back(work);
  try {
    while (running > 0) idle();
  } catch (...) {
    fail();
  }
  for (std::thread& t : threads) t.join();
  if (failure) std::rethrow_exception(failure);
}

SweepRunResult run_sweep(const SweepSpec& spec, const fs::path& dir, const SweepRunOptions& options) {
  if (options.shards < 1 || options.shard < 1 || options.shard > options.shards) {
    throw SweepError("--shard " + std::to_string(options.shard) + "/" + std::to_string(options.shards) + ": K must be from 1 to N");
  }
  const DirState state = inspect(dir);
  if (state == DirState::other) {
    throw OutputDirError(dir.string() + ": holds files that are not a sweep's; give an empty or new directory");
  }
  if (state == DirState::sweep && !options.resume && !options.force) {
    throw OutputExistsError(dir.string() + ": already holds a sweep (use --resume to continue it, or --force to start again)");
  }
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw OutputDirError(dir.string() + ": cannot create the directory: " + ec.message());
  const DirLock lock(dir);
  remove_stale_temporaries(dir);
  const nlohmann::json description = sweep_json(spec, options.shard, options.shards);
  const std::string header = samples_csv_header(spec);
  const fs::path csv = dir / "samples.csv";

  std::vector<std::size_t> todo;
  for (std::size_t i = options.shard - 1; i < spec.samples(); i += options.shards) todo.push_back(i);
  SweepProgress progress;
  progress.total = todo.size();
  if (state == DirState::sweep && options.resume && !options.force) {
    const nlohmann::json there = read_sweep_json(dir / "sweep.json");
    if (there.value("fingerprint", "") != spec.fingerprint) {
      throw SweepError(dir.string() + ": holds a different sweep (fingerprint " + there.value("fingerprint", "?") + ", this one " +
                       spec.fingerprint + "); --resume continues only the same sweep");
    }
    if (there["shard"] != description["shard"]) {
      throw SweepError(dir.string() + ": holds shard " + there["shard"]["k"].dump() + "/" + there["shard"]["n"].dump() +
                       " of this sweep, not " + std::to_string(options.shard) + "/" + std::to_string(options.shards));
    }
    std::size_t found = 0;
    const std::vector<char> done = finished_rows(csv, header, spec.samples(), &progress.counts, &found);
    todo.erase(std::remove_if(todo.begin(), todo.end(), [&](std::size_t i) { return done[i] != 0; }), todo.end());
    progress.resumed = progress.done = found;
  } else {
    for (const char* name : {"samples.csv", "summary.json", "report.html", "sweep.json"}) fs::remove(dir / name, ec);
    write_file_atomically(dir / "sweep.json", description.dump(2) + "\n");
  }
  AppendFile out(csv);
  if (progress.done == 0 && fs::file_size(csv, ec) == 0) {
    out.add(header);
    out.sync();
  }

  // the engine delivers the samples by their position in `todo`; the
  // writer writes them in that order, so samples.csv is in index order for
  // any engine and job count
  const unsigned jobs = options.jobs > 0 ? options.jobs : std::max(1u, std::thread::hardware_concurrency());
  OrderedWriter writer(out, progress, options);
  const SampleEngine threads = [jobs](const SweepSpec& sp, const std::vector<std::size_t>& indices, SampleSink& sink) {
    run_samples_on_threads(
        sp, indices, jobs, [&] { return sink.stop_requested(); },
        [&](std::size_t k, SampleRecord r) { sink.deliver(k, samples_csv_row(r), r.outcome); },
        [&] { sink.pump(std::chrono::milliseconds(200)); });
  };
  try {
    (options.engine ? options.engine : threads)(spec, todo, writer);
  } catch (...) {
    try {
      writer.finish();  // keep what came before the failure
    } catch (...) {
    }
    throw;
  }
  writer.finish();

  SweepRunResult result;
  progress.elapsed_s = writer.elapsed_s();
  result.progress = progress;
  result.complete = progress.done == progress.total;
  result.summary = summarize_sweep(dir);
  if (options.engine) {
    result.summary["engine"] = options.engine_description;
  } else {
    result.summary["engine"] = {{"kind", "threads"}, {"jobs", jobs}};
  }
  result.summary["wall_time_s"] = progress.elapsed_s;
  write_file_atomically(dir / "summary.json", result.summary.dump(2) + "\n");
  return result;
}

nlohmann::json summarize_sweep(const fs::path& dir) {
  const nlohmann::json description = read_sweep_json(dir / "sweep.json");
  const nlohmann::json& sweep = description.at("sweep");
  const std::string header = description.at("header").get<std::string>();
  const std::vector<std::string> columns = split_csv_row(header);
  const std::size_t outcome_col = csv_column(columns, "outcome"), settle_col = csv_column(columns, "settling_time");
  std::vector<std::size_t> group_cols;
  for (const nlohmann::json& g : sweep.at("group_by")) {
    group_cols.push_back(static_cast<std::size_t>(std::find(columns.begin(), columns.end(), g.get<std::string>()) - columns.begin()));
  }
  // keyed by the group values as numbers: groups in numeric order
  std::map<std::vector<double>, GroupStats> groups;
  GroupStats all;
  std::map<std::vector<double>, std::pair<double, double>> settling;  // sum, max over converged
  std::ifstream in(dir / "samples.csv");
  std::string line;
  std::getline(in, line);  // header
  std::size_t rows = 0;
  while (std::getline(in, line)) {
    const std::vector<std::string> cells = split_csv_row(line);
    if (cells.size() != columns.size()) throw SweepError((dir / "samples.csv").string() + ": a row with " + std::to_string(cells.size()) + " cells, not " + std::to_string(columns.size()));
    std::vector<double> key;
    for (const std::size_t c : group_cols) key.push_back(std::stod(cells[c]));
    GroupStats& g = groups[key];
    if (g.key.empty()) {
      for (std::size_t k = 0; k < group_cols.size(); ++k) g.key[columns[group_cols[k]]] = key[k];
    }
    const Outcome o = parse_outcome(cells[outcome_col]);
    g.counts[o]++;
    all.counts[o]++;
    if (o == Outcome::converged && !cells[settle_col].empty()) {
      auto& [sum, mx] = settling[key];
      const double t = std::stod(cells[settle_col]);
      sum += t;
      mx = std::max(mx, t);
    }
    ++rows;
  }
  nlohmann::json groups_json = nlohmann::json::array();
  for (auto& [key, g] : groups) {
    finish_stats(&g);
    nlohmann::json j = g.to_json();
    if (const auto it = settling.find(key); it != settling.end() && g.counts[Outcome::converged] > 0) {
      j["settling_time_mean"] = it->second.first / static_cast<double>(g.counts[Outcome::converged]);
      j["settling_time_max"] = it->second.second;
    }
    groups_json.push_back(j);
  }
  finish_stats(&all);
  const std::size_t shard = description.at("shard").at("k"), shards = description.at("shard").at("n");
  const std::size_t total = sweep.at("samples");
  const std::size_t shard_total = total / shards + (shard - 1 < total % shards ? 1 : 0);
  const bool failed = all.counts[Outcome::verification_failed] > 0;
  return {{"sweep", sweep},
          {"fingerprint", description.at("fingerprint")},
          {"shard", description.at("shard")},
          {"samples_done", rows},
          {"samples_total", shard_total},
          {"complete", rows == shard_total},
          // can every sample's run be trusted (the base scenario's simulation checks)
          {"simulation_verdict", rows == 0 ? "not_checked" : failed ? "fail" : "pass"},
          {"overall", all.to_json()},
          {"groups", groups_json}};
}

nlohmann::json merge_sweeps(const std::vector<fs::path>& dirs, const fs::path& out, bool force) {
  if (dirs.empty()) throw SweepError("sweep merge: give the shard directories to merge");
  std::vector<nlohmann::json> parts;
  for (const fs::path& d : dirs) {
    if (!fs::exists(d / "sweep.json")) throw SweepError(d.string() + ": holds no sweep (no sweep.json)");
    parts.push_back(read_sweep_json(d / "sweep.json"));
  }
  std::set<std::size_t> shards_seen;
  for (std::size_t k = 0; k < parts.size(); ++k) {
    if (parts[k].at("fingerprint") != parts[0].at("fingerprint")) {
      throw SweepError(dirs[k].string() + ": a different sweep (fingerprint " + parts[k].at("fingerprint").get<std::string>() + ", " +
                       dirs[0].string() + " has " + parts[0].at("fingerprint").get<std::string>() + ")");
    }
    if (parts[k].at("shard").at("n") != parts[0].at("shard").at("n") || !shards_seen.insert(parts[k].at("shard").at("k").get<std::size_t>()).second) {
      throw SweepError(dirs[k].string() + ": shard " + parts[k].at("shard").at("k").dump() + "/" + parts[k].at("shard").at("n").dump() +
                       " is given twice or is not a shard of the same split");
    }
  }
  const DirState state = inspect(out);
  if (state == DirState::other) throw OutputDirError(out.string() + ": holds files that are not a sweep's; give an empty or new directory");
  if (state == DirState::sweep && !force) throw OutputExistsError(out.string() + ": already holds a sweep (use --force to replace it)");
  std::error_code ec;
  fs::create_directories(out, ec);
  if (ec) throw OutputDirError(out.string() + ": cannot create the directory: " + ec.message());
  const DirLock lock(out);
  remove_stale_temporaries(out);
  for (const char* name : {"samples.csv", "summary.json", "report.html", "sweep.json"}) fs::remove(out / name, ec);
  nlohmann::json merged = parts[0];
  merged["shard"] = {{"k", 1}, {"n", 1}};
  merged["merged_from"] = nlohmann::json::array();
  for (const fs::path& d : dirs) merged["merged_from"].push_back(d.string());
  const std::string header = merged.at("header");

  // k-way merge of the index-ordered shards
  struct Source {
    std::ifstream in;
    std::string line;
    std::size_t index = 0;
    bool live = false;
  };
  std::vector<Source> sources(dirs.size());
  auto advance = [&](Source& s, const fs::path& d) {
    s.live = static_cast<bool>(std::getline(s.in, s.line));
    if (!s.live) return;
    try {
      s.index = static_cast<std::size_t>(std::stoull(split_csv_row(s.line).at(0)));
    } catch (const std::exception&) {
      throw SweepError((d / "samples.csv").string() + ": a row without an index");
    }
    s.line += '\n';
  };
  for (std::size_t k = 0; k < dirs.size(); ++k) {
    sources[k].in.open(dirs[k] / "samples.csv");
    std::string first;
    std::getline(sources[k].in, first);
    if (first + "\n" != header) throw SweepError((dirs[k] / "samples.csv").string() + ": its header is not the sweep's");
    advance(sources[k], dirs[k]);
  }
  {
    AppendFile csv(out / "samples.csv");
    csv.add(header);
    std::optional<std::size_t> last;
    std::size_t buffered = 0;
    while (true) {
      std::size_t best = sources.size();
      for (std::size_t k = 0; k < sources.size(); ++k) {
        if (sources[k].live && (best == sources.size() || sources[k].index < sources[best].index)) best = k;
      }
      if (best == sources.size()) break;
      if (last && *last >= sources[best].index) throw SweepError("sweep merge: sample " + std::to_string(sources[best].index) + " is in two directories or out of order");
      last = sources[best].index;
      csv.add(sources[best].line);
      if (++buffered >= 4096) csv.sync(), buffered = 0;
      advance(sources[best], dirs[best]);
    }
    csv.sync();
  }
  write_file_atomically(out / "sweep.json", merged.dump(2) + "\n");
  nlohmann::json summary = summarize_sweep(out);
  summary["merged_from"] = merged["merged_from"];
  write_file_atomically(out / "summary.json", summary.dump(2) + "\n");
  return summary;
}

}  // namespace fivebar::validation
