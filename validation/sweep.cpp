#include "validation/sweep.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <limits>
#include <numbers>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "validation/input_file.hpp"
#include "validation/mechanism_output.hpp"
#include "validation/run_directory.hpp"

namespace fivebar::validation {
namespace {

/// Shortest text that reads back as the same double.
std::string number_text(double v) {
  char buf[64];
  const auto [end, ec] = std::to_chars(buf, buf + sizeof buf, v);
  return ec == std::errc() ? std::string(buf, end) : std::string("nan");
}

/// "<source>:<line>:<column>: <path>: <what>" for a node of the sweep file.
[[noreturn]] void fail(const std::string& source, const YAML::Node& at, const std::string& path, const std::string& what) {
  std::ostringstream os;
  os << source;
  if (at.IsDefined() && at.Mark().line >= 0) os << ":" << at.Mark().line + 1 << ":" << at.Mark().column + 1;
  os << ": " << (path.empty() ? "(top level)" : path) << ": " << what;
  throw SweepError(os.str());
}

void require_keys(const std::string& source, const YAML::Node& n, const std::string& path, const std::set<std::string>& allowed) {
  if (!n.IsMap()) fail(source, n, path, "expected a mapping of keys");
  std::set<std::string> seen;
  for (const auto& kv : n) {
    const std::string key = kv.first.Scalar();
    const std::string at = path.empty() ? key : path + "." + key;
    if (!seen.insert(key).second) fail(source, kv.first, at, "duplicate key; give each key once");
    if (!allowed.count(key)) {
      std::string list;
      for (const std::string& a : allowed) list += (list.empty() ? "" : ", ") + a;
      fail(source, kv.first, at, "unknown key '" + key + "' (expected one of: " + list + ")");
    }
  }
}

double number(const std::string& source, const YAML::Node& n, const std::string& path) {
  if (!n.IsScalar()) fail(source, n, path, "expected a number");
  double v = 0.0;
  try {
    v = n.as<double>();
  } catch (const YAML::Exception&) {
    fail(source, n, path, "expected a number, got '" + n.Scalar() + "'");
  }
  if (!std::isfinite(v)) fail(source, n, path, "must be a finite number, got '" + n.Scalar() + "'");
  return v;
}

std::size_t whole(const std::string& source, const YAML::Node& n, const std::string& path, double max) {
  const double v = number(source, n, path);
  if (!(v >= 1.0 && v <= max) || v != std::floor(v)) {
    std::ostringstream os;
    os << "must be a whole number from 1 to " << max << ", got " << n.Scalar();
    fail(source, n, path, os.str());
  }
  return static_cast<std::size_t>(v);
}

// ---- axis paths: key(.key)* with an optional [i] or [*] after a key ----

struct Segment {
  std::string key;
  std::optional<std::size_t> index;
  bool all = false;  ///< [*]
};

std::vector<Segment> parse_path(const std::string& path) {
  std::vector<Segment> out;
  std::size_t i = 0;
  auto bad = [&](const std::string& why) { throw std::invalid_argument("'" + path + "' is not a key path: " + why); };
  while (true) {
    Segment s;
    while (i < path.size() && (std::isalnum(static_cast<unsigned char>(path[i])) || path[i] == '_')) s.key += path[i++];
    if (s.key.empty()) bad("expected a key name at character " + std::to_string(i + 1));
    if (i < path.size() && path[i] == '[') {
      const std::size_t close = path.find(']', i);
      if (close == std::string::npos) bad("a '[' without ']'");
      const std::string inside = path.substr(i + 1, close - i - 1);
      if (inside == "*") {
        s.all = true;
      } else if (!inside.empty() && inside.size() < 6 && std::all_of(inside.begin(), inside.end(), [](char c) { return c >= '0' && c <= '9'; })) {
        s.index = static_cast<std::size_t>(std::stoul(inside));
      } else {
        bad("an index is a whole number or *, got '" + inside + "'");
      }
      i = close + 1;
    }
    out.push_back(s);
    if (i == path.size()) break;
    if (path[i] != '.') bad("expected '.' at character " + std::to_string(i + 1));
    ++i;
  }
  return out;
}

/// The element list a [*] or [i] segment addresses, made explicit: a
/// mapping from indices (robot.links: {2: {...}}) cannot be indexed.
YAML::Node child_for(YAML::Node parent, const Segment& s, const std::string& path) {
  if (!parent.IsMap() && !parent.IsNull()) throw std::invalid_argument(path + ": '" + s.key + "' is under a value that is not a mapping");
  YAML::Node c = parent[s.key];
  if (!s.index && !s.all) return c;
  if (!c.IsSequence()) {
    throw std::invalid_argument(path + ": '" + s.key + "' is not a list in the base scenario (an element axis needs the base to give the list)");
  }
  return c;
}

/// Sets every node the path addresses (one, or one per element for [*]).
void set_at(YAML::Node node, const std::vector<Segment>& segs, std::size_t k, const std::string& value, const std::string& path) {
  const Segment& s = segs[k];
  const bool last = k + 1 == segs.size();
  if (!s.index && !s.all) {
    if (last) {
      node[s.key] = value;
      return;
    }
    if (!node[s.key] || node[s.key].IsNull()) node[s.key] = YAML::Node(YAML::NodeType::Map);
    set_at(node[s.key], segs, k + 1, value, path);
    return;
  }
  YAML::Node list = child_for(node, s, path);
  const std::size_t n = list.size();
  if (s.index && *s.index >= n) {
    throw std::invalid_argument(path + ": index " + std::to_string(*s.index) + " is beyond '" + s.key + "' (" + std::to_string(n) + " elements)");
  }
  for (std::size_t i = s.all ? 0 : *s.index; i < (s.all ? n : *s.index + 1); ++i) {
    if (last) {
      list[i] = value;
    } else {
      YAML::Node e = list[i];
      if (e.IsNull()) list[i] = YAML::Node(YAML::NodeType::Map);
      set_at(list[i], segs, k + 1, value, path);
    }
  }
}

/// The scalar at a path without [*], or nothing.
std::optional<double> value_at(const YAML::Node& root, const std::vector<Segment>& segs) {
  // reset() rebinds; operator= would overwrite the node it points to
  YAML::Node n = YAML::Clone(root);
  for (const Segment& s : segs) {
    if (!n.IsMap() || !n[s.key]) return std::nullopt;
    n.reset(n[s.key]);
    if (s.index) {
      if (!n.IsSequence() || *s.index >= n.size()) return std::nullopt;
      n.reset(n[*s.index]);
    }
  }
  if (!n.IsScalar()) return std::nullopt;
  try {
    return n.as<double>();
  } catch (const YAML::Exception&) {
    return std::nullopt;
  }
}

YAML::Node robot_node(const model::Parameters& p) {
  YAML::Node r(YAML::NodeType::Map);
  YAML::Node links(YAML::NodeType::Sequence);
  for (const model::Link& l : p.links) {
    YAML::Node m(YAML::NodeType::Map);
    m["mass"] = number_text(l.mass);
    m["length"] = number_text(l.length);
    m["com"] = number_text(l.com);
    m["inertia"] = number_text(l.inertia);
    links.push_back(m);
  }
  r["links"] = links;
  r["base_distance"] = number_text(p.base_distance);
  r["gravity"] = number_text(p.gravity);
  r["singularity_threshold"] = number_text(p.singularity_threshold);
  return r;
}

/// The mapping that holds a path's last key, if the base has it.
std::optional<YAML::Node> parent_of(YAML::Node root, const std::vector<Segment>& segs) {
  YAML::Node n = root;
  for (std::size_t k = 0; k + 1 < segs.size(); ++k) {
    if (!n.IsMap() || !n[segs[k].key]) return std::nullopt;
    n.reset(n[segs[k].key]);
  }
  if (!n.IsMap()) return std::nullopt;
  return n;
}

/// The key the base gives in the other angle unit where the path's own is
/// absent (q_deg for an axis on q, q for one on q_deg), or nothing.
std::optional<std::string> other_unit_key(YAML::Node root, const std::vector<Segment>& segs) {
  const std::optional<YAML::Node> n = parent_of(root, segs);
  const std::string key = segs.back().key;
  if (!n || (*n)[key]) return std::nullopt;
  const bool deg = key.size() > 4 && key.substr(key.size() - 4) == "_deg";
  const std::string other = deg ? key.substr(0, key.size() - 4) : key + "_deg";
  const YAML::Node from = (*n)[other];
  if (!from || !from.IsSequence()) return std::nullopt;
  return other;
}

/// Makes the key an axis names explicit in the base: an angle list in the
/// unit the axis uses (q_deg from q, or q from q_deg). On a linkage, whose
/// lists mix radians and metres, that takes the mechanism's joint types:
/// there the axis must use the base's unit (refused by the caller).
void convert_angles(YAML::Node root, const std::vector<Segment>& segs) {
  const std::optional<std::string> other = other_unit_key(root, segs);
  if (!other) return;
  YAML::Node n = *parent_of(root, segs);
  const std::string key = segs.back().key;
  const bool to_deg = key.size() > 4 && key.substr(key.size() - 4) == "_deg";
  const YAML::Node from = n[*other];
  YAML::Node list(YAML::NodeType::Sequence);
  for (std::size_t i = 0; i < from.size(); ++i) {
    const double v = from[i].as<double>();
    list.push_back(number_text(to_deg ? v * 180.0 / std::numbers::pi : v * std::numbers::pi / 180.0));
  }
  n[key] = list;
  n.remove(*other);
}

/// A scenario parser's message about a document built here (a sample, or
/// the base with set: written in) without its leading "<source>...: " location:
/// a line of a generated document says nothing; the key path and reason do.
std::string without_location(const std::string& why, const std::string& source) {
  if (why.rfind(source, 0) != 0) return why;
  const std::size_t colon = why.find(": ", source.size());
  return colon == std::string::npos ? why : why.substr(colon + 2);
}

std::string emit(const YAML::Node& n) {
  YAML::Emitter e;
  e << n;
  return std::string(e.c_str()) + "\n";
}

// ---- counter-based draws: (seed, index, stream) -> U(0, 1) ----

std::uint64_t splitmix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

std::uint64_t draw_bits(std::uint64_t seed, std::uint64_t index, std::uint64_t stream) {
  return splitmix(splitmix(splitmix(seed) ^ index) ^ (stream * 0xd1b54a32d192ed03ULL));
}

/// In (0, 1): never 0 (a log follows), never 1.
double unit(std::uint64_t bits) { return (static_cast<double>(bits >> 11) + 0.5) * 0x1.0p-53; }

double draw(const RandomAxis& a, std::uint64_t seed, std::size_t index, std::size_t axis) {
  const double u1 = unit(draw_bits(seed, index, 2 * axis + 1));
  switch (a.distribution) {
    case Distribution::uniform: return a.a + (a.b - a.a) * u1;
    case Distribution::relative_uniform: return a.base * (1.0 + a.a * (2.0 * u1 - 1.0));
    case Distribution::normal: {
      const double u2 = unit(draw_bits(seed, index, 2 * axis + 2));
      return a.a + a.b * std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
    }
  }
  return 0.0;
}

const char* distribution_name(Distribution d) {
  switch (d) {
    case Distribution::uniform: return "uniform";
    case Distribution::normal: return "normal";
    case Distribution::relative_uniform: return "relative_uniform";
  }
  return "?";
}

/// A linkage base without `initial` starts from its robot's configuration:
/// written out (its independent coordinates, in degrees for revolute ones
/// when a path of the sweep file names initial.q_deg) when the sweep file
/// names initial, so that an element axis finds its list.
void make_linkage_start_explicit(const YAML::Node& root, const LinkageScenario& base_scenario, YAML::Node base) {
  std::vector<std::string> paths;
  if (const YAML::Node set = root["set"]; set && set.IsMap()) {
    for (const auto& kv : set) paths.push_back(kv.first.IsScalar() ? kv.first.Scalar() : "");
  }
  for (const char* list : {"grid", "random"}) {
    const YAML::Node axes = root[list];
    if (!axes || !axes.IsSequence()) continue;
    for (const YAML::Node& a : axes) {
      if (a.IsMap() && a["path"] && a["path"].IsScalar()) paths.push_back(a["path"].Scalar());
    }
  }
  auto names = [&](const std::string& prefix) {
    return std::any_of(paths.begin(), paths.end(), [&](const std::string& p) { return p.rfind(prefix, 0) == 0; });
  };
  if (!names("initial.")) return;
  const bool deg = names("initial.q_deg");
  const MechanismFile& f = base_scenario.mechanism;
  YAML::Node list(YAML::NodeType::Sequence);
  for (const int j : f.mechanism->independent()) {
    const double v = f.configuration(j);
    list.push_back(number_text(deg && is_revolute(f, j) ? v * 180.0 / std::numbers::pi : v));
  }
  base["initial"][deg ? "q_deg" : "q"] = list;
}

bool is_sampled(const YAML::Node& base) {
  const YAML::Node c = base["controller"];
  return c && c.IsMap() && c["period"];
}

}  // namespace

std::string to_string(Outcome o) {
  switch (o) {
    case Outcome::converged: return "converged";
    case Outcome::not_converged: return "not_converged";
    case Outcome::singular: return "singular";
    case Outcome::solver_failure: return "solver_failure";
    case Outcome::verification_failed: return "verification_failed";
    case Outcome::infeasible_start: return "infeasible_start";
  }
  return "?";
}

Outcome parse_outcome(const std::string& name) {
  for (const Outcome o : kOutcomes) {
    if (to_string(o) == name) return o;
  }
  throw std::invalid_argument("unknown sample outcome '" + name + "'");
}

std::size_t SweepSpec::grid_points() const {
  std::size_t n = 1;
  for (const GridAxis& g : grid) n *= g.values.size();
  return n;
}

std::vector<std::string> SweepSpec::axis_columns() const {
  std::vector<std::string> out;
  for (const GridAxis& g : grid) out.push_back(g.path);
  for (const RandomAxis& r : random) out.push_back(r.path);
  return out;
}

nlohmann::json SweepSpec::describe() const {
  nlohmann::json grid_json = nlohmann::json::array(), random_json = nlohmann::json::array();
  for (const GridAxis& g : grid) grid_json.push_back({{"path", g.path}, {"values", g.values}});
  for (const RandomAxis& r : random) {
    nlohmann::json j = {{"path", r.path}, {"distribution", distribution_name(r.distribution)}};
    if (r.distribution == Distribution::uniform) j["low"] = r.a, j["high"] = r.b;
    if (r.distribution == Distribution::normal) j["mean"] = r.a, j["std"] = r.b;
    if (r.distribution == Distribution::relative_uniform) j["fraction"] = r.a, j["base"] = r.base;
    random_json.push_back(j);
  }
  nlohmann::json d = {{"source", source},       {"name", name},
          {"base", base_source},    {"grid", grid_json},
          {"random", random_json},  {"count", count},
          {"seed", seed},           {"plants", plants_name(plants)},
          {"group_by", group_by},   {"samples", samples()},
          {"grid_points", grid_points()}};
  // only for a linkage: the five-bar sweeps' fingerprints stay as they were
  if (linkage) d["base_kind"] = "linkage";
  // only when given: the fingerprints of sweeps without it stay as they were
  if (!set.empty()) {
    nlohmann::json j = nlohmann::json::array();
    for (const auto& [path, value] : set) j.push_back({{"path", path}, {"value", value}});
    d["set"] = j;
  }
  return d;
}

SweepSpec parse_sweep_file(const std::string& path) {
  std::string text;
  try {
    text = read_bounded_file(path, kMaxSweepBytes, "sweep file");
  } catch (const InputFileError& e) {
    throw SweepError(e.what());
  }
  return parse_sweep_text(text, path, std::filesystem::path(path).parent_path());
}

SweepSpec parse_sweep_text(const std::string& text, const std::string& source, const std::filesystem::path& dir) {
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": not valid YAML: " << e.msg;
    throw SweepError(os.str());
  }
  if (!root || root.IsNull()) fail(source, root, "", "the file is empty");
  require_keys(source, root, "", {"name", "base", "set", "plants", "seed", "count", "grid", "random", "group_by"});
  SweepSpec spec;
  spec.source = source;
  if (!root["name"] || !root["name"].IsScalar() || root["name"].Scalar().empty()) fail(source, root, "name", "missing 'name' (names the sweep)");
  spec.name = root["name"].Scalar();
  if (spec.name.find_first_of("/\\") != std::string::npos) fail(source, root["name"], "name", "must not contain '/'");

