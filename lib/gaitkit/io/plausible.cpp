#include "gaitkit/io/plausible.h"

#include <cmath>

#include "gaitkit/io/text.h"
#include "gaitkit/io/warning.h"

namespace gaitkit::io {

void check_plausible_angle(const std::string& what, double rad) {
  if (std::abs(rad) > 2 * M_PI)
    warn(what + ": " + format_number(rad) + " rad is more than a full turn (2 pi rad): degrees? (angles are in rad)");
}

void check_plausible_com_height(const std::string& what, double m) {
  if (m < kPlausibleHeightMin || m > kPlausibleHeightMax)
    warn(what + ": " + format_number(m) + " m is outside " + format_number(kPlausibleHeightMin) + "-" +
         format_number(kPlausibleHeightMax) + " m for a COG height: another unit (cm? mm?)? (heights are in m)");
}

}  // namespace gaitkit::io
