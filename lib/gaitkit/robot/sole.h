#pragma once
// Where a sole comes from, before it is attached to a robot: the link that carries it, the
// sole frame in that link (x forward, z out of the sole, origin on the sole plane) and the
// rectangle in that frame. Three sources:
//   --sole LINK:x,y,z[:roll,pitch,yaw]:LxW   on the command line (rectangle centred on the frame),
//   --sole-file FILE                          an rsdf-like file (<planar_surface link=...> with
//                                             <origin xyz rpy> and the corner <point xy>s),
//   a box collision shape of the link          (its bottom face: sole frame at the centre of the
//                                             box's -z face, axes of the box).
#include <Eigen/Core>
#include <string>
#include <vector>

#include "gaitkit/robot/model.h"

namespace gaitkit::robot {

struct SoleSpec {
  std::string link;
  Eigen::Vector3d xyz = Eigen::Vector3d::Zero();  ///< sole frame origin in the link frame, m
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();  ///< sole frame orientation in the link frame, rad
  double length = 0;                              ///< along the sole x axis, m
  double width = 0;                               ///< along the sole y axis, m
  Eigen::Vector2d center = Eigen::Vector2d::Zero();  ///< rectangle centre in the sole frame, m
  std::string source;  ///< for the document: "--sole", "rsdf:<file>#<surface>", "collision"
  std::string file;    ///< rsdf file (empty otherwise), for messages
  std::string surface; ///< rsdf planar_surface name
};

/// Parses "LINK:x,y,z:LxW" or "LINK:x,y,z:roll,pitch,yaw:LxW". InputError
/// "sole 'TEXT': expected LINK:x,y,z[:roll,pitch,yaw]:LENGTHxWIDTH" and the like.
SoleSpec parse_sole_spec(const std::string& text);

/// The first <planar_surface> of an rsdf file (the JVRC-1 description ships one per foot;
/// a second "...Center" surface, when present, repeats the first). Its points must be
/// the four corners of a rectangle aligned with the surface frame. Parsed with TinyXML,
/// the XML library urdfdom itself uses on Debian bookworm. InputError "<file>: ...".
SoleSpec load_sole_file(const std::string& path);

/// Same, from text (`source` names it in messages).
SoleSpec parse_sole_file(const std::string& xml, const std::string& source);

/// The sole given by the box collision shape `box` of `link` (bottom face).
SoleSpec sole_from_box(const std::string& link, const BoxShape& box);

}  // namespace gaitkit::robot
