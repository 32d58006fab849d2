#pragma once
// The side of a footstep in a plan (gaitkit.footsteps/1 "side").

namespace gaitkit::plan {

enum class Side { Left, Right, Unspecified };
const char* to_string(Side s);

}  // namespace gaitkit::plan
