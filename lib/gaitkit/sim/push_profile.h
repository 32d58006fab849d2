#pragma once
// The simulation form of gaitkit.push/1: onset (absolute, or a step's single-support
// phase + fraction of it), duration, profile (rectangle, half-sine, or a CSV time series),
// peak magnitude, direction in the horizontal plane and application height.
// Impulse = integral of the force over time. A series is linearly interpolated between its
// samples and zero outside them.
#include <Eigen/Core>
#include <array>
#include <cstddef>
#include <string>
#include <vector>

#include "gaitkit/io/json.h"
#include "gaitkit/plan/plan.h"

namespace gaitkit::sim {

enum class Profile { Rectangle, HalfSine, Series };

struct SimPush {
  double onset = 0;        ///< s
  double duration = 0.1;   ///< s
  Profile profile = Profile::Rectangle;
  double magnitude = 0;    ///< peak force, N
  double direction = 0;    ///< rad, from +x towards +y
  double height = 0;       ///< application height (recorded; the LIPM plant applies it at the COG)
  std::vector<std::array<double, 4>> series;  ///< [t from onset, fx, fy, fz] for Profile::Series
  std::string profile_csv;                    ///< Profile::Series: the file it was read from

  /// The force held over the control period of tick k, [k dt, (k + 1) dt) (what the closed
  /// loop applies and the capture envelope assumes): the profile's exact mean over the
  /// period, its integral over the part of the period within [begin(), end()) divided by dt.
  /// Held period after period it delivers the push's impulse to rounding whatever the onset,
  /// the duration and dt (the profile sampled at each tick would deliver a period more or
  /// less at the push's edges); zero over a period that ends at or before begin() or
  /// starts at or after end().
  Eigen::Vector3d applied_force(std::size_t tick, double dt) const;
  double impulse() const;  ///< N s, |integral of the force|
  double begin() const;    ///< s: the force is zero before this time (a series' first sample)
  double end() const;      ///< s: the force is zero from this time on
  /// A push with this profile delivering `impulse` (N s): magnitude set accordingly.
  static SimPush with_impulse(double impulse, double onset, double duration, double direction_rad, Profile p);
};

/// InputError unless a push starting at `onset` starts inside the walk [0, end of plan):
/// "a push at 53.2 s<detail> starts outside the walk [0, 9.5) s".
void check_push_onset(const plan::Plan& plan, double onset, const std::string& detail = "");

/// Reads the simulation form; an onset {"step": k, "fraction": f} is resolved on `plan`
/// (start of the single support on step k + f of its duration); the push must start within
/// the walk (check_push_onset, at /onset/time or /onset/fraction). CSV profiles are read
/// relative to the push document's directory.
SimPush sim_push_from_document(const io::Document& doc, const std::string& path, const plan::Plan& plan);

/// The push as a gaitkit.push/1 document of the simulation form (onset as a time; the
/// CSV file of a csv profile), which sim_push_from_document reads back to the same push.
io::Json sim_push_to_json(const SimPush& p);

}  // namespace gaitkit::sim
