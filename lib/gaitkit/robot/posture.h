#pragma once
// A joint posture: joint positions by name (rad for revolute/continuous joints, m for
// prismatic ones); joints not named are at zero. Plain data; posture_json.h reads and
// writes the document gaitkit.posture/1 (schemas/posture.schema.json).
#include <map>
#include <string>

namespace gaitkit::robot {

struct Posture {
  std::map<std::string, double> joints;
  std::string source = "<posture>";  ///< file it came from, for messages ("/joints/<name>" is appended)
  std::string name;                  ///< optional label, e.g. "half-sitting"
};

}  // namespace gaitkit::robot
