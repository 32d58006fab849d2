#pragma once
// Shared by the libFuzzer harnesses (fuzz/fuzz_*.cpp).
//
// Bad input must end in gaitkit::InputError (or NumericalError for a well-formed but
// numerically hopeless problem): those two are caught here and nothing else. Any other
// exception, a crash, a sanitizer report or a leak is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>

#include "gaitkit/io/error.h"

namespace gaitkit::fuzz {

inline std::string_view as_text(const uint8_t* data, size_t size) {
  return {reinterpret_cast<const char*>(data), size};
}

/// Runs f; swallows exactly the expected outcomes of bad input. Returns whether f finished.
template <class F>
bool expected_errors_only(F&& f) {
  try {
    f();
    return true;
  } catch (const gaitkit::InputError&) {
  } catch (const gaitkit::NumericalError&) {
  }
  return false;
}

/// A property that must hold (e.g. a document written by the library reads back): abort
/// with a message when it does not, so libFuzzer records the input.
[[noreturn]] inline void property_failed(const char* what, const std::string& detail) {
  std::fprintf(stderr, "gaitkit fuzz: property violated: %s\n  %s\n", what, detail.c_str());
  std::abort();
}

/// The text before the first NUL byte, and (rest) what follows it.
inline std::string_view split_at_nul(std::string_view in, std::string_view* rest) {
  const auto nul = in.find('\0');
  if (nul == std::string_view::npos) {
    *rest = {};
    return in;
  }
  *rest = in.substr(nul + 1);
  return in.substr(0, nul);
}

}  // namespace gaitkit::fuzz
