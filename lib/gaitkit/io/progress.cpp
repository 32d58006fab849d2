#include "gaitkit/io/progress.h"

#include <cmath>

namespace gaitkit::io {

std::string format_duration(double s) {
  char buf[48];
  if (!(s < 60)) {
    const long long t = std::llround(s);
    std::snprintf(buf, sizeof buf, "%lld:%02lld:%02lld", t / 3600, (t / 60) % 60, t % 60);
  } else {
    std::snprintf(buf, sizeof buf, "%.1f s", s);
  }
  return buf;
}

Progress::Progress(std::FILE* out, std::string label, std::size_t total, std::size_t done_before, bool terminal,
                   double interval_s)
    : out_(out), label_(std::move(label)), total_(total), before_(done_before), terminal_(terminal),
      interval_(terminal ? 0.2 : interval_s), start_(std::chrono::steady_clock::now()), last_(start_) {}

std::string Progress::line(std::size_t done, double elapsed) const {
  const std::size_t all = before_ + done;
  char buf[256];
  const double pct = total_ ? 100.0 * double(all) / double(total_) : 100.0;
  int n = std::snprintf(buf, sizeof buf, "%s: %zu/%zu cells (%.0f%%), %s elapsed", label_.c_str(), all, total_,
                        std::floor(pct), format_duration(elapsed).c_str());
  if (done > 0 && elapsed > 0) {
    const double rate = double(done) / elapsed;
    n += std::snprintf(buf + n, sizeof buf - std::size_t(n), ", %.3g cells/s", rate);
    if (all < total_)
      std::snprintf(buf + n, sizeof buf - std::size_t(n), ", ETA %s", format_duration(double(total_ - all) / rate).c_str());
  }
  return buf;
}

void Progress::update(std::size_t done) {
  last_done_ = done;
  const auto now = std::chrono::steady_clock::now();
  if (printed_ && std::chrono::duration<double>(now - last_).count() < interval_) return;
  last_ = now;
  printed_ = true;
  const std::string l = line(done, std::chrono::duration<double>(now - start_).count());
  if (terminal_)
    std::fprintf(out_, "\r%s\033[K", l.c_str());
  else
    std::fprintf(out_, "%s\n", l.c_str());
  std::fflush(out_);
}

void Progress::finish() {
  if (finished_) return;
  finished_ = true;
  const std::string l = line(last_done_, std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count());
  std::fprintf(out_, terminal_ ? "\r%s\033[K\n" : "%s\n", l.c_str());
  std::fflush(out_);
}

}  // namespace gaitkit::io
