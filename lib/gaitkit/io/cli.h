#pragma once
// Shared main() wrapper of the tools: exception -> one-line message on stderr and the
// exit-code contract: 0 success, 2 bad input/usage, 3 numerical failure.
#include <functional>

namespace gaitkit::io {

inline constexpr int kExitOk = 0;
inline constexpr int kExitInput = 2;
inline constexpr int kExitNumerical = 3;

/// Runs body(); maps InputError/CLI errors to 2, NumericalError to 3, BrokenPipe to 0.
int run_tool(const char* tool_name, const std::function<int()>& body);

}  // namespace gaitkit::io
