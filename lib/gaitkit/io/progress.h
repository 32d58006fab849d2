#pragma once
// Progress of a long computation on a stream (stderr):
//   gait-sim sweep: 1250/2500 cells (50%), 6.1 s elapsed, 205 cells/s, ETA 6.1 s
// On a terminal: one line rewritten in place ('\r') at most every 0.2 s. Otherwise (a log
// file, a pipe, a cluster job's output): whole lines, no '\r', at most one every
// `interval` seconds, and the last one always. Rate and ETA count the units done in this
// run (a resumed run starts with `done_before` of them done).
#include <chrono>
#include <cstdio>
#include <string>

namespace gaitkit::io {

class Progress {
 public:
  Progress(std::FILE* out, std::string label, std::size_t total, std::size_t done_before, bool terminal,
           double interval_s);
  /// `done`: units finished in this run so far. Not thread-safe (the caller serialises).
  void update(std::size_t done);
  /// The final line (once).
  void finish();
  /// The line for `done` units after `elapsed_s` seconds (what update prints).
  std::string line(std::size_t done, double elapsed_s) const;

 private:
  std::FILE* out_;
  std::string label_;
  std::size_t total_, before_, last_done_ = 0;
  bool terminal_, finished_ = false;
  double interval_;
  std::chrono::steady_clock::time_point start_, last_;
  bool printed_ = false;
};

/// "6.1 s" below a minute, else "1:02:03" (h:mm:ss).
std::string format_duration(double seconds);

}  // namespace gaitkit::io
