#include "report/run_files.hpp"

#include <algorithm>
#include <charconv>
#include <cstdint>
#include <cstdio>
#include <cmath>
#include <fstream>
#include <sstream>

#include "validation/metrics.hpp"
#include "validation/run_directory.hpp"


namespace fivebar::report {
namespace {

std::vector<std::string_view> split(std::string_view line) {
  std::vector<std::string_view> cells;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = line.find(',', start);
    cells.push_back(line.substr(start, comma == std::string_view::npos ? std::string_view::npos : comma - start));
    if (comma == std::string_view::npos) return cells;
    start = comma + 1;
  }
}

}  // namespace

bool Table::has(const std::string& name) const {
  for (const std::string& n : names) {
    if (n == name) return true;
  }
  return false;
}

const std::vector<double>& Table::operator[](const std::string& name) const {
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (names[i] == name) return columns[i];
  }
  throw RunFilesError("no column '" + name + "'");
}

namespace {

/// Parses one CSV stream line by line into a Table, keeping rows by plan.
class CsvReader {
 public:
  CsvReader(std::string what, const RowPlan& plan) : what_(std::move(what)), plan_(plan) {}

  void line(const std::string& text) {
    ++number_;
    if (number_ == 1) {
      if (text.empty()) throw RunFilesError(what_ + ": empty file, no header line");
      for (std::string_view n : split(text)) t_.names.emplace_back(n);
      t_.columns.resize(t_.names.size());
      values_.resize(t_.names.size());
      auto at = [&](const char* name) {
        for (std::size_t i = 0; i < t_.names.size(); ++i) {
          if (t_.names[i] == name) return static_cast<long>(i);
        }
        return -1L;
      };
      for (const char* n : {"t", "q1", "q2", "q3", "q4", "dq1", "dq2", "u1", "u2", "energy", "work"}) index_.push_back(at(n));
      if (plan_.energy_reference > 0.0 && index_[9] >= 0 && index_[10] >= 0) {
        t_.names.emplace_back(kEnergyIntervalColumn);
        t_.columns.emplace_back();
        interval_ = true;
      }
      return;
    }
    if (text.empty()) return;
    const std::vector<std::string_view> cells = split(text);
    if (cells.size() != values_.size()) {
      throw RunFilesError(what_ + ":" + std::to_string(number_) + ": " + std::to_string(cells.size()) + " cells, the header has " +
                          std::to_string(values_.size()));
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      const char* end = cells[c].data() + cells[c].size();
      const auto [ptr, ec] = std::from_chars(cells[c].data(), end, values_[c]);
      if (ec != std::errc() || ptr != end || !std::isfinite(values_[c])) {
        throw RunFilesError(what_ + ":" + std::to_string(number_) + ": column " + t_.names[c] + ": '" + std::string(cells[c]) +
                            "' is not a finite number");
      }
    }
    fold();
    const std::size_t k = row_++;
    const double t = index_[0] >= 0 ? values_[static_cast<std::size_t>(index_[0])] : 0.0;
    const bool dense = t <= plan_.dense_until && k % std::max<std::size_t>(1, plan_.dense_stride) == 0;
    if (k % std::max<std::size_t>(1, plan_.stride) == 0 || dense) {
      keep();
      last_kept_ = true;
    } else {
      last_ = values_;
      last_kept_ = false;
    }
  }

  Table finish() {
    if (number_ == 0) throw RunFilesError(what_ + ": empty file, no header line");
    if (!last_kept_ && !last_.empty()) {
      values_ = last_;
      keep();
    }
    t_.folds.rows = static_cast<long>(row_);
    return std::move(t_);
  }

 private:
  double v(std::size_t i) const { return values_[static_cast<std::size_t>(index_[i])]; }
  void fold() {
    RowFolds& f = t_.folds;
    if (index_[7] >= 0 && index_[8] >= 0) f.peak_torque = std::max({f.peak_torque, std::abs(v(7)), std::abs(v(8))});
    if (index_[5] >= 0 && index_[6] >= 0) f.peak_velocity = std::max(f.peak_velocity, std::hypot(v(5), v(6)));
    if (index_[1] >= 0 && index_[2] >= 0 && index_[3] >= 0 && index_[4] >= 0) {
      f.min_margin = std::min(f.min_margin, std::abs(std::sin(v(1) + v(3) - v(2) - v(4))));
    }
    if (interval_) {
      if (row_ == 0) {
        e0_ = v(9);
      } else {
        bucket_ = std::max(bucket_, validation::energy_interval_residual(plan_.energy_reference, e0_, e_, w_, v(9), v(10)));
      }
      e_ = v(9), w_ = v(10);
    }
  }
  void keep() {
    for (std::size_t c = 0; c < values_.size(); ++c) t_.columns[c].push_back(values_[c]);
    if (interval_) {
      t_.columns.back().push_back(bucket_);
      bucket_ = 0.0;
    }
  }

  std::string what_;
  RowPlan plan_;
  Table t_;
  std::vector<double> values_, last_;
  std::vector<long> index_;
  long number_ = 0;
  std::size_t row_ = 0;
  bool last_kept_ = true;
  // the energy-interval column: on, the first energy, the last row's energy and work, the envelope since the last kept row
  bool interval_ = false;
  double e0_ = 0.0, e_ = 0.0, w_ = 0.0, bucket_ = 0.0;
};

}  // namespace

