#pragma once
// The Ceres engine of gait-fit's problems (internal to lib/gaitkit/fit: it needs Ceres,
// which gaitkit links privately). One log's model is a trajectory (all its predictions
// computed in one pass, cached with the Jacobian); every sample is its own residual block,
// so that the robust loss acts per sample. A problem fills a Setup (trajectories, starts,
// bounds, the ParameterLayout of theta) and runs
//   run_stages  stage 1: plain least squares from the best starts (by plain cost);
//               stage 2: residuals normalised by their robust scale, robust loss;
//   finish      estimates, covariance (scaled, AR(1)-corrected), identifiability.
#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "gaitkit/fit/options.h"
#include "gaitkit/fit/pole_parameters.h"
#include "gaitkit/fit/residuals.h"
#include "gaitkit/fit/result.h"
#include "gaitkit/fit/signals.h"
#include "gaitkit/io/error.h"

namespace gaitkit::fit {

template <int P>
using JetP = ceres::Jet<double, P>;

template <int P>
class Traj {
 public:
  virtual ~Traj() = default;
  virtual std::size_t size() const = 0;
  virtual void predict(const double* th, double* out) const = 0;
  virtual void predict(const JetP<P>* th, JetP<P>* out) const = 0;

  std::vector<double> meas, weight;
  std::vector<int> channel;  ///< channel of each residual (0..channels-1)
  int channels = 1;
  std::size_t log_index = 0;

  /// Makes the cache hold the model at th (with the Jacobian when asked). False when the
  /// model is not finite there.
  bool ensure(const double* th, bool need_jac) const {
    std::lock_guard<std::mutex> lock(mu_);
    const bool same = valid_ && std::equal(th, th + P, key_.begin());
    if (same && (has_jac_ || !need_jac)) return ok_;
    std::copy(th, th + P, key_.begin());
    valid_ = true;
    const std::size_t n = size();
    val_.resize(n);
    ok_ = true;
    if (need_jac) {
      std::array<JetP<P>, P> tj;
      for (int p = 0; p < P; ++p) tj[p] = JetP<P>(th[p], p);
      jets_.resize(n);
      predict(tj.data(), jets_.data());
      jac_.resize(n * P);
      for (std::size_t i = 0; i < n; ++i) {
        val_[i] = jets_[i].a;
        for (int p = 0; p < P; ++p) jac_[i * P + p] = jets_[i].v[p];
        if (!std::isfinite(val_[i]) || !jets_[i].v.allFinite()) ok_ = false;
      }
      has_jac_ = true;
    } else {
      predict(th, val_.data());
      for (std::size_t i = 0; i < n; ++i)
        if (!std::isfinite(val_[i])) ok_ = false;
      has_jac_ = false;
    }
    return ok_;
  }
  void invalidate() {
    std::lock_guard<std::mutex> lock(mu_);
    valid_ = false;
  }
  double value(std::size_t i) const { return val_[i]; }
  const double* jac(std::size_t i) const { return &jac_[i * P]; }

 private:
  mutable std::mutex mu_;
  mutable std::array<double, P> key_{};
  mutable bool valid_ = false, has_jac_ = false, ok_ = false;
  mutable std::vector<double> val_, jac_;
  mutable std::vector<JetP<P>> jets_;
};

/// A trajectory of a model of residuals.h (the model's pole shape can be switched).
template <int P, class Model>
class ShapedTraj final : public Traj<P> {
 public:
  explicit ShapedTraj(Model m) : model(std::move(m)) {}
  std::size_t size() const override { return model.size(); }
  void predict(const double* th, double* out) const override { model.predict(th, out); }
  void predict(const JetP<P>* th, JetP<P>* out) const override { model.predict(th, out); }
  Model model;
};

template <int P>
class SampleCost final : public ceres::SizedCostFunction<1, P> {
 public:
  SampleCost(const Traj<P>* t, std::size_t i) : t_(t), i_(i) {}
  bool Evaluate(double const* const* params, double* r, double** J) const override {
    const bool need = J != nullptr && J[0] != nullptr;
    if (!t_->ensure(params[0], need)) return false;
    const double w = t_->weight[i_];
    r[0] = (t_->value(i_) - t_->meas[i_]) * w;
    if (need) {
      const double* g = t_->jac(i_);
      for (int p = 0; p < P; ++p) J[0][p] = g[p] * w;
    }
    return true;
  }

