#pragma once
// What a fit of gait-fit reports: the estimates and their identifiability, the poles and
// gains, the per-log report (extent, push, residual curves) and the solver's summary.
#include <array>
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "gaitkit/fit/options.h"

namespace gaitkit::fit {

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
  /// Per parameter (theta order): block-bootstrap std / model-based std (AR(1)-inflated);
  /// the reported std is the larger. Empty: no bootstrap (singular problem).
  std::vector<double> block_bootstrap_ratio;
  double block_bootstrap_s = 0;        ///< its block length, s
  /// Per parameter (theta order): the profile likelihood's std / model-based std (NaN: not
  /// profiled); the reported std is the largest of the three. Empty: not computed.
  std::vector<double> profile_ratio;
  std::vector<double> profile_sigmas;  ///< the profile points, in model-based stds
  /// Per parameter: the split-window test's distance between the estimates of the push
  /// response and of the rest, in combined standard deviations (empty: not tested).
  std::vector<double> window_split_z;
  /// The number of bootstrap blocks the information comes from, (sum w_b)^2 / sum w_b^2
  /// with w_b = tr(H^-1 H_b) (0: not computed).
  double effective_blocks = 0;
  /// Several logs: the between-log chi2 of the linearised per-log estimates, its degrees
  /// of freedom (0: not tested) and the scale factor applied to the stds (>= 1).
  double consistency_chi2 = 0, consistency_scale = 1;
  int consistency_dof = 0;
  std::vector<double> start_costs;     ///< stage-1 cost of every start
  std::vector<std::string> notes;      ///< why something is not identified, assumptions
  std::vector<std::string> warnings;   ///< what the user must know (also in notes): gait-fit prints them on stderr
  Loss loss;
  std::string joint_mode;              ///< "replay" or "closed-loop"
};

}  // namespace gaitkit::fit