  // the base scenario
  const YAML::Node base_at = root["base"];
  if (!base_at) fail(source, root, "", "missing 'base' (a scenario file, relative to this file, or a scenario mapping)");
  YAML::Node base;
  std::string base_text;
  std::filesystem::path base_dir = dir;  // resolves a linkage base's robot.file
  if (base_at.IsScalar()) {
    const std::filesystem::path p = std::filesystem::path(base_at.Scalar()).is_absolute() ? std::filesystem::path(base_at.Scalar()) : dir / base_at.Scalar();
    spec.base_source = p.string();
    base_dir = p.parent_path();
    try {
      base_text = read_bounded_file(spec.base_source, kMaxScenarioBytes, "base scenario");
      base = YAML::Load(base_text);
    } catch (const InputFileError& e) {
      fail(source, base_at, "base", e.what());
    } catch (const YAML::Exception& e) {
      fail(source, base_at, "base", spec.base_source + " is not valid YAML: " + e.msg);
    }
  } else if (base_at.IsMap()) {
    spec.base_source = source + " (inline base)";
    base = YAML::Clone(base_at);
    base_text = emit(base);
  } else {
    fail(source, base_at, "base", "expected a scenario file name or a scenario mapping");
  }
  // a scenario on a linkage runs on the general plants; its robot file is
  // written inline, so that robot.* axes reach its keys, samples stand
  // alone and the fingerprint follows the mechanism's content
  const bool linkage = is_linkage_scenario_node(base);
  auto parse_base = [&](const YAML::Node& n) {
    if (linkage) {
      spec.linkage = parse_linkage_scenario_node(n, spec.base_source, base_dir);
    } else {
      spec.base = parse_scenario_node(n, spec.base_source);
    }
  };
  if (linkage) {
    parse_base(base);  // its own errors name its files
    if (const YAML::Node file = base["robot"]["file"]) {
      const std::filesystem::path f = std::filesystem::path(file.Scalar()).is_absolute() ? std::filesystem::path(file.Scalar()) : base_dir / file.Scalar();
      try {
        base["robot"] = YAML::Load(read_bounded_file(f.string(), kMaxScenarioBytes, "mechanism file"));
      } catch (const std::exception& e) {  // read and parsed a moment ago: a file changed under the sweep
        fail(source, base_at, "base", f.string() + ": " + e.what());
      }
    }
    if (!base["initial"]) make_linkage_start_explicit(root, *spec.linkage, base);
  } else {
    spec.base = parse_scenario_text(base_text, spec.base_source);  // its own errors name its file
  }
  // an angle axis in the other unit than the base's: converted on a
  // five-bar scenario, refused on a linkage (see convert_angles)
  auto match_units = [&](YAML::Node n, const std::vector<Segment>& segs, const YAML::Node& at, const std::string& path) {
    if (!linkage) {
      convert_angles(n, segs);
      return;
    }
    if (const std::optional<std::string> other = other_unit_key(n, segs)) {
      fail(source, at, path, "the base scenario gives '" + *other + "' here: on a linkage (radians and metres mixed) an axis uses the base's unit");
    }
  };

