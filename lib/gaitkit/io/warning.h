#pragma once
// Warnings: a result that is produced but probably not what the user meant (a yaw of 90
// rad, a COG height of 80 m, a walk with its ZMP off the soles). The library reports them
// through warn(); the tools print them on stderr as "TOOL: warning: message" (run_tool
// installs the handler) and go on. Without a handler they go to stderr as "warning: ...".
#include <functional>
#include <string>

namespace gaitkit::io {

using WarningHandler = std::function<void(const std::string&)>;

/// Reports one warning (one line, in the words of the domain). Thread-safe.
void warn(const std::string& message);

/// Installs `handler` (empty: the default), returning the previous one.
WarningHandler set_warning_handler(WarningHandler handler);

}  // namespace gaitkit::io
