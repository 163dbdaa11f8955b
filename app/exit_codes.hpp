#pragma once
/// Exit codes of the `fivebar` command (docs/cli.md).

namespace fivebar::app {

/// the command did what was asked (for `validate`: the verdict is pass)
inline constexpr int kExitOk = 0;
/// the verification ran and failed its checks
inline constexpr int kExitVerificationFailed = 1;
/// bad input or usage: unknown option, malformed number, unassemblable or singular configuration
inline constexpr int kExitBadInput = 2;
/// the run aborted: solver failure or singularity met during the run
inline constexpr int kExitAborted = 3;

}  // namespace fivebar::app