  // set: one value for every sample, written into the base before anything
  // else; each entry read by the scenario parser on its own, so that a value
  // it refuses is reported at its own line
  std::vector<std::string> set_paths;
  if (const YAML::Node set = root["set"]) {
    if (!set.IsMap() || set.size() == 0) fail(source, set, "set", "expected a mapping of scenario key paths to values (simulation.ode.stepper: auto)");
    for (const auto& entry : set) {
      const std::string path = entry.first.IsScalar() ? entry.first.Scalar() : "";
      const std::string at = "set." + path;
      if (!entry.second.IsScalar()) fail(source, entry.second, at, "expected one value (a number or a word), not a list or a mapping");
      if (path == "name") fail(source, entry.first, at, "the name is not set by a sweep");
      std::vector<Segment> segs;
      try {
        segs = parse_path(path);
      } catch (const std::invalid_argument& e) {
        fail(source, entry.first, at, e.what());
      }
      YAML::Node probe = YAML::Clone(base);
      match_units(probe, segs, entry.first, at);
      try {
        set_at(probe, segs, 0, entry.second.Scalar(), path);
        parse_base(probe);  // the base with every entry is parsed again after the loop
      } catch (const InfeasibleStartError& e) {
        fail(source, entry.second, at, path + " = " + entry.second.Scalar() + " gives a start that cannot be assembled: " + without_location(e.what(), spec.base_source));
      } catch (const std::invalid_argument& e) {
        fail(source, entry.second, at, path + " = " + entry.second.Scalar() + " is refused by the scenario: " + without_location(e.what(), spec.base_source));
      } catch (const YAML::Exception&) {
        fail(source, entry.first, at, "'" + path + "' goes below a value of the base scenario that is not a mapping");
      }
      base.reset(probe);
      spec.set.emplace_back(path, entry.second.Scalar());
      set_paths.push_back(path);
    }
    parse_base(base);
  }

