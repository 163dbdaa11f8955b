#include "report/run_files.hpp"

#include <charconv>
#include <cmath>
#include <fstream>
#include <sstream>

namespace fivebar::report {
namespace {

std::string slurp(const std::filesystem::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw RunFilesError(path.string() + ": cannot be read");
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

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

Table parse_csv(const std::string& text, const std::string& what) {
  Table t;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || line.empty()) throw RunFilesError(what + ": empty file, no header line");
  for (std::string_view n : split(line)) t.names.emplace_back(n);
  t.columns.resize(t.names.size());
  for (int number = 2; std::getline(in, line); ++number) {
    if (line.empty()) continue;
    const std::vector<std::string_view> cells = split(line);
    if (cells.size() != t.names.size()) {
      throw RunFilesError(what + ":" + std::to_string(number) + ": " + std::to_string(cells.size()) + " cells, the header has " +
                          std::to_string(t.names.size()));
    }
    for (std::size_t c = 0; c < cells.size(); ++c) {
      double v = 0.0;
      const char* end = cells[c].data() + cells[c].size();
      const auto [ptr, ec] = std::from_chars(cells[c].data(), end, v);
      if (ec != std::errc() || ptr != end || !std::isfinite(v)) {
        throw RunFilesError(what + ":" + std::to_string(number) + ": column " + t.names[c] + ": '" + std::string(cells[c]) +
                            "' is not a finite number");
      }
      t.columns[c].push_back(v);
    }
  }
  return t;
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
  try {
    r.summary = nlohmann::json::parse(slurp(summary));
  } catch (const nlohmann::json::parse_error& e) {
    throw RunFilesError(summary.string() + ": not valid JSON: " + e.what());
  }
  for (const char* key : {"scenario", "metrics", "solver", "verdict"}) {
    if (!r.summary.contains(key)) throw RunFilesError(summary.string() + ": no '" + key + "' entry; not a fivebar summary");
  }
  r.dae = parse_csv(slurp(dir / "dae.csv"), (dir / "dae.csv").string());
  r.ode = parse_csv(slurp(dir / "ode.csv"), (dir / "ode.csv").string());
  return r;
}

}  // namespace fivebar::report
