#pragma once
// gait-fit's three identification problems (Ceres, autodiff through residuals.h):
//
//   lpf    g_LPF of (25) (and optionally a pure delay) from the raw F_ext (24) rebuilt
//          from the logged sensors and a logged filtered estimate (F_ext, else p_dis).
//   poles  the feedback poles from x_dis, xdot_dis, p_dis and the commanded ZMP: the
//          gains (6)-(9) (ERRATA E1 sign) by equation error, reported as poles.
//   joint  output error: estimator + feedback (+ LIPM) simulated from the logged sensors,
//          (g_LPF, poles) fitted so that the simulated ZMP command / COG matches the log.
//
// Several logs share the parameters. Every sample is its own residual block with the
// robust loss (Huber or Cauchy, scale in units of the residual's robust standard
// deviation). Fits run in two stages: (1) plain least squares from several starts (the
// cost is multimodal in the joint problem; the best start wins), (2) the residuals of
// each channel normalised by their robust scale (1.4826 MAD after stage 1) and refitted
// with the robust loss. Standard deviations come from ceres::Covariance, scaled by the
// residual variance 2 cost / (N - P) (the weights are estimates, not known noise), mapped
// to the physical parameters by the delta method.
//
// Identifiability: a parameter is reported as not identified (no number) when
//   - the data has no excitation: no push (the poles, and everything in the joint
//     problem) or a flat raw F_ext (the cut-off);
//   - the Jacobian is rank deficient (the covariance is singular), naming the parameter
//     that spans the null space;
//   - its relative standard deviation exceeds FitOptions::max_relative_std.
#include <complex>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gaitkit/fit/log.h"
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

struct FitOptions {
  Loss loss;
  LpfTarget lpf_target = LpfTarget::Auto;
  bool fit_delay = false;        ///< lpf: scan a pure delay 0..max_delay
  double max_delay = 0.05;       ///< s
  JointTargets joint_targets;    ///< empty: zmp_cmd if logged, else zmp, else com
  int zmp_lag = 1;               ///< joint, measured-ZMP target: ticks from command to measurement
  ZmpSource zmp_source = ZmpSource::Auto;
  /// Gains of the poles: sampled-data (Ackermann on the ZOH model, gait-sim) or the
  /// continuous formula (9).
  bool sampled_gains = true;
  /// The logged ZMP command is p_ideal + pd before the tick's update pd += u dt
  /// (gait-sim); false: after it.
  bool cmd_before_update = true;
  double shooting = 0.5;         ///< joint closed loop: restart the COG from the log every so many s (0: never)
  std::optional<PoleShape> shape;  ///< nullopt: try both, keep the lower cost
  bool require_push = true;      ///< poles/joint: no push detected -> not identified
  double push_threshold = 0;     ///< N; 0: automatic (8 robust sigma of the 50 ms mean, >= 1 N)
  double flat_force = 0.01;      ///< N: raw F_ext RMS below this is "flat" (no excitation)
  double max_relative_std = 0.5;
  int max_iterations = 100;
  double window_begin = -INFINITY, window_end = INFINITY;  ///< fitted time window, s
  std::function<void(const std::string&)> progress;  ///< long fits report here (may be empty)
};

struct Estimate {
  std::string name;      ///< "lpf_cutoff_radps", "pole1", "pole_pair_re", "delay_s", ...
  double value = 0, std = 0;
  bool identifiable = false;
};

struct Pole {
  double re = 0, im = 0, std_re = 0, std_im = 0;
};

struct ResidualChannel {
  std::string name;  ///< "fext_x", "u_x", "zmp_cmd_x", "com_x", ...
  std::string unit;  ///< "n", "mps", "m"
};

struct LogReport {
  std::string source;
  std::size_t samples = 0, fitted_samples = 0;
  double duration = 0, dt = 0;
  bool push_detected = false;
  std::optional<std::array<double, 2>> push_window;  ///< s
  double push_peak = 0, push_threshold = 0;           ///< N (or m for a p_dis-only log)
  std::vector<double> residual_rms;                   ///< per channel, units of the channel
  std::vector<double> residual_scale;                 ///< robust sigma per channel (weights)
  double omega = 0;                                   ///< omega the gains use
  std::string model_source;                           ///< where M, g, heights came from
  // the curves, for the residual CSV
  std::vector<double> t;                              ///< fitted samples
  std::vector<double> measured, fitted;               ///< t.size() x channels
};