  if (const YAML::Node p = root["plants"]) {
    const std::optional<Plants> v = parse_plants(p.IsScalar() ? p.Scalar() : "");
    if (!v) fail(source, p, "plants", "expected both, dae or ode");
    spec.plants = *v;
  }
  if (const YAML::Node s = root["seed"]) {
    const double v = number(source, s, "seed");
    if (v < 0.0 || v != std::floor(v) || v > 9007199254740992.0) fail(source, s, "seed", "must be a whole number from 0 to 2^53");
    spec.seed = static_cast<std::uint64_t>(v);
  }
  if (const YAML::Node c = root["count"]) spec.count = whole(source, c, "count", static_cast<double>(kMaxSweepSamples));

  std::vector<std::pair<std::vector<Segment>, YAML::Node>> all_paths;  // for the preparation of the base
  auto read_path = [&](const YAML::Node& axis, const std::string& at) {
    if (!axis["path"] || !axis["path"].IsScalar()) fail(source, axis, at, "missing 'path' (a scenario key path, e.g. controller.L)");
    const std::string path = axis["path"].Scalar();
    try {
      all_paths.emplace_back(parse_path(path), axis["path"]);
    } catch (const std::invalid_argument& e) {
      fail(source, axis["path"], at + ".path", e.what());
    }
    if (path == "name") fail(source, axis["path"], at + ".path", "the name is not an axis");
    if (std::find(set_paths.begin(), set_paths.end(), path) != set_paths.end()) {
      fail(source, axis["path"], at + ".path", "'" + path + "' is also given by set: (one value for every sample); give it in one place");
    }
    return path;
  };

