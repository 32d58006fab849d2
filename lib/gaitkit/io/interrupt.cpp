#include "gaitkit/io/interrupt.h"

#include <csignal>

namespace gaitkit::io {

namespace {
std::atomic<int> g_flag{0};
static_assert(std::atomic<int>::is_always_lock_free, "the flag is set from a signal handler");
struct sigaction g_old_int, g_old_term;

extern "C" void on_signal(int sig) {
  if (g_flag.load() != 0) {  // the second request: end now
    std::signal(sig, SIG_DFL);
    std::raise(sig);
    return;
  }
  g_flag.store(sig);
}
}  // namespace

InterruptScope::InterruptScope() {
  g_flag.store(0);
  struct sigaction sa {};
  sa.sa_handler = on_signal;
  sigemptyset(&sa.sa_mask);
  sa.sa_flags = SA_RESTART;
  sigaction(SIGINT, &sa, &g_old_int);
  sigaction(SIGTERM, &sa, &g_old_term);
}

InterruptScope::~InterruptScope() {
  sigaction(SIGINT, &g_old_int, nullptr);
  sigaction(SIGTERM, &g_old_term, nullptr);
}

const std::atomic<int>& InterruptScope::flag() { return g_flag; }

std::string signal_name(int sig) {
  if (sig == SIGINT) return "SIGINT";
  if (sig == SIGTERM) return "SIGTERM";
  return "signal " + std::to_string(sig);
}

}  // namespace gaitkit::io