std::string read_text_file(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RunFilesError(path.string() + ": cannot be read");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

nlohmann::json parse_json_text(const std::string& text, const std::filesystem::path& path) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::parse_error& e) {
    throw RunFilesError(path.string() + ": not valid JSON: " + e.what());
  }
}

nlohmann::json read_json_file(const std::filesystem::path& path) { return parse_json_text(read_text_file(path), path); }

void FileRecord::check(const std::string& name, const std::filesystem::path& path, std::uint64_t bytes, const std::string& digest) const {
  if (!files || !files->contains(name)) return;
  const nlohmann::json& f = files->at(name);
  if (f.value("bytes", std::uint64_t{0}) != bytes || f.value("fnv1a64", std::string()) != digest) {
    throw RunFilesError(path.string() + " is not the file of the run in " + summary.string() + " (run " + run_id +
                        "): its size or digest differs from the record, so the directory mixes files of different runs; run `" +
                        rerun + "` again");
  }
}

Table read_csv_file(const std::filesystem::path& path, const RowPlan& plan, const FileRecord& record) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RunFilesError(path.string() + ": cannot be read");
  CsvReader reader(path.string(), plan);
  std::uint64_t bytes = 0;
  validation::Fnv1a64 hash;
  std::string line;
  while (std::getline(in, line)) {
    const bool newline = !in.eof();
    hash.add(line);
    if (newline) hash.add("\n");
    bytes += line.size() + (newline ? 1 : 0);
    reader.line(line);
  }
  record.check(path.filename().string(), path, bytes, hash.hex());
  return reader.finish();
}

Table parse_csv(const std::string& text, const std::string& what, const RowPlan& plan) {
  CsvReader reader(what, plan);
  std::istringstream in(text);
  std::string line;
  while (std::getline(in, line)) reader.line(line);
  return reader.finish();
}

RunFiles read_run(const std::filesystem::path& dir) {
  if (!std::filesystem::is_directory(dir)) throw RunFilesError(dir.string() + ": no such directory");
  const std::filesystem::path summary = dir / "summary.json";
  if (!std::filesystem::exists(summary)) {
    throw RunFilesError(dir.string() + " holds no run (no summary.json); `fivebar validate --out " + dir.string() +
                        "` makes one");
  }
  RunFiles r;
  r.dir = dir;
  r.summary = read_json_file(summary);
  for (const char* key : {"scenario", "metrics", "solver", "verdict"}) {
    if (!r.summary.contains(key)) throw RunFilesError(summary.string() + ": no '" + key + "' entry; not a fivebar summary");
  }
  // Every file must be the one this summary's run wrote: its size and
  // digest are recorded there. A summary from before the record is read as it is.
  FileRecord record{nullptr, summary, "?", "fivebar validate"};
  if (r.summary.contains("run") && r.summary["run"].is_object() && r.summary["run"].contains("files")) {
    record.files = &r.summary["run"]["files"];
    record.run_id = r.summary["run"].value("id", std::string("?"));
  }
  const nlohmann::json* files = record.files;
  // one plan for both files, so that their kept rows share output times
  RowPlan plan;
  try {
    long rows = 0;
    if (files) {
      for (const auto& [name, f] : files->items()) rows = std::max(rows, f.value("rows", 0L));
    }
    plan.stride = static_cast<std::size_t>(std::max(1L, (rows + static_cast<long>(kReportRows) - 1) / static_cast<long>(kReportRows)));
    plan.dense_until = start_zoom(r.summary);
    plan.energy_reference = r.summary.at("metrics").value("energy_reference", 0.0);
    const double dt = r.summary.at("scenario").at("simulation").value("output_dt", 0.0);
    if (plan.dense_until > 0.0 && dt > 0.0) {
      plan.dense_stride = static_cast<std::size_t>(std::max(1.0, std::ceil(plan.dense_until / dt / static_cast<double>(kReportRows))));
    }
  } catch (const nlohmann::json::exception& e) {
    throw RunFilesError(summary.string() + ": " + e.what());
  }
  // a run record names the files the run wrote: `fivebar simulate` writes
  // one plant's, and the other stays an empty table
  for (const auto& [name, table] : {std::pair{"dae.csv", &r.dae}, std::pair{"ode.csv", &r.ode}}) {
    if (!files || files->contains(name)) *table = read_csv_file(dir / name, plan, record);
  }
  if (r.dae.names.empty() && r.ode.names.empty()) throw RunFilesError(summary.string() + ": its run record lists no plant's file");
  return r;
}

double start_zoom(const nlohmann::json& summary) {
  const nlohmann::json& settle = summary.at("metrics").at("settling_time_dae");
  const double t_end = summary.at("scenario").at("simulation").at("t_end").get<double>();
  return settle.is_number() && settle.get<double>() < 0.2 * t_end ? std::min(t_end, 4.0 * settle.get<double>()) : 0.0;
}

}  // namespace fivebar::report
