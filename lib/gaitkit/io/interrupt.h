#pragma once
// SIGINT and SIGTERM as requests to stop. While an InterruptScope lives, the first of them
// sets a flag to the signal's number instead of ending the process: long computations
// (sweeps) poll it, finish what is safe to finish, save what they have, and the tool exits
// with 128 + the signal (130 for SIGINT, 143 for SIGTERM), as the shell reports a process
// the signal ended. A second signal ends the process at once (the default action).
#include <atomic>
#include <string>

namespace gaitkit::io {

class InterruptScope {
 public:
  InterruptScope();   ///< installs the handlers (and clears the flag)
  ~InterruptScope();  ///< restores the previous handlers
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
  /// 0, or the number of the signal that asked to stop.
  static const std::atomic<int>& flag();
  static int signal() { return flag().load(); }
};

/// The exit status of a tool a signal stopped: 128 + signal.
inline int exit_status_for_signal(int sig) { return 128 + sig; }
/// "SIGINT", "SIGTERM", else "signal N".
std::string signal_name(int sig);

}  // namespace gaitkit::io
