#pragma once
// Footsteps -> segments (Sec. IV-D): the ZMP boundary points (15)-(16) with zero ZMP
// velocity at every bound (17), the duration and the LIPM height/omega (12) of every
// single-support (SS), double-support (DS) and rest segment.
//
//   single start (ERRATA E6): SS(0) DS(1) SS(1) ... DS(n) SS(n), m = 2n+1,
//                              T_{2k+1} -> foot k + R_k x_ini, T_{2k+2} -> foot k + R_k x_end
//   double start:             DS(1) SS(1) ... DS(n+1) SS(n+1), T_1 -> foot 0 + R_0 x_end
//   rest (reference [9]):     REST DS(1) SS(1) ... SS(N-2) DS(N-1) REST, the ZMP held at
//                              start.zmp, then at the midpoint of the last two feet.
#include <Eigen/Core>
#include <array>
#include <vector>

#include "gaitkit/lipm/polynomial.h"
#include "gaitkit/plan/footsteps.h"

namespace gaitkit::plan {

enum class Phase { SS, DS, Rest };
const char* to_string(Phase p);  ///< "SS", "DS", "REST"

struct SegmentSpec {
  Phase phase = Phase::SS;
  int step = -1;  ///< SS: stance foot; DS: the foot taking the weight; rest: -1
  double duration = 0;
  Eigen::Vector3d zmp_start = Eigen::Vector3d::Zero(), zmp_end = Eigen::Vector3d::Zero();
  double com_z_start = 0, com_z_end = 0;  ///< absolute COG height at the bounds
  double height = 0;                      ///< averaged LIPM height (12), ERRATA E3
  double omega = 0;                       ///< sqrt(g / height)
  std::array<lipm::Poly, 2> zmp;          ///< nominal ZMP per axis x, y (cubic (11), (17))
};

/// The segments of a footstep plan (InputError if com_z has the wrong length or a
/// height is not positive).
std::vector<SegmentSpec> layout(const Footsteps& f);
/// The same into `out` (cleared; its capacity is reused: no allocation once it is large
/// enough, for re-planning loops).
void layout_into(const Footsteps& f, std::vector<SegmentSpec>& out);

/// ZMP boundary point of foot k: foot + R x_ini (ini = true) or foot + R x_end, (15)-(16).
Eigen::Vector3d foot_zmp(const Footsteps& f, std::size_t k, bool ini);

/// Sets height and omega from the COG/ZMP heights at the bounds: (12), ERRATA E3.
void set_height(SegmentSpec& s, double gravity);

}  // namespace gaitkit::plan
