/// libFuzzer target for the scenario parser and the mechanism-file parser
/// (each input goes to both): any input must either parse or be refused
/// with a ScenarioError. Any other exception, a crash, a hang or
/// a sanitizer report is a bug. Run by scripts/test for a bounded time.

#include <cstddef>
#include <cstdint>
#include <string>

#include "validation/mechanism_file.hpp"
#include "validation/scenario.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    fivebar::validation::parse_scenario_text(text, "fuzz.yaml");
  } catch (const fivebar::validation::ScenarioError&) {
    // a clear refusal is the expected outcome for most inputs
  }
  try {
    fivebar::validation::parse_mechanism_text(text, "fuzz.yaml");
  } catch (const fivebar::validation::ScenarioError&) {
  }
  return 0;
}
