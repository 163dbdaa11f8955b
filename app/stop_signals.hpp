#pragma once
/// SIGINT and SIGTERM for the commands that run (validate, simulate,
/// sweep): the first asks the run to stop cleanly (g_interrupted) and ends a
/// gnuplot child; a second one ends the program at once, by that signal.

#include <atomic>

#include <signal.h>

namespace fivebar::app {

/// Set by the first SIGINT or SIGTERM while a StopSignals is alive.
extern std::atomic<bool> g_interrupted;

/// Installs the handlers for its life (and clears g_interrupted).
class StopSignals {
 public:
  StopSignals();
  ~StopSignals();
  StopSignals(const StopSignals&) = delete;
  StopSignals& operator=(const StopSignals&) = delete;

 private:
  struct sigaction old_int_ {}, old_term_ {};
};

}  // namespace fivebar::app
