#include "gaitkit/robot/urdf.h"

#include <console_bridge/console.h>
#include <urdf_parser/urdf_parser.h>

#include <cmath>
#include <mutex>

#include "gaitkit/io/error.h"
#include "gaitkit/io/json.h"
#include "gaitkit/robot/text.h"

namespace gaitkit::robot {

namespace {

// Collects what urdfdom logs at error level while it parses. console_bridge's handler is
// process-global, so parses are serialised and the previous handler and level restored.
class CaptureErrors : public console_bridge::OutputHandler {
 public:
  CaptureErrors() : lock_(mutex()), previous_level_(console_bridge::getLogLevel()) {
    console_bridge::useOutputHandler(this);
    console_bridge::setLogLevel(console_bridge::CONSOLE_BRIDGE_LOG_ERROR);
  }
  ~CaptureErrors() override {
    console_bridge::restorePreviousOutputHandler();
    console_bridge::setLogLevel(previous_level_);
  }
  void log(const std::string& text, console_bridge::LogLevel level, const char*, int) override {
    if (level < console_bridge::CONSOLE_BRIDGE_LOG_ERROR) return;
    std::string t = text;
    while (!t.empty() && (t.back() == '\n' || t.back() == ' ')) t.pop_back();
    if (!t.empty()) messages.push_back(t);
  }
  std::vector<std::string> messages;

