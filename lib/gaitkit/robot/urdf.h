#pragma once
// URDF front end: urdfdom (urdf::parseURDF) reads the file, and its model is copied into
// the plain Model of model.h. Only links, joints, inertials and box collisions are used;
// meshes are never opened (their files need not exist).
//
// urdfdom reports problems through console_bridge and, for some of them (an unreadable
// <inertial>, a bad vector), still returns a model with the element silently dropped.
// Here every error urdfdom logs while parsing makes the file malformed:
//   InputError "<file>: malformed URDF: <urdfdom's messages, joined by "; ">".
#include <string>
#include <string_view>

#include "gaitkit/robot/model.h"

namespace gaitkit::robot {

/// Parses URDF text; `source` names it in messages.
Model parse_urdf(std::string_view xml, const std::string& source);

/// Reads and parses a URDF file ("-" reads standard input).
Model load_urdf(const std::string& path);

}  // namespace gaitkit::robot
