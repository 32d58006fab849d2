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
#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"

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

/// The small rest walk of the harnesses that need a fixed walk (gravity 9.81, COG height
/// 0.8; two steps in place, two forward, one closing step), with `timing` the text of its
/// "timing" object (single_support, double_support, rest_start, rest_end).
inline plan::Footsteps small_rest_walk(std::string_view timing) {
  const std::string text = R"({
  "schema": "gaitkit.footsteps/1", "gravity": 9.81, "com_height": 0.8,
  "timing": )" + std::string(timing) + R"(,
  "start": {"phase": "rest"},
  "steps": [
    {"side": "left", "position": [0.0, 0.09, 0.0]},
    {"side": "right", "position": [0.0, -0.09, 0.0]},
    {"side": "left", "position": [0.2, 0.09, 0.0]},
    {"side": "right", "position": [0.4, -0.09, 0.0]},
    {"side": "left", "position": [0.4, 0.09, 0.0]}
  ]})";
  return plan::footsteps_from_document(io::parse_document(text, "walk.json", "footsteps"));
}

}  // namespace gaitkit::fuzz
