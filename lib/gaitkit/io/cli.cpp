#include "gaitkit/io/cli.h"

#include <csignal>
#include <cstdio>
#include <exception>
#include <iostream>

#include "gaitkit/io/error.h"
#include "gaitkit/io/output.h"
#include "gaitkit/io/warning.h"

namespace gaitkit::io {

int run_tool(const char* tool_name, const std::function<int()>& body) {
  // A closed stdout must not kill us with SIGPIPE: writes then fail with EPIPE and
  // OutputFile throws BrokenPipe, which ends the tool quietly.
  std::signal(SIGPIPE, SIG_IGN);
  const std::string tool = tool_name;
  set_warning_handler([tool](const std::string& m) { std::fprintf(stderr, "%s: warning: %s\n", tool.c_str(), m.c_str()); });
  try {
    return body();
  } catch (const BrokenPipe&) {
    return kExitOk;
  } catch (const InputError& e) {
    // "TOOL: message", once (a message may already name the tool)
    const std::string m = e.what(), prefix = tool + ": ";
    std::fprintf(stderr, "%s%s\n", m.rfind(prefix, 0) == 0 ? "" : prefix.c_str(), m.c_str());
    return kExitInput;
  } catch (const InfeasibleError& e) {
    std::fprintf(stderr, "%s: infeasible: %s\n", tool_name, e.what());
    return kExitNumerical;
  } catch (const NumericalError& e) {
    std::fprintf(stderr, "%s: numerical failure: %s\n", tool_name, e.what());
    return kExitNumerical;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "%s: internal error: %s\n", tool_name, e.what());
    return 1;
  }
}

}  // namespace gaitkit::io
