#pragma once
// The robot document gaitkit.robot/1 (schemas/robot.schema.json) <-> Robot.
//
// Reading validates against the schema, then checks what a schema cannot (one line,
// "<file>: <JSON pointer>: <what>"): feet or the sole shorthand (not both), ft_sensors or
// ft_height (not both), com[2] = com_height, omega = sqrt(gravity / com_height),
// ankle[2] = ankle_height, offset = center - ankle[0:2], bounds lo < hi. Fields a
// hand-written document leaves out are derived (robot.h); a document written by
// robot_to_json reads back to identical numbers.
#include <string>

#include "gaitkit/io/json.h"
#include "gaitkit/robot/robot.h"

namespace gaitkit::robot {

io::Json robot_to_json(const Robot& r);
Robot robot_from_document(const io::Document& doc);
/// Reads and validates FILE or "-" (InputError on any problem).
Robot load_robot(const std::string& path);

}  // namespace gaitkit::robot
