#pragma once
/// What every YAML input of fivebar is read through (scenarios, mechanism
/// files): one document of bounded size, typed values with their location,
/// mappings with known keys ("did you mean"), and messages
/// "<file>:<line>:<column>: <key path>: <what>" (docs/scenarios.md).

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <numbers>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "model/types.hpp"
#include "validation/scenario.hpp"

namespace fivebar::validation {

inline constexpr double kDegToRad = std::numbers::pi / 180.0;

/// Edit distance, for "did you mean".
std::size_t edit_distance(const std::string& a, const std::string& b);

/// Why a string cannot be used (empty when it can): not UTF-8, or a NUL.
std::string text_problem(std::string_view text);

/// Where a second YAML document starts, if the text has one.
std::optional<YAML::Mark> second_document(const std::string& text);

/// The one YAML document of text (throws ScenarioError with the location:
/// not YAML, or a second document; `what` names the kind of file, "a
/// scenario file").
YAML::Node load_single_document(const std::string& text, const std::string& source, const std::string& what);

/// Reads one YAML input (a scenario, a mechanism file), remembering the
/// source for messages: every failure is a ScenarioError
/// "<source>:<line>:<column>: <key path>: <what>".
class Reader {
 public:
  /// prefix: the key path of the node this reader's paths start from
  /// ("robot" for a mechanism inside a scenario), empty for the top level.
  explicit Reader(std::string source, std::string prefix = "") : source_(std::move(source)), prefix_(std::move(prefix)) {}

  [[noreturn]] void fail(const YAML::Node& at, const std::string& path, const std::string& what) const {
    throw ScenarioError(message(at, path, what));
  }

  [[noreturn]] void fail_start(const YAML::Node& at, const std::string& path, const std::string& what) const {
    throw InfeasibleStartError(message(at, path, what));
  }

  /// A mapping whose keys must all be in `allowed`. A key of `elsewhere`
  /// (a real key in another place: kp of a PD controller under
  /// output_feedback) is refused with its explanation instead of a
  /// "did you mean" that would point at a wrong neighbour.
  void require_map(const YAML::Node& n, const std::string& path, const std::set<std::string>& allowed,
                   const std::map<std::string, std::string>& elsewhere = {}) const {
    if (!n.IsMap()) fail(n, path, "expected a mapping of keys");
    std::map<std::string, YAML::Mark> seen;
    for (const auto& kv : n) {
      if (!kv.first.IsScalar()) fail(kv.first, path, "keys must be plain names");
      const std::string key = kv.first.Scalar();
      // yaml-cpp keeps both entries of a repeated key and lookups find the
      // first: a second `t_end` would be silently ignored
      if (const auto [at, fresh] = seen.emplace(key, kv.first.Mark()); !fresh) {
        fail(kv.first, join_path(path, key),
             "duplicate key (first given at line " + std::to_string(at->second.line + 1) + "); give each key once");
      }
      if (allowed.count(key)) continue;
      if (const auto it = elsewhere.find(key); it != elsewhere.end()) fail(kv.first, join_path(path, key), "unknown key '" + key + "': " + it->second);
      std::string best;
      std::size_t best_d = std::numeric_limits<std::size_t>::max();
      for (const std::string& a : allowed) {
        const std::size_t d = edit_distance(key, a);
        if (d < best_d) best_d = d, best = a;
      }
      std::string msg = "unknown key '" + key + "'";
      if (best_d <= std::max<std::size_t>(2, key.size() / 3)) msg += " (did you mean '" + best + "'?)";
      else msg += " (expected one of: " + join(allowed) + ")";
      fail(kv.first, join_path(path, key), msg);
    }
  }

  double number(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail(n, path, "expected a number");
    double v = 0.0;
    try {
      v = n.as<double>();
    } catch (const YAML::Exception&) {
      fail(n, path, "expected a number, got '" + n.Scalar() + "'");
    }
    if (!std::isfinite(v)) fail(n, path, "must be a finite number, got '" + n.Scalar() + "'");
    return v;
  }

  /// A whole number in [1, max]: a count (max_steps), range-checked before
  /// it becomes an integer.
  long count(const YAML::Node& n, const std::string& path, double max) const {
    const double v = number(n, path);
    if (!(v >= 1.0 && v <= max) || v != std::floor(v)) {
      std::ostringstream os;
      os << "must be a whole number from 1 to " << max << ", got " << n.Scalar();
      fail(n, path, os.str());
    }
    return static_cast<long>(v);
  }