 private:
  const Traj<P>* t_;
  std::size_t i_;
};

template <int P>
using Trajs = std::vector<std::unique_ptr<Traj<P>>>;

/// Which slots of theta are what, and whether the data excites them (a slot that is not
/// excited is reported as not identified).
struct ParameterLayout {
  std::optional<int> lpf;    ///< slot of theta_g = log g_LPF
  std::optional<int> poles;  ///< first of the three pole slots (their shape: the fit's)
  bool lpf_excited = false, poles_excited = false;
  GainModel gain;            ///< the poles -> the reported gains (the first log's model)
  bool excited(int slot) const { return lpf && slot == *lpf ? lpf_excited : poles_excited; }
};

template <int P>
struct Start {
  std::array<double, P> theta{};
  PoleShape shape = PoleShape::Real;
};

/// Starts of theta: `base` with the three slots from `first` set from each pole start.
template <int P>
std::vector<Start<P>> with_poles(const std::array<double, P>& base, int first, const std::vector<PoleStart>& poles) {
  std::vector<Start<P>> out;
  for (const PoleStart& ps : poles) {
    Start<P> s{base, ps.shape};
    for (int i = 0; i < 3; ++i) s.theta[std::size_t(first + i)] = ps.theta[std::size_t(i)];
    out.push_back(s);
  }
  return out;
}

struct Bounds {
  std::vector<double> lo, hi;
};

template <int P>
struct Setup {
  Trajs<P> trajs;
  std::vector<std::vector<double>> times;  ///< per log: time of each prediction row
  std::vector<Start<P>> starts;
  Bounds bounds;
  std::size_t max_starts = 3;  ///< LM runs from the best starts by plain cost
  std::function<void(PoleShape)> set_shape;  ///< switches every model's pole shape (empty: no poles)
  ParameterLayout layout;
  /// Known symmetries of the cost: from stage 1's best, the starts of the other basins
  /// it may hide (each is refined and the lower cost wins); empty: none.
  std::function<std::vector<Start<P>>(const Start<P>&)> mirror;
};

/// Adds one log's model with its measured values (`channels` interleaved per row) and the
/// time of each row; the log index is the trajectory's.
template <int P, class Model>
void add_trajectory(Setup<P>& s, Model m, std::vector<double> meas, int channels, std::vector<double> times) {
  auto t = std::make_unique<ShapedTraj<P, Model>>(std::move(m));
  t->weight.assign(meas.size(), 1.0);
  t->channels = channels;
  t->channel.resize(meas.size());
  for (std::size_t j = 0; j < meas.size(); ++j) t->channel[j] = int(j % std::size_t(channels));
  t->meas = std::move(meas);
  t->log_index = s.trajs.size();
  s.trajs.push_back(std::move(t));
  s.times.push_back(std::move(times));
}

/// set_shape for a setup whose trajectories are all ShapedTraj<P, Model>.
template <int P, class Model>
void shape_all_as(Setup<P>& s) {
  s.set_shape = [&s](PoleShape sh) {
    for (auto& t : s.trajs) {
      auto* m = static_cast<ShapedTraj<P, Model>*>(t.get());
      m->model.shape = sh;
      m->invalidate();
    }
  };
}

// ----- solving ---------------------------------------------------------------------------

class Progress : public ceres::IterationCallback {
 public:
  Progress(const CommonOptions& o, std::string what) : opt_(o), what_(std::move(what)) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override;