  std::vector<YAML::Node> grid_nodes;
  if (const YAML::Node g = root["grid"]) {
    if (!g.IsSequence() || g.size() == 0) fail(source, g, "grid", "expected a list of axes");
    for (std::size_t i = 0; i < g.size(); ++i) {
      const std::string at = "grid[" + std::to_string(i) + "]";
      const YAML::Node a = g[i];
      if (!a.IsMap()) fail(source, a, at, "expected a mapping: {path, values} or {path, from, to, count}");
      require_keys(source, a, at, {"path", "values", "from", "to", "count"});
      GridAxis axis;
      axis.path = read_path(a, at);
      if (a["values"]) {
        if (a["from"] || a["to"] || a["count"]) fail(source, a, at, "give either 'values' or 'from', 'to' and 'count', not both");
        if (!a["values"].IsSequence() || a["values"].size() == 0) fail(source, a["values"], at + ".values", "expected a non-empty list of numbers");
        for (std::size_t k = 0; k < a["values"].size(); ++k) axis.values.push_back(number(source, a["values"][k], at + ".values[" + std::to_string(k) + "]"));
      } else {
        for (const char* key : {"from", "to", "count"}) {
          if (!a[key]) fail(source, a, at, std::string("missing '") + key + "' (or give 'values')");
        }
        const double from = number(source, a["from"], at + ".from"), to = number(source, a["to"], at + ".to");
        const std::size_t n = whole(source, a["count"], at + ".count", static_cast<double>(kMaxSweepSamples));
        if (n == 1 && from != to) fail(source, a["count"], at + ".count", "one value cannot span from != to; give count >= 2");
        for (std::size_t k = 0; k < n; ++k) {
          axis.values.push_back(n == 1 ? from : k + 1 == n ? to : from + (to - from) * static_cast<double>(k) / static_cast<double>(n - 1));
        }
      }
      spec.grid.push_back(axis);
      grid_nodes.push_back(a);
    }
  }
  struct RandomSource {
    RandomAxis axis;
    YAML::Node node;
  };
  std::vector<RandomSource> randoms;
  if (const YAML::Node r = root["random"]) {
    if (!r.IsSequence() || r.size() == 0) fail(source, r, "random", "expected a list of axes");
    for (std::size_t i = 0; i < r.size(); ++i) {
      const std::string at = "random[" + std::to_string(i) + "]";
      const YAML::Node a = r[i];
      if (!a.IsMap()) fail(source, a, at, "expected a mapping: {path, uniform | normal | relative_uniform}");
      require_keys(source, a, at, {"path", "uniform", "normal", "relative_uniform"});
      RandomAxis axis;
      axis.path = read_path(a, at);
      const int given = (a["uniform"] ? 1 : 0) + (a["normal"] ? 1 : 0) + (a["relative_uniform"] ? 1 : 0);
      if (given != 1) fail(source, a, at, "give exactly one of uniform {low, high}, normal {mean, std}, relative_uniform <fraction>");
      if (const YAML::Node u = a["uniform"]) {
        require_keys(source, u, at + ".uniform", {"low", "high"});
        axis.distribution = Distribution::uniform;
        axis.a = number(source, u["low"], at + ".uniform.low");
        axis.b = number(source, u["high"], at + ".uniform.high");
        if (!(axis.b > axis.a)) fail(source, u, at + ".uniform", "high must be > low");
      } else if (const YAML::Node nrm = a["normal"]) {
        require_keys(source, nrm, at + ".normal", {"mean", "std"});
        axis.distribution = Distribution::normal;
        axis.a = number(source, nrm["mean"], at + ".normal.mean");
        axis.b = number(source, nrm["std"], at + ".normal.std");
        if (!(axis.b > 0.0)) fail(source, nrm["std"], at + ".normal.std", "must be > 0");
      } else {
        axis.distribution = Distribution::relative_uniform;
        axis.a = number(source, a["relative_uniform"], at + ".relative_uniform");
        if (!(axis.a > 0.0 && axis.a < 1.0)) fail(source, a["relative_uniform"], at + ".relative_uniform", "the fraction must be in (0, 1)");
      }
      randoms.push_back({axis, a});
    }
  }
  if (spec.grid.empty() && randoms.empty()) fail(source, root, "", "no axes: give 'grid', 'random' or both");
  if (!randoms.empty() && !root["count"]) fail(source, root, "", "random axes need 'count', the draws per grid point");
  // count without random axes: replicates, told apart only by their sample
  // seed (a sampled controller's measurement noise)
  {
    std::set<std::string> seen;
    for (const auto& [segs, at] : all_paths) {
      if (!seen.insert(at.Scalar()).second) fail(source, at, "path", "'" + at.Scalar() + "' is an axis twice");
    }
  }
  // the number of samples, without overflow
  {
    double n = static_cast<double>(spec.count);
    for (const GridAxis& g : spec.grid) n *= static_cast<double>(g.values.size());
    if (n > static_cast<double>(kMaxSweepSamples)) {
      std::ostringstream os;
      os << "the sweep defines " << n << " samples, more than the limit of " << kMaxSweepSamples << " (split it into several sweeps)";
      fail(source, root, "", os.str());
    }
  }
  if (const YAML::Node g = root["group_by"]) {
    if (!g.IsSequence()) fail(source, g, "group_by", "expected a list of grid axis paths");
    for (std::size_t i = 0; i < g.size(); ++i) {
      const std::string p = g[i].IsScalar() ? g[i].Scalar() : "";
      const bool known = std::any_of(spec.grid.begin(), spec.grid.end(), [&](const GridAxis& a) { return a.path == p; });
      if (!known) fail(source, g[i], "group_by[" + std::to_string(i) + "]", "'" + p + "' is not a grid axis (groups are sets of grid values)");
      spec.group_by.push_back(p);
    }
  }

