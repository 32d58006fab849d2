#pragma once
// gait-fit's three identification problems (Ceres, autodiff through residuals.h), one file
// each (lpf.cpp, poles.cpp, joint.cpp) on the engine of engine.h:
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
//   - its relative standard deviation exceeds CommonOptions::max_relative_std;
//   - the model does not explain the data (engine.cpp, check_adequacy): strongly coloured
//     residuals, estimates that depend on the fitted window, logs that disagree.
// The reported std is the larger of the model-based one and a linearised block bootstrap's,
// scaled up when several logs scatter more than their precisions allow.
#include <string>
#include <vector>

#include "gaitkit/fit/log.h"
#include "gaitkit/fit/options.h"
#include "gaitkit/fit/pole_parameters.h"
#include "gaitkit/fit/residuals.h"
#include "gaitkit/fit/result.h"
#include "gaitkit/fit/signals.h"

namespace gaitkit::fit {

/// Fits one problem to the logs (InputError for unusable logs, naming row and column),
/// with the options of that problem (FitOptions::common and the problem's blocks).
FitResult fit(ProblemKind problem, const std::vector<Log>& logs, const FitOptions& opt);

/// The problems one by one, with exactly the options each uses.
FitResult fit_lpf(const std::vector<Log>& logs, const CommonOptions& common, const LpfOptions& opt);
FitResult fit_poles(const std::vector<Log>& logs, const CommonOptions& common, const FeedbackOptions& opt);
FitResult fit_joint(const std::vector<Log>& logs, const CommonOptions& common, const FeedbackOptions& feedback,
                    const JointOptions& opt);

/// The joint problem's model of a whole log (for the tests): targets as given (empty:
/// the default of the log), the options of opt.feedback and opt.joint.
JointModel make_joint_model(const Log& log, const LogContext& ctx, const JointTargets& targets,
                            const std::vector<double>& raw, const FitOptions& opt = {});

}  // namespace gaitkit::fit