  double positive(const YAML::Node& n, const std::string& path) const {
    const double v = number(n, path);
    if (v <= 0.0) fail(n, path, "must be > 0, got " + n.Scalar());
    return v;
  }

  double nonnegative(const YAML::Node& n, const std::string& path) const {
    const double v = number(n, path);
    if (v < 0.0) fail(n, path, "must be >= 0, got " + n.Scalar());
    return v;
  }

  Vec2 pair(const YAML::Node& n, const std::string& path) const {
    if (!n.IsSequence() || n.size() != 2) fail(n, path, "expected a list of 2 numbers");
    return {number(n[0], path + "[0]"), number(n[1], path + "[1]")};
  }

  /// A string: UTF-8 without NUL (it reaches file names and summary.json).
  std::string text(const YAML::Node& n, const std::string& path) const {
    if (!n.IsScalar()) fail(n, path, "expected a string");
    if (const std::string bad = text_problem(n.Scalar()); !bad.empty()) fail(n, path, bad);
    return n.Scalar();
  }

  /// A run's name (a scenario's `name`): a non-empty file name without '/',
  /// since it names the output directory runs/<name>/.
  std::string run_name(const YAML::Node& n) const {
    const std::string name = text(n, "name");
    if (name.empty() || name.find_first_of("/\\") != std::string::npos || name == "." || name == "..") {
      fail(n, "name", "must be a non-empty file name without '/' (it names the output directory)");
    }
    return name;
  }

  /// q or q_deg (exactly one) under `parent`, in radians.
  Vec2 angles(const YAML::Node& parent, const std::string& path, const std::string& key, bool required) const {
    const YAML::Node rad = parent[key];
    const YAML::Node deg = parent[key + "_deg"];
    if (rad && deg) fail(deg, join_path(path, key + "_deg"), "give either '" + key + "' or '" + key + "_deg', not both");
    if (rad) return pair(rad, join_path(path, key));
    if (deg) return pair(deg, join_path(path, key + "_deg")) * kDegToRad;
    if (required) fail(parent, path, "missing '" + key + "' (radians) or '" + key + "_deg' (degrees)");
    return Vec2::Zero();
  }

  /// q or q_deg (exactly one) under the map `node` at `path`, a mechanism's
  /// coordinates: one number per entry of `revolute`, which says which are
  /// angles (q_deg gives those in degrees; the others are metres either
  /// way), in SI. `what` names one entry, for the list's size error.
  std::vector<double> coordinates(const YAML::Node& node, const std::string& path, const std::vector<bool>& revolute,
                                  const std::string& what) const {
    require_map(node, path, {"q", "q_deg"});
    const YAML::Node rad = node["q"], deg = node["q_deg"];
    if (rad && deg) fail(deg, join_path(path, "q_deg"), "give either 'q' or 'q_deg', not both");
    if (!rad && !deg) fail(node, path, "missing 'q' (radians and metres) or 'q_deg' (degrees for revolute joints, metres for prismatic)");
    const YAML::Node list = rad ? rad : deg;
    const std::string at = join_path(path, rad ? "q" : "q_deg");
    if (!list.IsSequence() || list.size() != revolute.size()) {
      fail(list, at, "expected a list of " + std::to_string(revolute.size()) + " numbers, one per " + what);
    }
    std::vector<double> out;
    for (std::size_t k = 0; k < revolute.size(); ++k) {
      const double v = number(list[k], at + "[" + std::to_string(k) + "]");
      out.push_back(deg && revolute[k] ? v * kDegToRad : v);
    }
    return out;
  }

  static std::string join_path(const std::string& a, const std::string& b) { return a.empty() ? b : a + "." + b; }

 private:
  std::string message(const YAML::Node& at, const std::string& path, const std::string& what) const {
    std::ostringstream os;
    os << source_;
    if (at.IsDefined() && at.Mark().line >= 0) os << ":" << at.Mark().line + 1 << ":" << at.Mark().column + 1;
    const std::string full = join_path(prefix_, path);
    os << ": " << (full.empty() ? "(top level)" : full) << ": " << what;
    return os.str();
  }
  static std::string join(const std::set<std::string>& s) {
    std::string out;
    for (const std::string& k : s) out += (out.empty() ? "" : ", ") + k;
    return out;
  }
  std::string source_;
  std::string prefix_;
};


}  // namespace fivebar::validation
