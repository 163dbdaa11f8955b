#pragma once
/// Which plants a run integrates (the five-bar's runs and the general
/// mechanisms' alike).

#include <optional>
#include <string_view>

namespace fivebar::validation {

/// both (validation), or one (`fivebar simulate`, a sweep's `plants:`)
enum class Plants { both, dae_only, ode_only };

/// The word files and options use: "both", "dae", "ode".
inline const char* plants_name(Plants p) {
  switch (p) {
    case Plants::dae_only: return "dae";
    case Plants::ode_only: return "ode";
    case Plants::both: break;
  }
  return "both";
}

/// "both", "dae" or "ode" as Plants; nothing for any other word (each
/// caller names the option or key in its own error).
inline std::optional<Plants> parse_plants(std::string_view word) {
  for (const Plants p : {Plants::both, Plants::dae_only, Plants::ode_only}) {
    if (word == plants_name(p)) return p;
  }
  return std::nullopt;
}

}  // namespace fivebar::validation