 private:
  const CommonOptions& opt_;
  std::string what_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

std::unique_ptr<ceres::LossFunction> make_loss(const Loss& l);
ceres::Solver::Options solver_options(const CommonOptions& opt);
int iterations_of(const ceres::Solver::Summary& s);
bool converged(const ceres::Solver::Summary& s);

template <int P>
struct Solved {
  // heap storage: the Problem keeps the address of the parameter block
  std::unique_ptr<std::array<double, P>> storage = std::make_unique<std::array<double, P>>();
  std::array<double, P>& theta() { return *storage; }
  ceres::Solver::Summary summary;
  std::unique_ptr<ceres::Problem> problem;  // kept for the covariance
  std::unique_ptr<ceres::LossFunction> loss;
  std::size_t residuals = 0;
};

template <int P>
Solved<P> solve(const Trajs<P>& trajs, const std::array<double, P>& start, const Bounds& b, const Loss& loss,
                const CommonOptions& opt, const std::string& what) {
  Solved<P> s;
  s.theta() = start;
  s.loss = make_loss(loss);
  ceres::Problem::Options po;
  po.loss_function_ownership = ceres::DO_NOT_TAKE_OWNERSHIP;
  po.disable_all_safety_checks = true;
  s.problem = std::make_unique<ceres::Problem>(po);
  for (const auto& t : trajs)
    for (std::size_t i = 0; i < t->size(); ++i)
      s.problem->AddResidualBlock(new SampleCost<P>(t.get(), i), s.loss.get(), s.theta().data());
  s.residuals = std::size_t(s.problem->NumResiduals());
  for (int p = 0; p < P; ++p) {
    s.problem->SetParameterLowerBound(s.theta().data(), p, b.lo[std::size_t(p)]);
    s.problem->SetParameterUpperBound(s.theta().data(), p, b.hi[std::size_t(p)]);
    s.theta()[std::size_t(p)] = std::clamp(s.theta()[std::size_t(p)], b.lo[std::size_t(p)], b.hi[std::size_t(p)]);
  }
  ceres::Solver::Options so = solver_options(opt);
  Progress cb(opt, what);
  so.callbacks.push_back(&cb);
  ceres::Solve(so, s.problem.get(), &s.summary);
  return s;
}

template <int P>
double plain_cost(const Trajs<P>& trajs, const double* th) {
  double c = 0;
  for (const auto& t : trajs) {
    std::vector<double> pred(t->size());
    t->predict(th, pred.data());
    for (std::size_t i = 0; i < pred.size(); ++i) {
      const double r = (pred[i] - t->meas[i]) * t->weight[i];
      c += r * r;
    }
  }
  return std::isfinite(c) ? 0.5 * c : INFINITY;
}

/// Per channel of one trajectory's residuals (pred - meas): the values by channel.
template <int P>
std::vector<std::vector<double>> by_channel(const Traj<P>& t, const std::vector<double>& values) {
  std::vector<std::vector<double>> out(std::size_t(t.channels));
  for (std::size_t i = 0; i < values.size(); ++i) out[std::size_t(t.channel[i])].push_back(values[i]);
  return out;
}

/// Robust scale of each channel's residuals (see engine.cpp).
std::vector<double> robust_scales(const std::vector<std::vector<double>>& residuals,
                                  const std::vector<std::vector<double>>& measured);

/// Robust scale per (log, channel) of the residuals at th; weights 1 / scale.
template <int P>
void reweight(Trajs<P>& trajs, const double* th, std::vector<LogReport>& reports) {
  for (auto& t : trajs) {
    std::vector<double> pred(t->size());
    t->predict(th, pred.data());
    std::vector<double> res(pred.size());
    for (std::size_t i = 0; i < pred.size(); ++i) res[i] = pred[i] - t->meas[i];
    const std::vector<double> scale = robust_scales(by_channel<P>(*t, res), by_channel<P>(*t, t->meas));
    for (std::size_t i = 0; i < pred.size(); ++i) t->weight[i] = 1.0 / scale[std::size_t(t->channel[i])];
    reports[t->log_index].residual_scale = scale;
  }
}

/// Stage-1 weights: 1 / RMS of the measured channel (scale-free plain least squares).
template <int P>
void signal_weights(Trajs<P>& trajs) {
  for (auto& t : trajs) {
    std::vector<double> ss(std::size_t(t->channels), 0.0);
    std::vector<std::size_t> cnt(std::size_t(t->channels), 0);
    for (std::size_t i = 0; i < t->size(); ++i) {
      ss[std::size_t(t->channel[i])] += t->meas[i] * t->meas[i];
      ++cnt[std::size_t(t->channel[i])];
    }
    for (std::size_t i = 0; i < t->size(); ++i) {
      const std::size_t c = std::size_t(t->channel[i]);
      const double rms = std::sqrt(ss[c] / double(std::max<std::size_t>(1, cnt[c])));
      t->weight[i] = rms > 0 ? 1.0 / rms : 1.0;
    }
  }
}

// Real poles in theta are unordered: sort (theta, with its covariance rows) so that
// pole1 <= pole2 <= pole3, i.e. theta descending.
template <int P>
void canonical(std::array<double, P>& th, PoleShape shape, const ParameterLayout& layout) {
  if (!layout.poles || shape != PoleShape::Real) return;
  const std::size_t first = std::size_t(*layout.poles);
  std::sort(th.begin() + long(first), th.begin() + long(first + 3), std::greater<double>());
}

template <int P>
struct Outcome {
  Solved<P> final;
  PoleShape shape = PoleShape::Real;
  std::vector<double> start_costs;
  int total_iterations = 0;
  double stage1_cost = 0;
};

template <int P>
Outcome<P> run_stages(Setup<P>& s, const CommonOptions& opt, std::vector<LogReport>& reports, const std::string& what) {
  Outcome<P> out;
  signal_weights<P>(s.trajs);
  // stage 1: plain least squares from the best starts
  std::vector<std::pair<double, std::size_t>> ranked;
  for (std::size_t i = 0; i < s.starts.size(); ++i) {
    if (s.set_shape) s.set_shape(s.starts[i].shape);
    std::array<double, P> th = s.starts[i].theta;
    for (int p = 0; p < P; ++p) th[std::size_t(p)] = std::clamp(th[std::size_t(p)], s.bounds.lo[std::size_t(p)], s.bounds.hi[std::size_t(p)]);
    s.starts[i].theta = th;
    ranked.push_back({plain_cost<P>(s.trajs, th.data()), i});
  }
  std::stable_sort(ranked.begin(), ranked.end());
  double best = INFINITY;
  Start<P> best_start;
  // one stage-1 run from st; the best usable one is kept
  auto refine = [&](const Start<P>& st, const std::string& label) {
    if (s.set_shape) s.set_shape(st.shape);
    Solved<P> sol = solve<P>(s.trajs, st.theta, s.bounds, Loss{LossKind::Trivial, 1}, opt, label);
    out.total_iterations += iterations_of(sol.summary);
    out.start_costs.push_back(sol.summary.final_cost);
    if (sol.summary.IsSolutionUsable() && sol.summary.final_cost < best) {
      best = sol.summary.final_cost;
      best_start.theta = sol.theta();
      best_start.shape = st.shape;
    }
  };
  const std::size_t runs = std::min(s.max_starts, ranked.size());
  for (std::size_t r = 0; r < runs; ++r) {
    if (!std::isfinite(ranked[r].first)) continue;
    std::ostringstream w;
    w << what << " stage 1, start " << r + 1 << "/" << runs;
    refine(s.starts[ranked[r].second], w.str());
  }
  if (!std::isfinite(best)) throw NumericalError(what + ": no start gave a finite cost (the model diverges)");
  if (s.mirror) {
    const Start<P> found = best_start;
    for (const Start<P>& st : s.mirror(found)) refine(st, what + " stage 1, mirrored start");
  }
  out.stage1_cost = best;
  out.shape = best_start.shape;
  if (s.set_shape) s.set_shape(out.shape);
  canonical<P>(best_start.theta, out.shape, s.layout);
  // stage 2: residuals normalised by their robust scale, robust loss
  reweight<P>(s.trajs, best_start.theta.data(), reports);
  out.final = solve<P>(s.trajs, best_start.theta, s.bounds, opt.loss, opt, what + " stage 2 (" + to_string(opt.loss) + ")");
  out.total_iterations += iterations_of(out.final.summary);
  canonical<P>(out.final.theta(), out.shape, s.layout);
  return out;
}

// ----- covariance and identifiability -----------------------------------------------------

struct CovarianceOut {
  bool ok = false;
  Eigen::MatrixXd cov;                 ///< theta, scaled by s^2
  Eigen::MatrixXd block;               ///< theta: the block bootstrap's (empty: none)
  double block_s = 0;                  ///< the bootstrap's block length
  struct Block {
    Eigen::VectorXd score;              ///< J_b^T r_b
    Eigen::MatrixXd jtj;                ///< J_b^T J_b
    std::size_t log = 0;
    double t = 0;                       ///< time of its first sample
  };
  std::vector<Block> blocks;           ///< the bootstrap's blocks (for the window check)
  std::vector<bool> null_param;        ///< parameters spanning a (near) null space
  double sigma_scale = 1;
  /// The profile likelihood's std of each theta (NaN: not computed), see profile_stds.
  Eigen::VectorXd profile;
  /// A profile point with a lower cost than the fit's: another, better minimum (note).
  std::vector<bool> profile_lower;
};

/// The solved problem's Jacobian (robustified, weighted) as J^T J (P x P) and, for the
/// block bootstrap, the score J_b^T r_b of every block of `block_rows[t]` consecutive rows
/// of each trajectory t (rows in the order the residual blocks were added: trajectory by
/// trajectory, sample by sample).
template <int P>
struct NormalEquations {
  Eigen::Matrix<double, P, P> jtj = Eigen::Matrix<double, P, P>::Zero();
  std::vector<Eigen::Matrix<double, P, 1>> block_scores;
  std::vector<Eigen::Matrix<double, P, P>> block_jtj;
  std::vector<std::size_t> block_log;   ///< log index of each block
  std::vector<double> block_t;          ///< time of each block's first row
};
template <int P>
NormalEquations<P> normal_equations(Solved<P>& s, const Trajs<P>& trajs, const std::vector<std::vector<double>>& times,
                                     const std::vector<std::size_t>& block_rows) {
  ceres::CRSMatrix crs;
  ceres::Problem::EvaluateOptions eo;
  double cost = 0;
  std::vector<double> r;
  s.problem->Evaluate(eo, &cost, &r, nullptr, &crs);
  NormalEquations<P> ne;
  std::size_t row = 0;
  for (std::size_t t = 0; t < trajs.size(); ++t) {
    const std::size_t rows = trajs[t]->size(), L = std::max<std::size_t>(1, block_rows[t]);
    for (std::size_t i = 0; i < rows; ++i, ++row) {
      Eigen::Matrix<double, P, 1> j = Eigen::Matrix<double, P, 1>::Zero();
      for (int k = crs.rows[row]; k < crs.rows[row + 1]; ++k) j(crs.cols[std::size_t(k)]) = crs.values[std::size_t(k)];
      ne.jtj += j * j.transpose();
      if (i % L == 0) {
        ne.block_scores.push_back(Eigen::Matrix<double, P, 1>::Zero());
        ne.block_jtj.push_back(Eigen::Matrix<double, P, P>::Zero());
        ne.block_log.push_back(trajs[t]->log_index);
        const std::size_t sample = i / std::size_t(trajs[t]->channels);
        ne.block_t.push_back(sample < times[t].size() ? times[t][sample] : NAN);
      }
      ne.block_scores.back() += j * r[row];
      ne.block_jtj.back() += j * j.transpose();
    }
  }
  return ne;
}

/// The block bootstrap of the estimate, linearised: resampling whole blocks of residuals
/// (with replacement) and taking the Gauss-Newton step from the estimate gives
/// delta = H^-1 sum_b s_b (s_b = J_b^T r_b the block's score, H = J^T J), whose covariance
/// over the resamplings is H^-1 (sum_b s_b s_b^T) H^-1 (the block sandwich). Blocks long
/// against the residuals' correlation keep what coloured residuals carry; no refit needed.
template <int P>
Eigen::MatrixXd block_bootstrap_covariance(const NormalEquations<P>& ne) {
  Eigen::Matrix<double, P, P> S = Eigen::Matrix<double, P, P>::Zero();
  for (const auto& b : ne.block_scores) S += b * b.transpose();
  const Eigen::Matrix<double, P, P> Hi = ne.jtj.inverse();
  return Hi * S * Hi;
}

/// Marks the parameters spanning a (near) null space of the column-normalised J^T J,
/// with a note naming them; true when there is one.
template <int P>
bool find_null_space(const Eigen::Matrix<double, P, P>& jtj, const std::vector<std::string>& names,
                     CovarianceOut& out, std::vector<std::string>& notes) {
  Eigen::Matrix<double, P, 1> d = jtj.diagonal().cwiseSqrt();
  bool any_null = false;
  for (int p = 0; p < P; ++p)
    if (!(d(p) > 0) || !std::isfinite(d(p))) {
      out.null_param[std::size_t(p)] = true;
      any_null = true;
      notes.push_back(names[std::size_t(p)] + ": the residuals do not depend on it (zero Jacobian column)");
    }
  if (any_null) return true;
  const Eigen::Matrix<double, P, P> nrm = d.cwiseInverse().asDiagonal() * jtj * d.cwiseInverse().asDiagonal();
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, P, P>> es(nrm);
  const double lmax = es.eigenvalues().maxCoeff();
  for (int e = 0; e < P; ++e) {
    if (es.eigenvalues()(e) > 1e-12 * lmax) continue;
    any_null = true;
    std::ostringstream o;
    o << "singular covariance: the data only constrains a combination of";
    for (int p = 0; p < P; ++p)
      if (std::abs(es.eigenvectors()(p, e)) > 0.2) {
        out.null_param[std::size_t(p)] = true;
        o << " " << names[std::size_t(p)];
      }
    notes.push_back(o.str());
  }
  return any_null;
}

/// The profile likelihood of each parameter, where the linearisation may not be trusted
/// (a curved valley of the cost: g_LPF against the fastest pole, README "Uncertainty").
/// Parameter p is held at theta_p + h, h = +-k sigma_p (k in kProfileSigmas, sigma from
/// `cov`), the others refitted (same weights and robust loss, from their linearised
/// conditional optimum theta + h C e_p / C_pp); the rise of the cost in units of the
/// covariance, D = 2 (cost_h - cost) / s^2, is k^2 for a quadratic cost. The profile's std
/// is the largest |h| / sqrt(D) over the points: the std of the quadratic through each.
/// A point with D < -1 is a lower minimum (profile_lower). Not computed for data the model
/// reproduces to rounding. s.theta() is restored.
inline constexpr double kProfileSigmas[] = {3.0};

template <int P>
void profile_stds(Solved<P>& s, const Trajs<P>& trajs, const Eigen::MatrixXd& cov, double sigma_scale,
                  const CommonOptions& opt, CovarianceOut& out) {
  out.profile = Eigen::VectorXd::Constant(P, NAN);
  out.profile_lower.assign(P, false);
  const std::array<double, P> best = s.theta();
  const double cost0 = s.summary.final_cost, s2 = sigma_scale * sigma_scale;
  if (!(s2 > 0) || !std::isfinite(cost0)) return;
  // data the model reproduces to rounding (a replay of a logged deterministic signal): the
  // cost's rise over a few 1e-13 is rounding, nothing to profile
  double signal = 0;
  for (const auto& t : trajs)
    for (std::size_t i = 0; i < t->size(); ++i) signal += (t->meas[i] * t->weight[i]) * (t->meas[i] * t->weight[i]);
  if (!(2 * cost0 > 1e-18 * signal)) return;
  ceres::Solver::Options so = solver_options(opt);
  so.max_num_iterations = std::min(so.max_num_iterations, 50);
  // D needs the cost to ~1e-6 of itself (D ~ 9 against 2 cost / s^2 ~ N, thousands)
  so.function_tolerance = 1e-8;
  so.parameter_tolerance = 1e-6;
  so.gradient_tolerance = 1e-10;
  so.callbacks.clear();
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  for (int p = 0; p < P; ++p) {
    const double sd = std::sqrt(cov(p, p));
    if (!(sd > 0) || !std::isfinite(sd)) continue;
    double worst = 0;
    for (double k : kProfileSigmas)
      for (double sign : {-1.0, 1.0}) {
        const double h = sign * k * sd;
        std::array<double, P>& th = s.theta();
        for (int q = 0; q < P; ++q) th[std::size_t(q)] = best[std::size_t(q)] + h * cov(q, p) / cov(p, p);
        bool inside = true;
        for (int q = 0; q < P; ++q) {
          const double lo = s.problem->GetParameterLowerBound(th.data(), q), hi = s.problem->GetParameterUpperBound(th.data(), q);
          if (q == p && !(th[std::size_t(q)] >= lo && th[std::size_t(q)] <= hi)) inside = false;
          th[std::size_t(q)] = std::clamp(th[std::size_t(q)], lo, hi);
        }
        if (!inside) continue;  // beyond the parameter's bounds: that side is not profiled
        double cost = INFINITY;
        if (P == 1) {
          if (!s.problem->Evaluate(ceres::Problem::EvaluateOptions(), &cost, nullptr, nullptr, nullptr)) cost = INFINITY;
        } else {
          s.problem->SetManifold(th.data(), new ceres::SubsetManifold(P, {p}));
          ceres::Solver::Summary sum;
          ceres::Solve(so, s.problem.get(), &sum);
          if (sum.IsSolutionUsable()) cost = sum.final_cost;
          s.problem->SetManifold(th.data(), nullptr);
        }
        if (!std::isfinite(cost)) continue;
        const double D = 2 * (cost - cost0) / s2;
        if (D < -1) out.profile_lower[std::size_t(p)] = true;  // lower by more than a std's worth
        if (D > 0) worst = std::max(worst, std::abs(h) / std::sqrt(D));
      }
    if (worst > 0) out.profile(p) = worst;
  }
  s.theta() = best;
}

/// Block length of the block bootstrap, s (see README: longer than the residuals' correlation).
inline constexpr double kBootstrapBlock = 0.2;

template <int P>
CovarianceOut covariance(Solved<P>& s, const Setup<P>& setup, const std::vector<std::string>& names,
                         const CommonOptions& opt, std::vector<std::string>& notes) {
  CovarianceOut out;
  out.null_param.assign(P, false);
  const double N = double(s.residuals);
  out.sigma_scale = N > P ? std::sqrt(2 * s.summary.final_cost / (N - P)) : NAN;
  std::vector<std::size_t> block_rows;
  for (std::size_t t = 0; t < setup.trajs.size(); ++t) {
    const auto& tm = setup.times[t];
    const double dt = tm.size() > 1 ? (tm.back() - tm.front()) / double(tm.size() - 1) : 1.0;
    block_rows.push_back(std::size_t(std::max(1.0, std::round(kBootstrapBlock / dt))) * std::size_t(setup.trajs[t]->channels));
  }
  const NormalEquations<P> ne = normal_equations<P>(s, setup.trajs, setup.times, block_rows);
  // Jacobian rank: eigen-analysis of the column-normalised J^T J (names the parameter)
  const bool any_null = find_null_space<P>(ne.jtj, names, out, notes);
  if (!any_null) {
    out.block = block_bootstrap_covariance<P>(ne);
    out.block_s = kBootstrapBlock;
    if (!out.block.allFinite()) out.block.resize(0, 0);
    for (std::size_t b = 0; b < ne.block_scores.size(); ++b)
      out.blocks.push_back({ne.block_scores[b], ne.block_jtj[b], ne.block_log[b], ne.block_t[b]});
  }
  ceres::Covariance::Options co;
  co.algorithm_type = ceres::DENSE_SVD;
  co.min_reciprocal_condition_number = 1e-300;  // identifiability is judged on the normalised J^T J above
  co.null_space_rank = 0;
  co.num_threads = 1;
  ceres::Covariance cov(co);
  std::vector<std::pair<const double*, const double*>> blocks{{s.theta().data(), s.theta().data()}};
  if (!any_null && cov.Compute(blocks, s.problem.get())) {
    Eigen::Matrix<double, P, P, Eigen::RowMajor> c;
    cov.GetCovarianceBlock(s.theta().data(), s.theta().data(), c.data());
    out.cov = c * (out.sigma_scale * out.sigma_scale);
    out.ok = out.cov.allFinite();
    if (out.ok) profile_stds<P>(s, setup.trajs, out.cov, out.sigma_scale, opt, out);
  }
  if (!out.ok && !any_null) {
    notes.push_back("singular covariance (ceres::Covariance failed): no parameter is reported as identified");
    std::fill(out.null_param.begin(), out.null_param.end(), true);
  }
  return out;
}

/// The fitted curves and the residual RMS per channel of every log.
template <int P>
void fill_curves(const Trajs<P>& trajs, const double* th, std::vector<LogReport>& reports,
                 const std::vector<std::vector<double>>& times) {
  for (const auto& t : trajs) {
    LogReport& r = reports[t->log_index];
    std::vector<double> pred(t->size());
    t->predict(th, pred.data());
    r.t = times[t->log_index];
    r.measured = t->meas;
    r.fitted = pred;
    std::vector<double> ss(std::size_t(t->channels), 0.0);
    std::vector<std::size_t> cnt(std::size_t(t->channels), 0);
    for (std::size_t i = 0; i < pred.size(); ++i) {
      const double e = pred[i] - t->meas[i];
      ss[std::size_t(t->channel[i])] += e * e;
      ++cnt[std::size_t(t->channel[i])];
    }
    r.residual_rms.resize(std::size_t(t->channels));
    for (int c = 0; c < t->channels; ++c)
      r.residual_rms[std::size_t(c)] = std::sqrt(ss[std::size_t(c)] / double(std::max<std::size_t>(1, cnt[std::size_t(c)])));
    r.fitted_samples = r.t.size();
  }
}

/// The solver's summary into the result.
void fill_summary(FitResult& res, const ceres::Solver::Summary& final, std::size_t residuals, PoleShape shape,
                  const std::vector<double>& start_costs, int total_iterations);
/// The estimates of theta (layout, shape) with the covariance: values, standard
/// deviations (delta method, AR(1)-inflated when the residuals are coloured),
/// identifiability, the poles and gains, the correlations.
void fill_estimates(FitResult& res, const double* theta, int P, PoleShape shape, const ParameterLayout& layout,
                    CovarianceOut& cov, const CommonOptions& opt);
/// Names of the physical parameters of theta (for the null-space notes).
std::vector<std::string> parameter_names(const ParameterLayout& layout, int P, PoleShape shape);

/// Fills the result from a solved problem: estimates, covariance, identifiability.
template <int P>
void finish(FitResult& res, Outcome<P>& o, const Setup<P>& s, const CommonOptions& opt) {
  const auto& th = o.final.theta();
  fill_summary(res, o.final.summary, o.final.residuals, o.shape, o.start_costs, o.total_iterations);
  fill_curves<P>(s.trajs, th.data(), res.logs, s.times);
  CovarianceOut cov = covariance<P>(o.final, s, parameter_names(s.layout, P, o.shape), opt, res.notes);
  fill_estimates(res, th.data(), P, o.shape, s.layout, cov, opt);
}

}  // namespace gaitkit::fit
