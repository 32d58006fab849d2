#pragma once
// Shared main() wrapper of the tools: exception -> one-line message on stderr and the
// exit-code contract: 0 success, 2 bad input/usage, 3 numerical failure.
#include <functional>
#include <string>
#include <type_traits>

#include "gaitkit/io/error.h"

namespace gaitkit::io {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInput = 2;
inline constexpr int kExitNumerical = 3;

/// Runs body(); maps the exceptions to exit codes and messages as listed in error.h, every
/// message prefixed with the tool's name ("gait-plan: plan.json: /steps/3/yaw: expected
/// number"); warnings (warning.h) are printed as "gait-plan: warning: ...".
int run_tool(const char* tool_name, const std::function<int()>& body);

/// Runs f() on a value that came from the command-line flag `flag`; an InputError it
/// throws (worded in the library's domain terms) is thrown again as the FlagError
/// "FLAG: message", so that the user learns which flag to change. Returns what f returns.
/// `Error` narrows what is attributed to the flag when f uses several values (e.g.
/// react::WeightsError); a FlagError from an inner for_flag passes through unchanged.
template <class Error = InputError, class F>
auto for_flag(const std::string& flag, F&& f) -> std::invoke_result_t<F> {
  try {
    return f();
  } catch (const FlagError&) {
    throw;
  } catch (const Error& e) {
    throw FlagError(flag + ": " + e.what());
  }
}

}  // namespace gaitkit::io