struct FitResult {
  ProblemKind problem = ProblemKind::Lpf;
  std::vector<ResidualChannel> channels;
  std::vector<LogReport> logs;
  std::vector<Estimate> parameters;    ///< physical parameters, in correlation order
  std::optional<double> lpf_cutoff, lpf_cutoff_std;  ///< set when fitted and identified
  std::optional<int> delay_samples;    ///< lpf with fit_delay
  double delay_dt = 0;
  bool delay_identifiable = false;
  std::vector<Pole> poles;             ///< sorted by real part (empty for lpf)
  bool poles_identifiable = false;
  PoleShape shape = PoleShape::Real;
  std::array<double, 3> gains{};       ///< for the first log's omega
  std::vector<std::string> correlation_names;
  Eigen::MatrixXd correlation;         ///< of the identified parameters
  double cost = 0;                     ///< final (stage 2, robust, normalised) cost
  int iterations = 0, total_iterations = 0;
  bool converged = false;
  std::string termination, message;
  std::size_t residuals = 0;
  double sigma_scale = 1;              ///< sqrt(2 cost / (N - P)) applied to the covariance
  double residual_autocorrelation = 0; ///< lag-1, over all channels and logs
  double std_inflation = 1;            ///< AR(1) correction applied to the stds (1: none)
  std::vector<double> start_costs;     ///< stage-1 cost of every start
  std::vector<std::string> notes;      ///< why something is not identified, assumptions
  Loss loss;
  std::string joint_mode;              ///< "replay" or "closed-loop"
};

/// Fits one problem to the logs (InputError for unusable logs, naming row and column).
FitResult fit(ProblemKind problem, const std::vector<Log>& logs, const FitOptions& opt);

// ----- building blocks, exposed for the tests ----------------------------------------

/// Per-log constants: M, g, per-tick LIPM height and omega, omega of the gains.
struct LogContext {
  double mass = 0, gravity = 9.81, omega_nominal = 0;
  std::vector<double> height, omega, dt;  ///< per tick; dt[k] = t_k - t_{k-1}, dt[0] nominal
  std::string source;                     ///< "walk + robot", "robot only"
};
LogContext log_context(const Log& log, const std::string& who);

/// The raw F_ext (24), ERRATA E10, rebuilt from the logged sensors (n x 3).
std::vector<double> raw_external_force(const Log& log, const LogContext& ctx, const std::string& who);
/// The measured ZMP (n x 2) from the ankle wrenches (Kajita et al. Sec. 3.3), counting only
/// the feet the walk's plan has on the ground (an unloaded foot only adds sensor noise
/// times its lever arm). The foot positions are the walk's (not valid after re-planning).
std::vector<double> measured_zmp(const Log& log, const LogContext& ctx, const std::string& who);

struct PushDetection {
  bool detected = false;
  double peak = 0, threshold = 0;
  std::optional<std::array<double, 2>> window;
};
/// A push in a horizontal force-like series (n x stride, the first two components):
/// the 50 ms moving mean minus the median exceeds threshold (auto: max(floor, 8 robust
/// sigma of the moving mean)).
PushDetection detect_push(const std::vector<double>& t, const std::vector<double>& series, int stride,
                          double threshold, double floor);

JointModel make_joint_model(const Log& log, const LogContext& ctx, const JointTargets& targets,
                            const std::vector<double>& raw, const FitOptions& opt = {});
/// Poles -> gains of a controller running at period dt (see residuals.h).
GainModel make_gain_model(double omega, double dt, bool sampled);

/// Physical poles of theta (sorted by real part, then imaginary part).
std::vector<Pole> poles_from_theta(const double* theta, PoleShape shape);
/// theta of poles (real triple or one conjugate pair + a real pole, all negative real parts).
std::array<double, 3> theta_from_poles(const std::vector<std::complex<double>>& p, PoleShape& shape);

}  // namespace gaitkit::fit
