#include "gaitkit/io/warning.h"

#include <cstdio>
#include <mutex>

namespace gaitkit::io {

namespace {
std::mutex& mutex() {
  static std::mutex mu;
  return mu;
}
WarningHandler& handler() {
  static WarningHandler h;
  return h;
}
}  // namespace

void warn(const std::string& message) {
  std::lock_guard<std::mutex> lock(mutex());
  if (handler())
    handler()(message);
  else
    std::fprintf(stderr, "warning: %s\n", message.c_str());
}

WarningHandler set_warning_handler(WarningHandler h) {
  std::lock_guard<std::mutex> lock(mutex());
  WarningHandler old = std::move(handler());
  handler() = std::move(h);
  return old;
}

}  // namespace gaitkit::io