 private:
  static std::mutex& mutex() {
    static std::mutex m;
    return m;
  }
  std::lock_guard<std::mutex> lock_;
  console_bridge::LogLevel previous_level_;
};

Eigen::Vector3d vec(const urdf::Vector3& v) { return {v.x, v.y, v.z}; }

Eigen::Isometry3d isometry(const urdf::Pose& p) {
  Eigen::Isometry3d t = Eigen::Isometry3d::Identity();
  t.linear() = Eigen::Quaterniond(p.rotation.w, p.rotation.x, p.rotation.y, p.rotation.z).normalized().toRotationMatrix();
  t.translation() = vec(p.position);
  return t;
}

JointType joint_type(int t, const std::string& source, const std::string& name) {
  switch (t) {
    case urdf::Joint::REVOLUTE: return JointType::Revolute;
    case urdf::Joint::CONTINUOUS: return JointType::Continuous;
    case urdf::Joint::PRISMATIC: return JointType::Prismatic;
    case urdf::Joint::FLOATING: return JointType::Floating;
    case urdf::Joint::PLANAR: return JointType::Planar;
    case urdf::Joint::FIXED: return JointType::Fixed;
    default: throw InputError(source + ": malformed URDF: joint '" + name + "' has an unknown type");
  }
}

// Offset of the first byte of `s` that is not part of well-formed UTF-8, or npos. Names
// end up in gaitkit.robot/1 documents, which must be UTF-8 (nlohmann::json refuses to
// write anything else); tinyxml passes any bytes through.
std::size_t invalid_utf8(std::string_view s) {
  std::size_t i = 0;
  while (i < s.size()) {
    const auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = 0;              // continuation bytes
    unsigned lo = 0x80, hi = 0xBF;  // allowed range of the first continuation byte
    if (c < 0x80) {
      n = 0;
    } else if (c >= 0xC2 && c <= 0xDF) {
      n = 1;
    } else if (c >= 0xE0 && c <= 0xEF) {  // no overlong forms, no surrogates
      n = 2;
      lo = c == 0xE0 ? 0xA0 : 0x80;
      hi = c == 0xED ? 0x9F : 0xBF;
    } else if (c >= 0xF0 && c <= 0xF4) {  // no overlong forms, nothing above U+10FFFF
      n = 3;
      lo = c == 0xF0 ? 0x90 : 0x80;
      hi = c == 0xF4 ? 0x8F : 0xBF;
    } else {
      return i;
    }
    if (i + n >= s.size()) return i;  // truncated sequence
    for (std::size_t k = 1; k <= n; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if (k == 1 ? (b < lo || b > hi) : (b < 0x80 || b > 0xBF)) return i;
    }
    i += n + 1;
  }
  return std::string_view::npos;
}

void require_utf8(const std::string& name, const std::string& what, const std::string& source) {
  const std::size_t bad = invalid_utf8(name);
  if (bad != std::string_view::npos)
    throw InputError(source + ": malformed URDF: " + what + " is not valid UTF-8 (byte " + std::to_string(bad) +
                     " of the name)");
}

std::string join(const std::vector<std::string>& parts) {
  std::string s;
  for (const auto& p : parts) s += (s.empty() ? "" : "; ") + p;
  return s;
}

}  // namespace

Model parse_urdf(std::string_view xml, const std::string& source) {
  urdf::ModelInterfaceSharedPtr parsed;
  std::vector<std::string> errors;
  {
    CaptureErrors capture;
    try {
      // TinyXML 2.6.2 (under urdfdom) steps over the terminating NUL when the text ends
      // inside a multi-byte UTF-8 sequence (e.g. `<?xml><k e="` then byte 0xDF: it skips
      // the sequence length given by the lead byte) and reads on past the buffer. Four
      // more NULs (the longest sequence) keep it inside; the text it parses is unchanged.
      std::string padded(xml);
      padded.append(4, '\0');
      parsed = urdf::parseURDF(padded);
    } catch (const std::exception& e) {
      capture.messages.push_back(e.what());
    }
    errors = capture.messages;
  }
  if (!parsed || !errors.empty())
    throw InputError(source + ": malformed URDF: " + (errors.empty() ? "urdfdom could not parse it" : join(errors)));

  Model m;
  m.name = parsed->getName();
  m.source = source;
  require_utf8(m.name, "the robot name", source);
  for (const auto& [name, l] : parsed->links_) {
    require_utf8(name, "a link name", source);
    Link link;
    link.name = name;
    if (l->inertial) {
      link.mass = l->inertial->mass;
      link.com = vec(l->inertial->origin.position);
      if (!std::isfinite(link.mass) || !link.com.allFinite())
        throw InputError(source + ": malformed URDF: link '" + name + "': inertial is not finite");
      if (link.mass < 0)
        throw InputError(source + ": link '" + name + "': negative mass " + format_number(link.mass));
    }
    for (const auto& c : l->collision_array) {
      if (!c || !c->geometry || c->geometry->type != urdf::Geometry::BOX) continue;
      const auto& box = static_cast<const urdf::Box&>(*c->geometry);
      const Eigen::Isometry3d o = isometry(c->origin);
      link.boxes.push_back({o.translation(), rpy_from_rotation(o.linear()), vec(box.dim)});
    }
    m.links.push_back(std::move(link));
  }
  for (const auto& [name, j] : parsed->joints_) {
    require_utf8(name, "a joint name", source);
    Joint joint;
    joint.name = name;
    joint.type = joint_type(j->type, source, name);
    joint.parent = m.find_link(j->parent_link_name);
    joint.child = m.find_link(j->child_link_name);
    joint.origin = isometry(j->parent_to_joint_origin_transform);
    if (joint.movable() || joint.type == JointType::Planar) {
      const Eigen::Vector3d axis = vec(j->axis);
      if (!(axis.norm() > 0)) throw InputError(source + ": malformed URDF: joint '" + name + "' has a zero axis");
      joint.axis = axis.normalized();
    }
    if (j->limits && (joint.type == JointType::Revolute || joint.type == JointType::Prismatic)) {
      joint.lower = j->limits->lower;
      joint.upper = j->limits->upper;
    }
    if (j->limits && joint.movable() && j->limits->effort > 0) joint.effort = j->limits->effort;
    if (j->mimic) joint.mimic = Mimic{j->mimic->joint_name, j->mimic->multiplier, j->mimic->offset};
    m.joints.push_back(std::move(joint));
  }
  m.finalize();
  return m;
}

Model load_urdf(const std::string& path) { return parse_urdf(io::read_text(path), io::source_name(path)); }

}  // namespace gaitkit::robot
