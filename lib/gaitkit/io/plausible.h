#pragma once
// Values that are valid but probably in the wrong unit: warned about (warning.h), never
// rejected. `what` names the value in the message, e.g. "plan.json: /steps/3/yaw".
//   an angle beyond a full turn (|a| > 2 pi rad): degrees?
//   a COG height outside 0.2-3 m: cm or mm?
#include <string>

namespace gaitkit::io {

inline constexpr double kPlausibleHeightMin = 0.2, kPlausibleHeightMax = 3.0;  ///< m

/// Warns when |rad| > 2 pi: "<what>: 90 rad is more than a full turn (2 pi rad): degrees? (angles are in rad)".
void check_plausible_angle(const std::string& what, double rad);
/// Warns when m is outside [0.2, 3]: "<what>: 80 m is outside 0.2-3 m: another unit (cm? mm?)? (heights are in m)".
void check_plausible_com_height(const std::string& what, double m);

}  // namespace gaitkit::io
