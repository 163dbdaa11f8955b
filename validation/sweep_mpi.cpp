#include "validation/sweep_mpi.hpp"

#include <algorithm>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <mutex>
#include <thread>

#include <mpi.h>  // the C API only (CMake: MPI_CXX_SKIP_MPICXX)

// Open MPI's handles (MPI_COMM_WORLD, MPI_BYTE, ...) are macros holding C
// casts; they expand in this file, which is the only one to include mpi.h.
#pragma GCC diagnostic ignored "-Wold-style-cast"

namespace fivebar::validation::mpi {
namespace {

// Messages. To rank 0 (kToRoot): a kind byte ('R' rows, 'E' a failure,
// 'I' interrupted), the failure's text (u32 length, bytes), then rows, each
// its position in the todo list (u64), its outcome (u32) and its
// samples.csv row (u32 length, bytes). From rank 0 (kChunk): (position,
// sweep index) pairs as u64; none means stop.
constexpr int kToRoot = 1, kChunk = 2;

struct Row {
  std::uint64_t position;
  std::uint32_t outcome;
  std::string text;
};

template <class T>
void put(std::string* out, T v) {
  char bytes[sizeof v];
  std::memcpy(bytes, &v, sizeof v);
  out->append(bytes, sizeof v);
}

void put_text(std::string* out, const std::string& text) {
  put(out, static_cast<std::uint32_t>(text.size()));
  out->append(text);
}

/// Reads what put/put_text wrote; throws SweepError past the end.
class Reader {
 public:
  explicit Reader(const std::string& s) : s_(s) {}
  template <class T>
  T get() {
    need(sizeof(T));
    T v;
    std::memcpy(&v, s_.data() + at_, sizeof v);
    at_ += sizeof v;
    return v;
  }
  std::string text() {
    const std::size_t n = get<std::uint32_t>();
    need(n);
    std::string t = s_.substr(at_, n);
    at_ += n;
    return t;
  }
  bool done() const { return at_ == s_.size(); }

 private:
  void need(std::size_t n) const {
    if (s_.size() - at_ < n) throw SweepError("MPI sweep: a message cut short (ranks of different fivebar builds?)");
  }
  const std::string& s_;
  std::size_t at_ = 0;
};

std::string encode(char kind, const std::string& failure, const std::vector<Row>& rows) {
  std::string m(1, kind);
  put_text(&m, failure);
  for (const Row& r : rows) {
    put(&m, r.position);
    put(&m, r.outcome);
    put_text(&m, r.text);
  }
  return m;
}

void send(const std::string& m, int to, int tag) {
  MPI_Send(m.data(), static_cast<int>(m.size()), MPI_BYTE, to, tag, MPI_COMM_WORLD);
}

/// The message that MPI_Probe / MPI_Iprobe found.
std::string receive(const MPI_Status& st) {
  int n = 0;
  MPI_Get_count(&st, MPI_BYTE, &n);
  std::string m(static_cast<std::size_t>(n), '\0');
  MPI_Recv(m.data(), n, MPI_BYTE, st.MPI_SOURCE, st.MPI_TAG, MPI_COMM_WORLD, MPI_STATUS_IGNORE);
  return m;
}

/// A message to rank 0 waiting, if any (non-blocking).
bool probe_root(MPI_Status* st) {
  int flag = 0;
  MPI_Iprobe(MPI_ANY_SOURCE, kToRoot, MPI_COMM_WORLD, &flag, st);
  return flag != 0;
}

}  // namespace

Session::Session() {
  int provided = 0;
  MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided);
  MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
  MPI_Comm_size(MPI_COMM_WORLD, &size_);
}

Session::~Session() { MPI_Finalize(); }

bool Session::all(bool ok) const {
  int mine = ok ? 1 : 0, every = 0;
  MPI_Allreduce(&mine, &every, 1, MPI_INT, MPI_LAND, MPI_COMM_WORLD);
  return every != 0;
}

std::string Session::broadcast(const std::string& text) const {
  std::uint64_t n = text.size();
  MPI_Bcast(&n, 1, MPI_UINT64_T, 0, MPI_COMM_WORLD);
  std::string t = rank_ == 0 ? text : std::string(static_cast<std::size_t>(n), '\0');
  MPI_Bcast(t.data(), static_cast<int>(n), MPI_CHAR, 0, MPI_COMM_WORLD);
  return t;
}

void Session::abort(int code) const {
  MPI_Abort(MPI_COMM_WORLD, code);
  std::_Exit(code);  // not reached: MPI_Abort ends the process
}

Dealer::Dealer(const Session& session, unsigned local_jobs)
    : session_(session), local_jobs_(local_jobs), stopped_(static_cast<std::size_t>(session.size()), 0) {}

bool Dealer::live() const { return std::count(stopped_.begin() + 1, stopped_.end(), 0) > 0; }