  // prepare the base: the robot in full for robot.* axes, the controller's
  // own nominal model, the angle lists in the axes' units
  const bool robot_axis = std::any_of(all_paths.begin(), all_paths.end(), [](const auto& p) { return p.first.front().key == "robot"; });
  if (robot_axis && !linkage) {
    base["robot"] = robot_node(spec.base.robot);
    if (base["controller"] && base["controller"].IsMap() && !base["controller"]["model"]) base["controller"]["model"] = robot_node(spec.base.robot);
  }
  // a model-based linkage controller keeps the base's robot as its model
  // (inline, as the robot is) while robot axes change the plants
  if (robot_axis && linkage && (spec.linkage->options.compensator || (spec.linkage->options.pd && spec.linkage->options.pd->gravity)) &&
      !base["controller"]["model"]) {
    base["controller"]["model"] = YAML::Clone(base["robot"]);
  }
  for (const auto& [segs, at] : all_paths) match_units(base, segs, at, "path");
  if (linkage) {
    // a sample's outcome is whether it settles on the target (on each
    // plant the sweep's `plants` runs)
    const MechanismRunOptions& o = spec.linkage->options;
    if (!o.pd && !o.compensator) {
      fail(source, base_at, "base", spec.base_source + " has no controller with a target (pd, pd_gravity or output_feedback): a sample's outcome is whether it settles on the target");
    }
  }

  // the random axes: [*] expanded, relative bases read
  std::vector<YAML::Node> random_at;  // the sweep file's node of each
  for (RandomSource& r : randoms) {
    const std::vector<Segment> segs = parse_path(r.axis.path);
    std::vector<std::string> paths{r.axis.path};
    const auto star = std::find_if(segs.begin(), segs.end(), [](const Segment& s) { return s.all; });
    if (star != segs.end()) {
      YAML::Node list = YAML::Clone(base);
      for (auto it = segs.begin(); it != star && list.IsMap(); ++it) list.reset(list[it->key]);
      if (list.IsMap()) list.reset(list[star->key]);
      if (!list || !list.IsSequence()) fail(source, r.node["path"], "path", "'" + star->key + "' is not a list in the base scenario");
      paths.clear();
      const std::size_t cut = r.axis.path.find("[*]");
      for (std::size_t i = 0; i < list.size(); ++i) {
        paths.push_back(r.axis.path.substr(0, cut) + "[" + std::to_string(i) + "]" + r.axis.path.substr(cut + 3));
      }
    }
    for (const std::string& p : paths) {
      RandomAxis a = r.axis;
      a.path = p;
      if (a.distribution == Distribution::relative_uniform) {
        const std::optional<double> v = value_at(base, parse_path(p));
        if (!v) fail(source, r.node["path"], "path", "relative_uniform needs a base value: the base scenario does not give '" + p + "'");
        a.base = *v;
      }
      spec.random.push_back(a);
      random_at.push_back(r.node);
    }
  }
  spec.prepared_base = emit(base);

  // each path on its own first, so that a path the base cannot take is
  // reported at its own axis
  for (const auto& [segs, at] : all_paths) {
    YAML::Node probe = YAML::Clone(base);
    try {
      set_at(probe, segs, 0, "0", at.Scalar());
    } catch (const std::invalid_argument& e) {
      fail(source, at, "path", e.what());
    } catch (const YAML::Exception&) {
      fail(source, at, "path", "'" + at.Scalar() + "' goes below a value of the base scenario that is not a mapping");
    }
  }
  // every grid value and each random axis's support through the scenario parser
  SampleBuilder builder(spec);
  auto check_value = [&](const YAML::Node& at, const std::string& what, const std::string& path, double v) {
    SampleAxes a;
    a.values.clear();
    for (const GridAxis& g : spec.grid) a.values.push_back(g.path == path ? v : g.values.front());
    for (const RandomAxis& r : spec.random) {
      a.values.push_back(r.path == path ? v : r.distribution == Distribution::uniform ? 0.5 * (r.a + r.b) : r.distribution == Distribution::normal ? r.a : r.base);
    }
    try {
      if (linkage) {
        (void)builder.linkage(a);
      } else {
        (void)builder.scenario(a);
      }
    } catch (const InfeasibleStartError&) {
      // a start that cannot be assembled is an outcome of the sample, not an error of the sweep
    } catch (const std::invalid_argument& e) {
      // the sample's own location (a line of the generated text) says nothing here: keep its key path and reason
      fail(source, at, what, path + " = " + number_text(v) + " is refused by the scenario: " + without_location(e.what(), spec.source + " sample "));
    }
  };
  for (std::size_t i = 0; i < spec.grid.size(); ++i) {
    const std::vector<double>& vals = spec.grid[i].values;
    // every value of a short axis; the two ends of a long one (the
    // scenario's numeric checks are intervals; whole-number keys want
    // short axes)
    std::vector<double> probe = vals;
    if (vals.size() > 200) probe = {*std::min_element(vals.begin(), vals.end()), *std::max_element(vals.begin(), vals.end())};
    for (const double v : probe) check_value(grid_nodes[i], "grid[" + std::to_string(i) + "]", spec.grid[i].path, v);
  }
  for (std::size_t j = 0; j < spec.random.size(); ++j) {
    const RandomAxis& r = spec.random[j];
    double lo = r.a, hi = r.b;
    if (r.distribution == Distribution::normal) lo = r.a - 6.0 * r.b, hi = r.a + 6.0 * r.b;
    if (r.distribution == Distribution::relative_uniform) lo = r.base * (1.0 - r.a), hi = r.base * (1.0 + r.a);
    for (const double v : {lo, hi}) check_value(random_at[j], "random", r.path, v);
  }

  // of the content, not of where the files are: shards started from
  // other directories, or with another path to the same file, agree
  nlohmann::json content = spec.describe();
  content.erase("source");
  content.erase("base");
  Fnv1a64 h;
  h.add(content.dump());
  h.add(spec.prepared_base);
  spec.fingerprint = h.hex();
  return spec;
}

