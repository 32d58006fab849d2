#include "gaitkit/io/cli.h"

#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>

#include "gaitkit/io/error.h"
#include "gaitkit/io/output.h"

namespace gaitkit::io {

int run_tool(const char* tool_name, const std::function<int()>& body) {
  // A closed stdout must not kill us with SIGPIPE: writes then fail with EPIPE and
  // OutputFile throws BrokenPipe, which ends the tool quietly.
  std::signal(SIGPIPE, SIG_IGN);
  try {
    return body();
  } catch (const BrokenPipe&) {
    return kExitOk;
  } catch (const InputError& e) {
    std::fprintf(stderr, "%s\n", e.what());
    return kExitInput;
  } catch (const NumericalError& e) {
    std::fprintf(stderr, "%s: numerical failure: %s\n", tool_name, e.what());
    return kExitNumerical;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", tool_name, e.what());
    return 1;
  }
}

}  // namespace gaitkit::io
