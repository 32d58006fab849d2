#include "gaitkit/robot/sole.h"

// TinyXML (v1, libtinyxml-dev 2.6.2): the XML reader urdfdom 3.0 is built on in Debian
// bookworm (its public header urdf_parser.h includes <tinyxml.h>, and the imported target
// urdfdom::urdfdom_model carries libtinyxml in its link interface). TinyXML2 is not what
// bookworm's urdfdom uses, and its -dev package is not installed here.
#include <tinyxml.h>

#include <algorithm>
#include <cmath>
#include <sstream>

#include "gaitkit/io/error.h"
#include "gaitkit/io/json.h"
#include "gaitkit/robot/text.h"

namespace gaitkit::robot {

namespace {

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == sep) {
      out.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  out.push_back(cur);
  return out;
}

// Whitespace-separated numbers (URDF attribute style), exactly n of them.
std::optional<std::vector<double>> numbers(const char* text, std::size_t n) {
  if (!text) return std::nullopt;
  std::istringstream ss(text);
  std::vector<double> v;
  std::string tok;
  while (ss >> tok) {
    auto x = parse_number(tok);
    if (!x) return std::nullopt;
    v.push_back(*x);
  }
  if (v.size() != n) return std::nullopt;
  return v;
}

}  // namespace

SoleSpec parse_sole_spec(const std::string& text) {
  const std::string usage = "sole '" + text + "': expected LINK:x,y,z[:roll,pitch,yaw]:LENGTHxWIDTH";
  const auto fields = split(text, ':');
  if (fields.size() != 3 && fields.size() != 4) throw InputError(usage);
  SoleSpec s;
  s.source = "--sole";
  s.link = fields[0];
  if (s.link.empty()) throw InputError(usage + " (empty link name)");
  auto vec3 = [&](const std::string& f, const char* what) {
    const auto parts = split(f, ',');
    Eigen::Vector3d v;
    if (parts.size() != 3) throw InputError(usage + " (" + what + ": three numbers separated by commas)");
    for (int i = 0; i < 3; ++i) {
      auto x = parse_number(parts[i]);
      if (!x) throw InputError(usage + " (" + what + ": '" + parts[i] + "' is not a number)");
      v[i] = *x;
    }
    return v;
  };
  s.xyz = vec3(fields[1], "x,y,z");
  if (fields.size() == 4) s.rpy = vec3(fields[2], "roll,pitch,yaw");
  const auto size = split(fields.back(), 'x');
  if (size.size() != 2) throw InputError(usage + " (size: LENGTHxWIDTH, e.g. 0.24x0.14)");
  auto l = parse_number(size[0]), w = parse_number(size[1]);
  if (!l || !w || !(*l > 0) || !(*w > 0)) throw InputError(usage + " (size: two positive numbers, e.g. 0.24x0.14)");
  s.length = *l;
  s.width = *w;
  return s;
}

SoleSpec parse_sole_file(const std::string& xml, const std::string& source) {
  TiXmlDocument doc;
  doc.Parse(xml.c_str());
  if (doc.Error())
    throw InputError(source + ": malformed XML: " + doc.ErrorDesc() + " (line " + std::to_string(doc.ErrorRow()) + ")");
  const TiXmlElement* root = doc.RootElement();
  if (!root) throw InputError(source + ": malformed XML: no root element");
  const TiXmlElement* surf =
      std::string(root->Value()) == "planar_surface" ? root : root->FirstChildElement("planar_surface");
  if (!surf) throw InputError(source + ": no <planar_surface> element");
  SoleSpec s;
  s.file = source;
  s.surface = surf->Attribute("name") ? surf->Attribute("name") : "";
  const std::string where = source + ": planar_surface '" + s.surface + "'";
  if (!surf->Attribute("link") || !*surf->Attribute("link")) throw InputError(where + ": missing attribute link");
  s.link = surf->Attribute("link");
  if (const TiXmlElement* origin = surf->FirstChildElement("origin")) {
    if (origin->Attribute("xyz")) {
      auto v = numbers(origin->Attribute("xyz"), 3);
      if (!v) throw InputError(where + ": <origin xyz>: expected three numbers, got '" + origin->Attribute("xyz") + "'");
      s.xyz = {(*v)[0], (*v)[1], (*v)[2]};
    }
    if (origin->Attribute("rpy")) {
      auto v = numbers(origin->Attribute("rpy"), 3);
      if (!v) throw InputError(where + ": <origin rpy>: expected three numbers, got '" + origin->Attribute("rpy") + "'");
      s.rpy = {(*v)[0], (*v)[1], (*v)[2]};
    }
  }
  const TiXmlElement* points = surf->FirstChildElement("points");
  std::vector<Eigen::Vector2d> pts;
  for (const TiXmlElement* p = points ? points->FirstChildElement("point") : nullptr; p;
       p = p->NextSiblingElement("point")) {
    auto v = numbers(p->Attribute("xy"), 2);
    if (!v)
      throw InputError(where + ": <point xy>: expected two numbers, got '" +
                       std::string(p->Attribute("xy") ? p->Attribute("xy") : "") + "'");
    pts.push_back({(*v)[0], (*v)[1]});
  }
  if (pts.size() != 4)
    throw InputError(where + ": expected the 4 corners of a rectangle in <points>, got " + std::to_string(pts.size()) +
                     " points");
  Eigen::Vector2d lo = pts[0], hi = pts[0];
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  // Each point must be a distinct corner of the bounding box: then the four are the rectangle.
  const double tol = 1e-9 * std::max(1.0, (hi - lo).norm());
  std::vector<int> corner_seen(4, 0);
  for (const auto& p : pts) {
    const bool at_lo_x = std::abs(p.x() - lo.x()) <= tol, at_hi_x = std::abs(p.x() - hi.x()) <= tol;
    const bool at_lo_y = std::abs(p.y() - lo.y()) <= tol, at_hi_y = std::abs(p.y() - hi.y()) <= tol;
    if (!(at_lo_x || at_hi_x) || !(at_lo_y || at_hi_y))
      throw InputError(where + ": the points are not the corners of a rectangle aligned with the surface frame");
    ++corner_seen[(at_hi_x ? 1 : 0) + (at_hi_y ? 2 : 0)];
  }
  for (int c : corner_seen)
    if (c != 1) throw InputError(where + ": the points are not the corners of a rectangle aligned with the surface frame");
  s.length = hi.x() - lo.x();
  s.width = hi.y() - lo.y();
  if (!(s.length > 0) || !(s.width > 0)) throw InputError(where + ": the rectangle has zero area");
  s.center = (lo + hi) / 2;
  const auto slash = source.find_last_of('/');
  s.source = "rsdf:" + (slash == std::string::npos ? source : source.substr(slash + 1)) + "#" + s.surface;
  return s;
}

SoleSpec load_sole_file(const std::string& path) { return parse_sole_file(io::read_text(path), io::source_name(path)); }

SoleSpec sole_from_box(const std::string& link, const BoxShape& box) {
  SoleSpec s;
  s.link = link;
  s.source = "collision";
  s.xyz = box.xyz + pose_from_xyz_rpy(Eigen::Vector3d::Zero(), box.rpy).linear() * Eigen::Vector3d(0, 0, -box.size.z() / 2);
  s.rpy = box.rpy;
  s.length = box.size.x();
  s.width = box.size.y();
  return s;
}

}  // namespace gaitkit::robot