SampleAxes sample_axes(const SweepSpec& spec, std::size_t index) {
  if (index >= spec.samples()) throw std::invalid_argument("sample " + std::to_string(index) + " is beyond the sweep's " + std::to_string(spec.samples()) + " samples");
  SampleAxes a;
  a.index = index;
  a.grid_point = index / spec.count;
  a.draw = index % spec.count;
  a.seed = static_cast<std::uint32_t>(draw_bits(spec.seed, index, 0) >> 32);
  std::vector<double> values(spec.grid.size() + spec.random.size(), 0.0);
  std::size_t rest = a.grid_point;
  for (std::size_t k = spec.grid.size(); k-- > 0;) {
    const std::size_t n = spec.grid[k].values.size();
    values[k] = spec.grid[k].values[rest % n];
    rest /= n;
  }
  for (std::size_t j = 0; j < spec.random.size(); ++j) values[spec.grid.size() + j] = draw(spec.random[j], spec.seed, index, j);
  a.values = std::move(values);
  return a;
}

struct SampleBuilder::Paths {
  std::vector<std::pair<std::string, std::vector<Segment>>> axes;
};

SampleBuilder::SampleBuilder(const SweepSpec& spec)
    : spec_(spec), base_(std::make_unique<YAML::Node>(YAML::Load(spec.prepared_base))), paths_(std::make_unique<Paths>()) {
  for (const std::string& p : spec.axis_columns()) paths_->axes.emplace_back(p, parse_path(p));
}
SampleBuilder::~SampleBuilder() = default;

YAML::Node SampleBuilder::node(const SampleAxes& a) const {
  YAML::Node n = YAML::Clone(*base_);
  n["name"] = spec_.name + "-" + std::to_string(a.index);
  const auto& paths = paths_->axes;
  bool seed_axis = false;
  for (std::size_t k = 0; k < paths.size() && k < a.values.size(); ++k) {
    set_at(n, paths[k].second, 0, number_text(a.values[k]), paths[k].first);
    seed_axis = seed_axis || paths[k].first == "controller.seed";
  }
  // a sampled controller's measurement noise differs from sample to sample
  if (is_sampled(n) && !seed_axis) n["controller"]["seed"] = std::to_string(a.seed);
  return n;
}

std::string SampleBuilder::yaml(const SampleAxes& a) const {
  return "# sample " + std::to_string(a.index) + " of sweep " + spec_.name + " (" + spec_.source + "), fingerprint " +
         spec_.fingerprint + "\n" + emit(node(a));
}

// The node itself, not its emitted text read back (a tenth of a basin-L
// sample's instructions went to yaml-cpp's scanner): every value is a
// scalar string either way, so the scenario is the same as the extracted
// file's (tested: SampleBuilder.NodeAndTextGiveTheSameScenario).
Scenario SampleBuilder::scenario(const SampleAxes& a) const {
  if (spec_.linkage) throw std::logic_error("SampleBuilder::scenario: " + spec_.source + " sweeps a linkage scenario (SampleBuilder::linkage)");
  return parse_scenario_node(node(a), spec_.source + " sample " + std::to_string(a.index));
}

// the robot is inline in the prepared base: no file to resolve
LinkageScenario SampleBuilder::linkage(const SampleAxes& a) const {
  return parse_linkage_scenario_node(node(a), spec_.source + " sample " + std::to_string(a.index), {});
}

Outcome classify(const Result& r, Plants plants) {
  if (r.simulation_verdict == "fail") return Outcome::verification_failed;
  if (r.stop) {
    const std::string& c = r.stop->cls;
    if (c == "singular") return Outcome::singular;
    if (c == "diverged") return Outcome::not_converged;
    return Outcome::solver_failure;
  }
  const bool dae = plants != Plants::ode_only, ode = plants != Plants::dae_only;
  const bool settled = (!dae || r.metrics.settling_time_dae) && (!ode || r.metrics.settling_time_ode);
  return settled ? Outcome::converged : Outcome::not_converged;
}

SampleRecord make_record(const SampleAxes& a, const Result& r, Plants plants, double wall_s) {
  SampleRecord s;
  s.axes = a;
  s.outcome = classify(r, plants);
  s.simulation_verdict = r.simulation_verdict;
  s.controller_verdict = r.controller_verdict;
  const Metrics& m = r.metrics;
  const bool dae = plants != Plants::ode_only, ode = plants != Plants::dae_only;
  s.settling_time = dae ? m.settling_time_dae : m.settling_time_ode;
  s.final_error = m.final_error;
  s.peak_torque = m.peak_torque;
  s.peak_velocity = m.peak_velocity;
  s.min_margin = m.min_singularity_margin;
  if (dae) s.drift = m.max_constraint_drift_position;
  if (dae && ode) s.disagreement = m.max_model_disagreement_q;
  if (dae) s.energy_dae = m.energy_balance_dae;
  if (ode) s.energy_ode = m.energy_balance_ode;
  for (const Check& c : r.failed_checks) s.failed_checks += (s.failed_checks.empty() ? "" : ";") + c.name;
  s.wall_s = wall_s;
  return s;
}

Outcome classify(const MechanismRunResult& r) {
  const bool unsound = std::any_of(r.checks.begin(), r.checks.end(), [](const MechanismCheck& c) { return c.kind == "simulation" && c.status == "fail"; });
  if (unsound) return Outcome::verification_failed;
  if (r.dae_status == "singular" || r.ode_status == "singular") return Outcome::singular;
  const bool dae = r.dae_status != "not_run", ode = r.ode_status != "not_run";
  if ((dae && r.dae_status != "complete") || (ode && r.ode_status != "complete")) return Outcome::solver_failure;
  const bool settled = (!dae || r.dae_metrics.settling_time) && (!ode || r.ode_metrics.settling_time);
  return settled ? Outcome::converged : Outcome::not_converged;
}

