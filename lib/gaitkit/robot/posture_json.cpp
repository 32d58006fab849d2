#include "gaitkit/robot/posture_json.h"

namespace gaitkit::robot {

Posture posture_from_document(const io::Document& doc) {
  const io::Node root(doc);
  Posture p;
  p.source = doc.source;
  if (root.has("name")) p.name = root["name"].string();
  const io::Node joints = root["joints"];
  for (auto it = joints.json().begin(); it != joints.json().end(); ++it) p.joints[it.key()] = joints[it.key()].number();
  return p;
}

Posture load_posture(const std::string& path) { return posture_from_document(io::load_document(path, "posture")); }

io::Json posture_to_json(const Posture& p) {
  io::Json j = {{"schema", "gaitkit.posture/1"}};
  if (!p.name.empty()) j["name"] = p.name;
  j["joints"] = io::Json::object();
  for (const auto& [name, v] : p.joints) j["joints"][name] = v;
  return j;
}

}  // namespace gaitkit::robot
