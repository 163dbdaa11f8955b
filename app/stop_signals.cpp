#include "app/stop_signals.hpp"

#include <sys/types.h>

#include "report/figures.hpp"

namespace fivebar::app {

std::atomic<bool> g_interrupted{false};

namespace {

extern "C" void on_stop_signal(int sig) {
  if (g_interrupted.exchange(true)) {
    ::signal(sig, SIG_DFL);
    ::raise(sig);  // the second one: exit at once, by that signal
    return;
  }
  if (const pid_t child = report::drawing_child().load(); child > 0) ::kill(child, SIGTERM);
}

}  // namespace

StopSignals::StopSignals() {
  g_interrupted = false;
  struct sigaction sa {};
  sa.sa_handler = on_stop_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  ::sigaction(SIGINT, &sa, &old_int_);
  ::sigaction(SIGTERM, &sa, &old_term_);
}

StopSignals::~StopSignals() {
  ::sigaction(SIGINT, &old_int_, nullptr);
  ::sigaction(SIGTERM, &old_term_, nullptr);
}

}  // namespace fivebar::app
