#pragma once
// The options of gait-fit's three problems: the ones every problem uses (CommonOptions)
// and one block per problem, so that a problem reads only what applies to it. The
// feedback options are shared by the two problems that fit the poles (poles, joint).
#include <cmath>
#include <functional>
#include <optional>
#include <string>

#include "gaitkit/fit/residuals.h"

namespace gaitkit::fit {

enum class ProblemKind { Lpf, Poles, Joint };
const char* to_string(ProblemKind p);
ProblemKind problem_from_string(const std::string& s);  ///< InputError when unknown

enum class LossKind { Trivial, Huber, Cauchy };
struct Loss {
  LossKind kind = LossKind::Huber;
  double scale = 1.345;  ///< in units of the robust residual standard deviation
};
/// "huber", "huber:2", "cauchy", "cauchy:3", "none" (InputError otherwise).
Loss loss_from_string(const std::string& s);
std::string to_string(const Loss& l);

enum class LpfTarget { Auto, Fext, Pdis };
/// "auto", "fext" or "pdis" (InputError otherwise).
LpfTarget lpf_target_from_string(const std::string& s);

/// Joint-problem targets (a set): the ZMP command, the measured ZMP, the COG.
struct JointTargets {
  bool zmp_cmd = false, zmp = false, com = false;
  bool any() const { return zmp_cmd || zmp || com; }
};
/// "auto" (empty set), or a comma list of zmp_cmd, zmp, com.
JointTargets targets_from_string(const std::string& s);

/// Measured ZMP of the joint problem: computed from the ankle wrenches with the feet the
/// walk has on the ground (Wrenches), or read from the log's zmp_x/zmp_y (Log). Auto:
/// wrenches when the walk and the torques are there.
enum class ZmpSource { Auto, Wrenches, Log };

/// Used by every problem.
struct CommonOptions {
  Loss loss;
  double push_threshold = 0;     ///< N; 0: automatic (8 robust sigma of the 50 ms mean, >= 1 N)
  double max_relative_std = 0.5;
  int max_iterations = 100;
  double window_begin = -INFINITY, window_end = INFINITY;  ///< fitted time window, s
  std::function<void(const std::string&)> progress;  ///< long fits report here (may be empty)
};
/// Sets the window from "a:b" in seconds (either may be empty: that end stays open);
/// InputError unless a < b.
void set_window(CommonOptions& opt, const std::string& s);

/// The lpf problem.
struct LpfOptions {
  LpfTarget target = LpfTarget::Auto;
  bool fit_delay = false;        ///< scan a pure delay 0..max_delay
  double max_delay = 0.05;       ///< s
  double flat_force = 0.01;      ///< N: raw F_ext RMS below this is "flat" (no excitation)
};

/// The disturbance feedback, for the problems that fit its poles (poles, joint).
struct FeedbackOptions {
  /// Gains of the poles: sampled-data (Ackermann on the ZOH model, gait-sim) or the
  /// continuous formula (9).
  bool sampled_gains = true;
  /// The logged ZMP command is p_ideal + pd before the tick's update pd += u dt
  /// (gait-sim); false: after it.
  bool cmd_before_update = true;
  std::optional<PoleShape> shape;  ///< nullopt: try both, keep the lower cost
  bool require_push = true;      ///< no push detected -> the poles are not identified
};

/// The joint problem (besides FeedbackOptions).
struct JointOptions {
  JointTargets targets;          ///< empty: zmp_cmd if logged, else zmp, else com
  int zmp_lag = 1;               ///< measured-ZMP target: ticks from command to measurement
  ZmpSource zmp_source = ZmpSource::Auto;
  double shooting = 0.5;         ///< closed loop: restart the COG from the log every so many s (0: never)
};

struct FitOptions {
  CommonOptions common;
  LpfOptions lpf;                ///< lpf only
  FeedbackOptions feedback;      ///< poles and joint
  JointOptions joint;            ///< joint only
};

}  // namespace gaitkit::fit