SampleRecord make_record(const SampleAxes& a, const MechanismRunResult& r, double wall_s) {
  SampleRecord s;
  s.axes = a;
  s.outcome = classify(r);
  s.simulation_verdict = s.outcome == Outcome::verification_failed ? "fail" : "pass";
  s.controller_verdict = r.controller_verdict == "none" ? "not_checked" : r.controller_verdict;
  // the DAE plant's motion, or the ODE's where the DAE did not run (as for the five-bar)
  const bool dae = r.dae_status != "not_run", ode = r.ode_status != "not_run";
  const MechanismMetrics& m = dae ? r.dae_metrics : r.ode_metrics;
  s.settling_time = m.settling_time;
  s.final_error = m.final_error;
  s.peak_torque = m.peak_input;
  s.peak_velocity = m.peak_velocity;
  s.min_margin = std::min(dae ? r.dae_metrics.min_margin : 1.0, ode ? r.ode_metrics.min_margin : 1.0);
  for (const MechanismCheck& c : r.checks) {
    if (c.status == "not_checked") continue;
    if (c.name == "max_constraint_drift_position") s.drift = c.value;
    if (c.name == "max_model_disagreement_q") s.disagreement = c.value;
    if (c.name == "energy_balance_dae") s.energy_dae = c.value;
    if (c.name == "energy_balance_ode") s.energy_ode = c.value;
    if (c.status == "fail") {
      if (!s.failed_checks.empty()) s.failed_checks += ';';
      s.failed_checks += c.name;
    }
  }
  s.wall_s = wall_s;
  return s;
}

std::string samples_csv_header(const SweepSpec& spec) {
  std::string h = "index,grid_point,draw,seed";
  for (const std::string& c : spec.axis_columns()) h += "," + c;
  h += ",outcome,simulation_verdict,controller_verdict,settling_time,final_error,peak_torque,peak_velocity,min_margin,"
       "drift,disagreement,energy_balance_dae,energy_balance_ode,failed_checks,wall_time_s\n";
  return h;
}

std::string samples_csv_row(const SampleRecord& r) {
  // appended piece by piece: GCC 12 -O3 warns (-Wrestrict) on "," + string
  std::string row = std::to_string(r.axes.index);
  auto add = [&row](const std::string& cell) {
    row += ',';
    row += cell;
  };
  add(std::to_string(r.axes.grid_point));
  add(std::to_string(r.axes.draw));
  add(std::to_string(r.axes.seed));
  for (const double v : r.axes.values) add(number_text(v));
  add(to_string(r.outcome));
  add(r.simulation_verdict);
  add(r.controller_verdict);
  for (const std::optional<double>& v : {r.settling_time, r.final_error, r.peak_torque, r.peak_velocity, r.min_margin, r.drift,
                                         r.disagreement, r.energy_dae, r.energy_ode}) {
    add(v && std::isfinite(*v) ? number_text(*v) : std::string());
  }
  add(r.failed_checks);  // check names: no commas
  char wall[32];
  std::snprintf(wall, sizeof wall, "%.6f", r.wall_s);
  add(wall);
  row += '\n';
  return row;
}

std::vector<std::string> split_csv_row(const std::string& line) {
  std::vector<std::string> cells;
  std::string cell;
  for (const char c : line) {
    if (c == '\n' || c == '\r') break;
    if (c == ',') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += c;
    }
  }
  cells.push_back(cell);
  return cells;
}

std::size_t csv_column(const std::vector<std::string>& columns, const std::string& name) {
  // searched from the end: the fixed columns follow the axes
  const auto it = std::find(columns.rbegin(), columns.rend(), name);
  if (it == columns.rend()) throw SweepError("samples.csv: no column '" + name + "'");
  return static_cast<std::size_t>(columns.rend() - it - 1);
}

void finish_stats(GroupStats* g) {
  g->n = 0;
  for (const auto& [o, c] : g->counts) {
    if (o != Outcome::infeasible_start) g->n += c;
  }
  if (g->n == 0) return;
  const double n = static_cast<double>(g->n);
  const double s = static_cast<double>(g->counts[Outcome::converged]) / n;
  g->converged_fraction = s;
  g->standard_error = std::sqrt(s * (1.0 - s) / n);
  const double z2 = kZ95 * kZ95;
  const double centre = (s + z2 / (2.0 * n)) / (1.0 + z2 / n);
  const double half = kZ95 * std::sqrt(s * (1.0 - s) / n + z2 / (4.0 * n * n)) / (1.0 + z2 / n);
  // at S = 0 or 1 the bound is 0 or 1 exactly (centre - half cancels to round-off)
  const std::size_t converged = g->counts[Outcome::converged];
  g->wilson_low = converged == 0 ? 0.0 : std::max(0.0, centre - half);
  g->wilson_high = converged == g->n ? 1.0 : std::min(1.0, centre + half);
  if (g->counts[Outcome::converged] == g->n) g->failure_upper_95 = std::min(1.0, 3.0 / n);
}

nlohmann::json GroupStats::to_json() const {
  nlohmann::json counts_json = nlohmann::json::object();
  for (const Outcome o : kOutcomes) {
    const auto it = counts.find(o);
    counts_json[to_string(o)] = it == counts.end() ? 0 : it->second;
  }
  auto opt = [](const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(nullptr); };
  nlohmann::json j = {{"key", key},
                      {"counts", counts_json},
                      {"n", n},
                      {"converged_fraction", opt(converged_fraction)},
                      {"standard_error", opt(standard_error)},
                      {"wilson_95", wilson_low ? nlohmann::json::array({*wilson_low, *wilson_high}) : nlohmann::json(nullptr)},
                      {"failure_upper_95", opt(failure_upper_95)}};
  return j;
}

}  // namespace fivebar::validation
