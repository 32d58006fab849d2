#include "gaitkit/fit/engine.h"

#include <Eigen/LU>
#include <Eigen/QR>

namespace gaitkit::fit {

ceres::CallbackReturnType Progress::operator()(const ceres::IterationSummary& s) {
  if (opt_.progress) {
    const auto now = std::chrono::steady_clock::now();
    if (now - last_ > std::chrono::milliseconds(500)) {
      last_ = now;
      std::ostringstream o;
      o << what_ << ": iteration " << s.iteration << ", cost " << s.cost;
      opt_.progress(o.str());
    }
  }
  return ceres::SOLVER_CONTINUE;
}

std::unique_ptr<ceres::LossFunction> make_loss(const Loss& l) {
  switch (l.kind) {
    case LossKind::Huber: return std::make_unique<ceres::HuberLoss>(l.scale);
    case LossKind::Cauchy: return std::make_unique<ceres::CauchyLoss>(l.scale);
    default: return nullptr;
  }
}

ceres::Solver::Options solver_options(const CommonOptions& opt) {
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = opt.max_iterations;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  return so;
}

int iterations_of(const ceres::Solver::Summary& s) { return s.num_successful_steps + s.num_unsuccessful_steps; }

bool converged(const ceres::Solver::Summary& s) {
  return s.termination_type == ceres::CONVERGENCE || s.termination_type == ceres::USER_SUCCESS;
}

// 1.4826 MAD of the residuals; the RMS for (nearly) exact data, the measured RMS (or 1)
// when even that vanishes.
std::vector<double> robust_scales(const std::vector<std::vector<double>>& residuals,
                                  const std::vector<std::vector<double>>& measured) {
  std::vector<double> scale(residuals.size(), 1.0);
  for (std::size_t c = 0; c < residuals.size(); ++c) {
    const auto& r = residuals[c];
    double rms_m = 0, rms_r = 0;
    for (double v : measured[c]) rms_m += v * v;
    for (double v : r) rms_r += v * v;
    rms_m = std::sqrt(rms_m / double(std::max<std::size_t>(1, r.size())));
    rms_r = std::sqrt(rms_r / double(std::max<std::size_t>(1, r.size())));
    double s = mad_sigma(r);
    if (!(s > 1e-9 * rms_m)) s = std::max(rms_r, 1e-9 * rms_m);  // (nearly) exact data
    if (!(s > 0)) s = rms_m > 0 ? rms_m : 1.0;
    scale[c] = s;
  }
  return scale;
}

void fill_summary(FitResult& res, const ceres::Solver::Summary& final, std::size_t residuals, PoleShape shape,
                  const std::vector<double>& start_costs, int total_iterations) {
  res.shape = shape;
  res.cost = final.final_cost;
  res.iterations = iterations_of(final);
  res.total_iterations = total_iterations;
  res.converged = converged(final);
  res.termination = ceres::TerminationTypeToString(final.termination_type);
  res.message = final.message;
  res.residuals = residuals;
  res.start_costs = start_costs;
}

namespace {

/// Physical parameters of theta: names, values, d value / d theta (all are +-exp(theta)).
struct Phys {
  std::vector<std::string> names;
  std::vector<double> value, deriv;
};

/// By slot of theta (layout); values NaN without theta (names only).
Phys physical(const ParameterLayout& layout, int P, const double* th, PoleShape shape) {
  Phys ph;
  ph.names.resize(std::size_t(P));
  ph.value.assign(std::size_t(P), NAN);
  ph.deriv.assign(std::size_t(P), NAN);
  auto set = [&](int slot, std::string name, double value) {
    ph.names[std::size_t(slot)] = std::move(name);
    ph.value[std::size_t(slot)] = ph.deriv[std::size_t(slot)] = value;
  };
  auto e = [&](int slot) { return th ? std::exp(th[slot]) : NAN; };
  if (layout.lpf) set(*layout.lpf, "lpf_cutoff_radps", e(*layout.lpf));
  if (!layout.poles) return ph;
  const int p = *layout.poles;
  if (shape == PoleShape::Real) {
    // theta is sorted descending (canonical): pole1 is the most negative
    for (int i = 0; i < 3; ++i) set(p + i, "pole" + std::to_string(i + 1), -e(p + i));
  } else {
    set(p, "pole_pair_re", -e(p));
    set(p + 1, "pole_pair_im", e(p + 1));
    set(p + 2, "pole_real", -e(p + 2));
  }
  return ph;
}

// Autocorrelated residuals (model error or noise integrated by the model) carry fewer
// independent samples than N: AR(1) correction of the covariance, (1 + rho) / (1 - rho),
// when the lag-1 autocorrelation of the residuals is clearly not white (rho > 0.2).
void correct_for_autocorrelation(FitResult& res, CovarianceOut& cov) {
  double num = 0, den = 0;
  const std::size_t C = res.channels.size();
  for (const auto& l : res.logs)
    for (std::size_t c = 0; c < C && C > 0; ++c)
      for (std::size_t k = 0; k < l.t.size(); ++k) {
        const double e = l.fitted[k * C + c] - l.measured[k * C + c];
        den += e * e;
        if (k > 0) num += e * (l.fitted[(k - 1) * C + c] - l.measured[(k - 1) * C + c]);
      }
  res.residual_autocorrelation = den > 0 ? num / den : 0;
  if (res.residual_autocorrelation > 0.2 && cov.ok) {
    const double rho = std::min(res.residual_autocorrelation, 0.9999);
    res.std_inflation = std::sqrt((1 + rho) / (1 - rho));
    cov.cov *= (1 + rho) / (1 - rho);
    std::ostringstream n;
    n << "residuals are autocorrelated (lag-1 " << rho << "): standard deviations inflated by "
      << res.std_inflation << " (AR(1) effective sample size); a strongly coloured residual means the model "
      << "does not explain the data, treat the estimates with care";
    res.notes.push_back(n.str());
  }
}

// The reported covariance: the model-based one (AR(1)-inflated) or the block bootstrap's,
// whichever has the larger variance, parameter by parameter (each variance is an honest
// bound only where its assumption holds: white or AR(1) residuals, or blocks longer than
// the residuals' correlation; the larger never claims more than the data carry). The
// correlations follow the chosen variances.
void use_block_bootstrap(FitResult& res, CovarianceOut& cov) {
  if (cov.block.size() == 0) return;
  const long n = cov.cov.rows();
  Eigen::VectorXd scale(n);
  res.block_bootstrap_ratio.assign(std::size_t(n), NAN);
  for (long p = 0; p < n; ++p) {
    const double m = cov.cov(p, p), b = cov.block(p, p);
    res.block_bootstrap_ratio[std::size_t(p)] = m > 0 ? std::sqrt(b / m) : NAN;
    scale(p) = b > m ? std::sqrt(b / m) : 1.0;
  }
  res.block_bootstrap_s = cov.block_s;
  cov.cov = scale.asDiagonal() * cov.cov * scale.asDiagonal();
}

// The profile likelihood (profile_stds, engine.h): where the cost's valley is flatter or
// curved against its quadratic approximation, the std of the quadratic through the
// profile points is larger than the model-based one; the reported std is the larger
// (after the block bootstrap's). res.profile_ratio: profile std / model-based std.
void use_profile(FitResult& res, CovarianceOut& cov, const std::vector<double>& model_sd) {
  if (cov.profile.size() == 0) return;
  const long n = cov.cov.rows();
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(n);
  res.profile_ratio.assign(std::size_t(n), NAN);
  res.profile_sigmas.assign(std::begin(kProfileSigmas), std::end(kProfileSigmas));
  for (long p = 0; p < n; ++p) {
    const double prof = cov.profile(p), now = std::sqrt(cov.cov(p, p)), m = model_sd[std::size_t(p)];
    if (!std::isfinite(prof)) continue;
    if (m > 0) res.profile_ratio[std::size_t(p)] = prof / m;
    if (prof > now) scale(p) = prof / now;
  }
  cov.cov = scale.asDiagonal() * cov.cov * scale.asDiagonal();
}

// Model adequacy (README: "Never a confident wrong value"). A model that explains the
// data leaves white residuals (the measurement noise) and gives the same parameters from
// any part of the data.
//   whiteness  lag-1 autocorrelation of the residuals above kWhitenessLimit: nothing is
//              reported (an AR(1) inflation is no remedy for a residual that is mostly
//              misfit);
//   window     the samples of each log are split at kSplitAfterPush s after its push: the
//              push response and the rest. The estimates of each part, linearised about
//              the fit (one Gauss-Newton step on its blocks, theta_X = theta - H_X^-1 g_X),
//              and their variances (the larger of the model-based and the block bootstrap's)
//              must agree within kWindowSigmas combined standard deviations.
constexpr double kWhitenessLimit = 0.8;
constexpr double kMaxConsistencyScale = 3.0;

// The model reproduces the data to rounding (e.g. a replay of a logged deterministic
// signal): residual RMS below 1e-9 of the measured RMS in every channel of every log.
bool exact_fit(const FitResult& res) {
  const std::size_t C = res.channels.size();
  for (const auto& l : res.logs)
    for (std::size_t c = 0; c < C && c < l.residual_rms.size(); ++c) {
      double ss = 0;
      std::size_t cnt = 0;
      for (std::size_t k = c; k < l.measured.size(); k += C) ss += l.measured[k] * l.measured[k], ++cnt;
      const double rms = std::sqrt(ss / double(std::max<std::size_t>(1, cnt)));
      if (!(l.residual_rms[c] <= 1e-9 * rms)) return false;
    }
  return true;
}


// Consistency between logs (several logs sharing the parameters): each log's estimate,
// linearised about the joint fit (theta_i = theta - H_i^-1 g_i over its blocks), against
// its own precision, chi2 = sum_i g_i^T H_i^+ g_i / s^2 with sum_i rank(H_i) - P degrees
// of freedom. Logs that scatter more than their precisions allow make the joint estimate
// less precise than the model says: its covariance is scaled by the Birge ratio
// chi2 / dof when above 1 (the scale factor of the Particle Data Group for inconsistent
// measurements); above kMaxConsistencyScale^2 the logs disagree and nothing is reported
// (check_adequacy).
void between_log_consistency(FitResult& res, CovarianceOut& cov) {
  if (res.logs.size() < 2 || cov.blocks.empty() || exact_fit(res)) return;
  const long P = cov.cov.rows();
  std::vector<Eigen::MatrixXd> H(res.logs.size(), Eigen::MatrixXd::Zero(P, P));
  std::vector<Eigen::VectorXd> g(res.logs.size(), Eigen::VectorXd::Zero(P));
  for (const auto& b : cov.blocks) H[b.log] += b.jtj, g[b.log] += b.score;
  const double s2 = res.sigma_scale * res.sigma_scale;
  double chi2 = 0;
  long dof = -P;
  for (std::size_t i = 0; i < H.size(); ++i) {
    Eigen::CompleteOrthogonalDecomposition<Eigen::MatrixXd> cod(H[i]);
    cod.setThreshold(1e-10);
    dof += cod.rank();
    chi2 += g[i].dot(cod.solve(g[i])) / s2;
  }
  if (dof < 1 || !std::isfinite(chi2)) return;
  res.consistency_chi2 = chi2;
  res.consistency_dof = int(dof);
  const double ratio = chi2 / double(dof);
  res.consistency_scale = std::sqrt(std::max(1.0, ratio));
  if (ratio > 1) {
    cov.cov *= ratio;
    std::ostringstream o;
    o << "the logs scatter more than their precisions allow (between-log chi2 " << chi2 << " with " << dof
      << " degrees of freedom): standard deviations scaled by " << res.consistency_scale;
    res.notes.push_back(o.str());
  }
}
constexpr double kSplitAfterPush = 0.5;
constexpr double kWindowSigmas = 4.0;

void check_adequacy(FitResult& res, const CovarianceOut& cov, const Phys& ph, std::vector<bool>& ident) {
  const std::size_t n = ident.size();
  if (exact_fit(res)) return;  // rounding noise: neither white nor informative, nothing to test
  if (res.residual_autocorrelation > kWhitenessLimit) {
    std::ostringstream o;
    o << "the model does not explain the data: the residuals are strongly coloured (lag-1 autocorrelation "
      << res.residual_autocorrelation << " > " << kWhitenessLimit << "): no parameter is reported";
    res.notes.push_back(o.str());
    std::fill(ident.begin(), ident.end(), false);
    return;
  }
  if (res.consistency_scale > kMaxConsistencyScale) {
    std::ostringstream o;
    o << "the logs disagree (between-log scale factor " << res.consistency_scale << " > " << kMaxConsistencyScale
      << "): the model does not explain them all with one set of parameters, no parameter is reported";
    res.notes.push_back(o.str());
    std::fill(ident.begin(), ident.end(), false);
    return;
  }
  if (cov.blocks.empty()) return;
  const long P = long(n);
  {  // how many blocks carry the information: leverage of block b, w_b = tr(H^-1 H_b)
    Eigen::MatrixXd H = Eigen::MatrixXd::Zero(P, P);
    for (const auto& b : cov.blocks) H += b.jtj;
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(H);
    if (lu.isInvertible()) {
      const Eigen::MatrixXd Hi = lu.inverse();
      double sw = 0, sw2 = 0;
      for (const auto& b : cov.blocks) {
        const double w = (Hi * b.jtj).trace();
        sw += w, sw2 += w * w;
      }
      res.effective_blocks = sw2 > 0 ? sw * sw / sw2 : 0;
    }
  }
  struct Part {
    Eigen::MatrixXd H, S;
    Eigen::VectorXd g;
    std::size_t blocks = 0;
  };
  Part part[2];
  for (auto& q : part) q = {Eigen::MatrixXd::Zero(P, P), Eigen::MatrixXd::Zero(P, P), Eigen::VectorXd::Zero(P), 0};
  for (const auto& b : cov.blocks) {
    const auto& w = res.logs[b.log].push_window;
    const int k = w && b.t >= (*w)[1] + kSplitAfterPush ? 1 : 0;
    part[k].H += b.jtj;
    part[k].g += b.score;
    part[k].S += b.score * b.score.transpose();
    ++part[k].blocks;
  }
  if (part[1].blocks == 0 || part[0].blocks == 0) return;
  const double s2 = res.sigma_scale * res.sigma_scale * res.std_inflation * res.std_inflation;
  Eigen::VectorXd d[2], var[2];
  for (int k = 0; k < 2; ++k) {
    const Eigen::FullPivLU<Eigen::MatrixXd> lu(part[k].H);
    if (!lu.isInvertible()) return;  // a part alone does not identify theta: no test
    const Eigen::MatrixXd Hi = lu.inverse();
    d[k] = -Hi * part[k].g;
    const Eigen::MatrixXd sand = Hi * part[k].S * Hi;
    var[k] = (s2 * Hi.diagonal()).cwiseMax(sand.diagonal());
  }
  res.window_split_z.assign(n, NAN);
  for (std::size_t p = 0; p < n; ++p) {
    const double z = std::abs(d[0](long(p)) - d[1](long(p))) / std::sqrt(var[0](long(p)) + var[1](long(p)));
    res.window_split_z[p] = z;
    if (!(z <= kWindowSigmas) && ident[p]) {
      std::ostringstream o;
      o << ph.names[p] << ": not reported: the estimate depends on the fitted window (the push response up to "
        << kSplitAfterPush << " s after the push and the rest of the logs give estimates " << z
        << " standard deviations apart): the model does not explain the data";
      res.notes.push_back(o.str());
      ident[p] = false;
    }
  }
}

void fill_poles(FitResult& res, const double* pt, PoleShape shape, const ParameterLayout& layout,
                const std::vector<double>& sd, const std::vector<bool>& ident) {
  const std::size_t po = std::size_t(*layout.poles);
  std::array<double, 3> re, im;
  poles_of_theta(pt, shape, re, im);
  res.poles.clear();
  if (shape == PoleShape::Real) {
    for (std::size_t i = 0; i < 3; ++i) res.poles.push_back({re[i], 0, sd[po + i], 0});
  } else {
    res.poles.push_back({re[0], -std::abs(im[0]), sd[po], sd[po + 1]});
    res.poles.push_back({re[0], std::abs(im[0]), sd[po], sd[po + 1]});
    res.poles.push_back({re[2], 0, sd[po + 2], 0});
  }
  std::stable_sort(res.poles.begin(), res.poles.end(),
                   [](const Pole& a, const Pole& b) { return a.re != b.re ? a.re < b.re : a.im < b.im; });
  res.poles_identifiable = true;
  for (std::size_t i = 0; i < 3; ++i) res.poles_identifiable = res.poles_identifiable && ident[po + i];
  res.gains = layout.gain.gains(pt, shape);
}

// correlation of the identified parameters
void fill_correlation(FitResult& res, const Phys& ph, const CovarianceOut& cov, const std::vector<bool>& ident) {
  std::vector<int> idx;
  for (std::size_t p = 0; p < ident.size(); ++p)
    if (ident[p]) idx.push_back(int(p));
  if (!cov.ok) return;
  res.correlation.resize(long(idx.size()), long(idx.size()));
  for (std::size_t a = 0; a < idx.size(); ++a) {
    res.correlation_names.push_back(ph.names[std::size_t(idx[a])]);
    for (std::size_t b = 0; b < idx.size(); ++b) {
      const int i = idx[a], j = idx[b];
      const double sgn = (ph.deriv[std::size_t(i)] < 0) != (ph.deriv[std::size_t(j)] < 0) ? -1.0 : 1.0;
      res.correlation(long(a), long(b)) = sgn * cov.cov(i, j) / std::sqrt(cov.cov(i, i) * cov.cov(j, j));
    }
  }
}

}  // namespace

std::vector<std::string> parameter_names(const ParameterLayout& layout, int P, PoleShape shape) {
  return physical(layout, P, nullptr, shape).names;
}

void fill_estimates(FitResult& res, const double* th, int P, PoleShape shape, const ParameterLayout& layout,
                    CovarianceOut& cov, const CommonOptions& opt) {
  const Phys ph = physical(layout, P, th, shape);
  res.sigma_scale = cov.sigma_scale;
  correct_for_autocorrelation(res, cov);
  const std::size_t n = std::size_t(P);
  std::vector<double> sd(n, NAN);
  if (cov.ok) {
    std::vector<double> model_sd(n);
    for (std::size_t p = 0; p < n; ++p) model_sd[p] = std::sqrt(cov.cov(long(p), long(p)));
    use_block_bootstrap(res, cov);
    use_profile(res, cov, model_sd);
    between_log_consistency(res, cov);
    for (std::size_t p = 0; p < n; ++p) sd[p] = std::abs(ph.deriv[p]) * std::sqrt(cov.cov(long(p), long(p)));
  }
  std::vector<bool> ident(n, true);
  for (std::size_t p = 0; p < n; ++p) {
    const bool excited = layout.excited(int(p));
    if (!excited) ident[p] = false;
    if (!cov.ok || cov.null_param[p]) ident[p] = false;
    if (cov.ok && p < cov.profile_lower.size() && cov.profile_lower[p]) {
      res.notes.push_back(ph.names[p] + ": its profile reaches a lower cost than the fit's minimum (another minimum): not reported");
      ident[p] = false;
    }
    if (cov.ok && !(sd[p] <= opt.max_relative_std * std::abs(ph.value[p]))) {
      if (ident[p] || excited) {
        std::ostringstream o;
        o << ph.names[p] << ": standard deviation " << sd[p] << " exceeds " << opt.max_relative_std * 100
          << " % of the value " << ph.value[p];
        res.notes.push_back(o.str());
      }
      ident[p] = false;
    }
  }
  if (cov.ok) check_adequacy(res, cov, ph, ident);
  for (std::size_t p = 0; p < n; ++p) res.parameters.push_back({ph.names[p], ph.value[p], sd[p], ident[p]});
  if (layout.lpf) {
    res.lpf_cutoff = ph.value[std::size_t(*layout.lpf)];
    res.lpf_cutoff_std = sd[std::size_t(*layout.lpf)];
  }
  if (layout.poles) fill_poles(res, th + *layout.poles, shape, layout, sd, ident);
  fill_correlation(res, ph, cov, ident);
}

}  // namespace gaitkit::fit
