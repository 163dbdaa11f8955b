#pragma once
/// Which plants a run integrates (the five-bar's runs and the general
/// mechanisms' alike).

namespace fivebar::validation {

/// both (validation), or one (`fivebar simulate`, a sweep's `plants:`)
enum class Plants { both, dae_only, ode_only };

}  // namespace fivebar::validation
