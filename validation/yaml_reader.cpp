#include "validation/yaml_reader.hpp"

#include <vector>

#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/parser.h>

#include "validation/input_file.hpp"

namespace fivebar::validation {

/// Edit distance, for "did you mean".
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

/// Why a string cannot be used (empty when it can): not UTF-8, or a NUL.
std::string text_problem(std::string_view text) {
  if (const std::size_t nul = text.find('\0'); nul != std::string_view::npos) {
    return "contains a NUL character (at byte " + std::to_string(nul) + ")";
  }
  if (const std::optional<std::size_t> bad = first_invalid_utf8(text)) {
    return "is not valid UTF-8 (byte " + std::to_string(*bad) + ")";
  }
  return {};
}

/// Where a second YAML document starts, if the text has one. The parser is
/// asked for two documents at most: yaml-cpp 0.7's LoadAll never ends on
/// some malformed inputs (found by the fuzz target: HandleNextDocument
/// keeps returning empty documents), so it is not used.
std::optional<YAML::Mark> second_document(const std::string& text) {
  struct Events final : YAML::EventHandler {
    std::optional<YAML::Mark> start;
    void OnDocumentStart(const YAML::Mark& m) override {
      if (!start) start = m;
    }
    void OnDocumentEnd() override {}
    void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
    void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
    void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t, const std::string&) override {}
    void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnSequenceEnd() override {}
    void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t, YAML::EmitterStyle::value) override {}
    void OnMapEnd() override {}
  };
  std::istringstream in(text);
  YAML::Parser parser(in);
  Events first, second;
  if (!parser.HandleNextDocument(first)) return std::nullopt;
  if (!parser.HandleNextDocument(second)) return std::nullopt;
  return second.start.value_or(YAML::Mark());
}

YAML::Node load_single_document(const std::string& text, const std::string& source, const std::string& what) {
  try {
    // a second document is refused, not silently dropped
    if (const std::optional<YAML::Mark> m = second_document(text)) {
      std::ostringstream os;
      os << source;
      if (m->line >= 0) os << ":" << m->line + 1 << ":" << m->column + 1;
      os << ": (top level): a second YAML document; " << what << " holds exactly one (remove the '---' and what follows)";
      throw ScenarioError(os.str());
    }
    return YAML::Load(text);
  } catch (const YAML::Exception& e) {
    std::ostringstream os;
    os << source << ":" << e.mark.line + 1 << ":" << e.mark.column + 1 << ": not valid YAML: " << e.msg;
    throw ScenarioError(os.str());
  }
}

}  // namespace fivebar::validation