void Dealer::operator()(const SweepSpec& spec, const std::vector<std::size_t>& todo, SampleSink& sink) {
  const std::size_t computing = static_cast<std::size_t>(session_.size() - 1) + local_jobs_;
  std::mutex mutex;  // next, dealing, failure: shared with rank 0's own threads
  std::size_t next = 0;
  bool dealing = true;
  std::string failure;
  // the next chunk, guided: about a quarter of what is left per computing
  // thread, 1 to 32 samples; empty once dealing stopped or all are dealt
  auto take = [&] {
    const std::lock_guard<std::mutex> g(mutex);
    if (!dealing || next >= todo.size()) return std::pair<std::size_t, std::size_t>{next, next};
    const std::size_t n = std::clamp<std::size_t>((todo.size() - next) / (4 * computing), 1, 32);
    const std::size_t begin = next;
    next = std::min(todo.size(), next + n);
    return std::pair<std::size_t, std::size_t>{begin, next};
  };
  auto stop_dealing = [&](const std::string& why) {
    const std::lock_guard<std::mutex> g(mutex);
    dealing = false;
    if (failure.empty()) failure = why;
  };
  // rank 0 computes too, on its own threads, from the same chunks
  std::vector<std::thread> local;
  std::atomic<unsigned> local_running{local_jobs_};
  for (unsigned k = 0; k < local_jobs_; ++k) {
    local.emplace_back([&] {
      try {
        const SampleBuilder builder(spec);
        while (!sink.stop_requested()) {
          const auto [begin, end] = take();
          if (begin == end) break;
          for (std::size_t p = begin; p < end && !sink.stop_requested(); ++p) {
            SampleRecord r = run_sweep_sample(spec, builder, todo[p]);
            sink.deliver(p, samples_csv_row(r), r.outcome);
          }
        }
      } catch (const std::exception& e) {
        stop_dealing(std::string("rank 0: ") + e.what());
      } catch (...) {
        stop_dealing("rank 0: an unknown error");
      }
      --local_running;
    });
  }
  auto join = [&] {
    for (std::thread& t : local) t.join();
    local.clear();
  };
  try {
    while (live()) {
      if (sink.stop_requested()) break;  // release() lets the ranks go
      MPI_Status st;
      if (!probe_root(&st)) {
        sink.pump(std::chrono::milliseconds(1));
        continue;
      }
      const int from = st.MPI_SOURCE;
      const std::string m = receive(st);
      Reader in(m);
      const char kind = in.get<char>();
      const std::string why = in.text();
      while (!in.done()) {
        const auto p = in.get<std::uint64_t>();
        const auto outcome = in.get<std::uint32_t>();
        std::string row = in.text();
        if (p >= todo.size() || outcome > static_cast<std::uint32_t>(Outcome::infeasible_start)) {
          throw SweepError("MPI sweep: rank " + std::to_string(from) + " sent a sample that was not dealt to it");
        }
        sink.deliver(static_cast<std::size_t>(p), std::move(row), static_cast<Outcome>(outcome));
      }
      if (kind == 'E') stop_dealing("rank " + std::to_string(from) + ": " + why);
      if (kind == 'I') stop_dealing("");
      std::string chunk;
      const auto [begin, end] = take();
      for (std::size_t p = begin; p < end; ++p) {
        put(&chunk, static_cast<std::uint64_t>(p));
        put(&chunk, static_cast<std::uint64_t>(todo[p]));
      }
      if (begin == end) stopped_[static_cast<std::size_t>(from)] = 1;
      send(chunk, from, kChunk);
      sink.pump(std::chrono::milliseconds(0));
    }
    // rank 0's own threads finish their chunks, their rows written as they come
    while (local_running > 0) sink.pump(std::chrono::milliseconds(50));
  } catch (...) {
    stop_dealing("");
    join();
    throw;
  }
  join();
  if (!failure.empty()) throw SweepError(failure);
}

bool Dealer::release(std::chrono::milliseconds patience) {
  const auto deadline = std::chrono::steady_clock::now() + patience;
  while (live()) {
    MPI_Status st;
    if (probe_root(&st)) {
      (void)receive(st);
      send(std::string(), st.MPI_SOURCE, kChunk);
      stopped_[static_cast<std::size_t>(st.MPI_SOURCE)] = 1;
      continue;
    }
    if (std::chrono::steady_clock::now() > deadline) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return true;
}

void serve(const Session&, const SweepSpec& spec, unsigned jobs, const std::atomic<bool>* interrupt) {
  auto stopping = [interrupt] { return interrupt != nullptr && interrupt->load(); };
  std::string report = encode('R', "", {});
  while (true) {
    send(report, 0, kToRoot);
    MPI_Status st;
    MPI_Probe(0, kChunk, MPI_COMM_WORLD, &st);
    const std::string m = receive(st);
    if (m.empty()) return;
    Reader in(m);
    std::vector<std::size_t> positions, indices;
    while (!in.done()) {
      positions.push_back(static_cast<std::size_t>(in.get<std::uint64_t>()));
      indices.push_back(static_cast<std::size_t>(in.get<std::uint64_t>()));
    }
    std::mutex mutex;
    std::vector<Row> rows;
    char kind = 'R';
    std::string why;
    try {
      run_samples_on_threads(
          spec, indices, jobs, stopping,
          [&](std::size_t k, SampleRecord r) {
            Row row{positions[k], static_cast<std::uint32_t>(r.outcome), samples_csv_row(r)};
            const std::lock_guard<std::mutex> g(mutex);
            rows.push_back(std::move(row));
          },
          [] { std::this_thread::sleep_for(std::chrono::milliseconds(2)); });
    } catch (const std::exception& e) {
      kind = 'E';
      why = e.what();
    } catch (...) {
      kind = 'E';
      why = "an unknown error";
    }
    if (kind == 'R' && stopping()) kind = 'I';
    report = encode(kind, why, rows);
  }
}

}  // namespace fivebar::validation::mpi
