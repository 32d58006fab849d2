#pragma once
// The robot front end's text helpers are the library's (io/text.h).
#include "gaitkit/io/text.h"

namespace gaitkit::robot {
using io::format_number;
using io::parse_number;
}  // namespace gaitkit::robot
