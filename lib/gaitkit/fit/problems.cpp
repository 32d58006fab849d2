#include "gaitkit/fit/problems.h"

#include <ceres/ceres.h>

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <mutex>
#include <numeric>
#include <sstream>

#include "gaitkit/control/feedback.h"
#include "gaitkit/io/error.h"
#include "gaitkit/plan/plan.h"

namespace gaitkit::fit {

const char* to_string(ProblemKind p) {
  switch (p) {
    case ProblemKind::Lpf: return "lpf";
    case ProblemKind::Poles: return "poles";
    default: return "joint";
  }
}

ProblemKind problem_from_string(const std::string& s) {
  if (s == "lpf") return ProblemKind::Lpf;
  if (s == "poles") return ProblemKind::Poles;
  if (s == "joint") return ProblemKind::Joint;
  throw InputError("problem: expected lpf, poles or joint, got '" + s + "'");
}

Loss loss_from_string(const std::string& s) {
  Loss l;
  std::string name = s;
  std::optional<double> scale;
  if (const auto c = s.find(':'); c != std::string::npos) {
    name = s.substr(0, c);
    try {
      std::size_t used = 0;
      const double v = std::stod(s.substr(c + 1), &used);
      if (used != s.size() - c - 1 || !(v > 0) || !std::isfinite(v)) throw std::invalid_argument("");
      scale = v;
    } catch (const std::exception&) {
      throw InputError("--loss: expected a positive scale after ':', got '" + s.substr(c + 1) + "'");
    }
  }
  if (name == "huber") l = {LossKind::Huber, scale.value_or(1.345)};
  else if (name == "cauchy") l = {LossKind::Cauchy, scale.value_or(2.385)};
  else if (name == "none" || name == "trivial" || name == "l2") l = {LossKind::Trivial, 1.0};
  else throw InputError("--loss: expected huber[:scale], cauchy[:scale] or none, got '" + s + "'");
  return l;
}

std::string to_string(const Loss& l) {
  switch (l.kind) {
    case LossKind::Huber: return "huber";
    case LossKind::Cauchy: return "cauchy";
    default: return "none";
  }
}

JointTargets targets_from_string(const std::string& s) {
  JointTargets t;
  if (s.empty() || s == "auto") return t;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item == "zmp_cmd") t.zmp_cmd = true;
    else if (item == "zmp") t.zmp = true;
    else if (item == "com") t.com = true;
    else throw InputError("--target: expected auto or a comma list of zmp_cmd, zmp, com; got '" + item + "'");
  }
  if (t.zmp_cmd && t.zmp) throw InputError("--target: zmp_cmd and zmp both predict the ZMP command: choose one");
  return t;
}

// =======================================================================================
// Per-log constants and signals
// =======================================================================================

LogContext log_context(const Log& log, const std::string& who) {
  if (!log.robot)
    throw InputError(log.source + ": no robot model: give --robot (no sidecar " + log.source +
                     ".meta.json with a robot); needed by " + who + " for the mass");
  LogContext c;
  c.mass = log.robot->mass;
  const std::size_t n = log.rows;
  const auto& t = log[Sig::time];
  c.dt.resize(n);
  const double nominal = (t[n - 1] - t[0]) / double(n - 1);
  bool uniform = true;
  for (std::size_t k = 1; k < n; ++k) {
    c.dt[k] = t[k] - t[k - 1];
    if (std::abs(c.dt[k] - nominal) > 1e-6 * nominal) uniform = false;
  }
  if (uniform) std::fill(c.dt.begin(), c.dt.end(), nominal);
  c.dt[0] = uniform ? nominal : c.dt[1];
  c.height.resize(n);
  c.omega.resize(n);
  if (log.walk) {
    const plan::Plan p = plan::plan_analytic(*log.walk);
    c.gravity = log.walk->gravity;
    c.omega_nominal = p.segments().front().spec.omega;
    for (std::size_t k = 0; k < n; ++k) {
      const auto& seg = p.segments()[p.segment_at(std::clamp(t[k], p.t_begin(), p.t_end()))];
      c.height[k] = seg.spec.height;
      c.omega[k] = seg.spec.omega;
    }
    c.source = "robot (" + log.robot_source + ") + walk (" + log.walk_source + ")";
  } else {
    c.gravity = log.robot->gravity;
    const double h = log.robot->com_height;
    c.omega_nominal = std::sqrt(c.gravity / h);
    std::fill(c.height.begin(), c.height.end(), h);
    std::fill(c.omega.begin(), c.omega.end(), c.omega_nominal);
    c.source = "robot (" + log.robot_source + ") only: constant COG height, no walk";
  }
  return c;
}

std::vector<double> raw_external_force(const Log& log, const LogContext& ctx, const std::string& who) {
  const Sig need[9] = {Sig::rf_fx, Sig::rf_fy, Sig::rf_fz, Sig::lf_fx, Sig::lf_fy,
                       Sig::lf_fz, Sig::imu_ax, Sig::imu_ay, Sig::imu_az};
  std::array<const std::vector<double>*, 9> s{};
  for (int i = 0; i < 9; ++i) s[i] = &log.require(need[i], who + " (raw F_ext (24) from the sensors)");
  std::vector<double> u(3 * log.rows);
  const double gz[3] = {0, 0, ctx.gravity};
  for (std::size_t k = 0; k < log.rows; ++k)
    for (int c = 0; c < 3; ++c)  // (24), ERRATA E10: M (xdd_B + g) - F_R - F_L, same operation order as the estimator
      u[3 * k + c] = ctx.mass * ((*s[6 + c])[k] + gz[c]) - (*s[c])[k] - (*s[3 + c])[k];
  return u;
}

std::vector<double> measured_zmp(const Log& log, const LogContext& ctx, const std::string& who) {
  if (!log.walk || !log.robot)
    throw InputError(log.source + ": the measured ZMP from the wrenches needs the walk (foot positions): give --walk or a "
                     "sidecar, or map the measured ZMP columns (signals zmp_x, zmp_y) and use --zmp-source log");
  const Sig need[10] = {Sig::rf_fx, Sig::rf_fy, Sig::rf_fz, Sig::rf_tx, Sig::rf_ty,
                        Sig::lf_fx, Sig::lf_fy, Sig::lf_fz, Sig::lf_tx, Sig::lf_ty};
  std::array<const std::vector<double>*, 10> w{};
  for (int i = 0; i < 10; ++i) w[std::size_t(i)] = &log.require(need[i], who + " (the measured ZMP from the ankle wrenches)");
  const plan::Footsteps& walk = *log.walk;
  const plan::Plan p = plan::plan_analytic(walk);
  const robot::Robot& r = *log.robot;
  double d[2];  // sensor height above the sole, right/left
  for (int sd = 0; sd < 2; ++sd) {
    const robot::Side side = sd == 0 ? robot::Side::Right : robot::Side::Left;
    const robot::FtSensor* ft = r.ft_sensor(side);
    d[sd] = ft ? ft->height : r.foot(side).ankle_height();
  }
  const auto& t = log[Sig::time];
  const std::size_t n_steps = walk.steps.size();
  std::vector<double> z(2 * log.rows);
  (void)ctx;
  for (std::size_t k = 0; k < log.rows; ++k) {
    const std::size_t si = p.segment_at(std::clamp(t[k], p.t_begin(), p.t_end()));
    const plan::Segment& seg = p.segments()[si];
    std::vector<int> feet;  // the feet on the ground, as the plan has them
    switch (seg.spec.phase) {
      case plan::Phase::SS: feet = {seg.spec.step}; break;
      case plan::Phase::DS: feet = {seg.spec.step - 1, seg.spec.step}; break;
      default: feet = si == 0 ? std::vector<int>{0, 1} : std::vector<int>{int(n_steps) - 2, int(n_steps) - 1};
    }
    const double sole_z = seg.spec.zmp_start.z();
    double sx = 0, sy = 0, fz_sum = 0;
    for (int f : feet) {
      const plan::Step& st = walk.steps[std::size_t(f)];
      const int sd = st.side == plan::Side::Left ? 1 : 0;
      const int o = 5 * sd;
      const double fx = (*w[std::size_t(o)])[k], fy = (*w[std::size_t(o + 1)])[k], fz = (*w[std::size_t(o + 2)])[k];
      const double tx = (*w[std::size_t(o + 3)])[k], ty = (*w[std::size_t(o + 4)])[k];
      if (!(fz > 1e-6)) continue;
      const double h = st.position.z() + d[sd] - sole_z;
      sx += (-ty - fx * h) + st.position.x() * fz;  // Kajita et al. Sec. 3.3, weighted by f_z
      sy += (tx - fy * h) + st.position.y() * fz;
      fz_sum += fz;
    }
    if (fz_sum > 0) {
      z[2 * k] = sx / fz_sum, z[2 * k + 1] = sy / fz_sum;
    } else {
      z[2 * k] = k ? z[2 * k - 2] : 0.0, z[2 * k + 1] = k ? z[2 * k - 1] : 0.0;
    }
  }
  return z;
}

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return 0;
  const std::size_t m = v.size() / 2;
  std::nth_element(v.begin(), v.begin() + long(m), v.end());
  return v[m];
}

double mad_sigma(const std::vector<double>& v) {
  const double med = median(v);
  std::vector<double> d(v.size());
  for (std::size_t i = 0; i < v.size(); ++i) d[i] = std::abs(v[i] - med);
  return 1.4826 * median(d);
}

}  // namespace

PushDetection detect_push(const std::vector<double>& t, const std::vector<double>& series, int stride,
                          double threshold, double floor) {
  PushDetection d;
  const std::size_t n = t.size();
  if (n < 3) return d;
  const double dt = (t[n - 1] - t[0]) / double(n - 1);
  const std::size_t W = std::min(n, std::max<std::size_t>(1, std::size_t(std::llround(0.05 / dt))));
  std::vector<double> mag(n, 0.0);  // only where a full window of W samples exists
  for (int c = 0; c < 2; ++c) {
    std::vector<double> x(n);
    for (std::size_t k = 0; k < n; ++k) x[k] = series[std::size_t(stride) * k + std::size_t(c)];
    const double med = median(x);
    std::vector<double> ma(n);
    double acc = 0;
    for (std::size_t k = 0; k < n; ++k) {  // trailing moving mean of W samples
      acc += x[k] - med;
      if (k >= W) acc -= x[k - W] - med;
      ma[k] = acc / double(W);
    }
    for (std::size_t k = W - 1; k < n; ++k) mag[k] = std::max(mag[k], std::abs(ma[k]));
    // robust level of the moving mean: its spread when nothing happens
    const std::vector<double> full(ma.begin() + long(W - 1), ma.end());
    if (threshold <= 0) d.threshold = std::max(d.threshold, 8.0 * mad_sigma(full));
  }
  d.threshold = threshold > 0 ? threshold : std::max(d.threshold, floor);
  for (std::size_t k = 0; k < n; ++k) {
    d.peak = std::max(d.peak, mag[k]);
    if (mag[k] > d.threshold) {
      const double ts = t[k >= W ? k - W + 1 : 0];
      if (!d.window) d.window = std::array<double, 2>{ts, t[k]};
      (*d.window)[1] = t[k];
    }
  }
  d.detected = d.window.has_value();
  return d;
}

std::vector<Pole> poles_from_theta(const double* th, PoleShape shape) {
  std::array<double, 3> re, im;
  poles_of_theta(th, shape, re, im);
  std::vector<Pole> p(3);
  for (int i = 0; i < 3; ++i) p[i].re = re[i], p[i].im = im[i];
  std::sort(p.begin(), p.end(), [](const Pole& a, const Pole& b) { return a.re != b.re ? a.re < b.re : a.im < b.im; });
  return p;
}

std::array<double, 3> theta_from_poles(const std::vector<std::complex<double>>& p, PoleShape& shape) {
  std::vector<std::complex<double>> c, r;
  for (const auto& z : p) (std::abs(z.imag()) > 1e-9 * (1 + std::abs(z)) ? c : r).push_back(z);
  if (c.empty() && r.size() == 3) {
    shape = PoleShape::Real;
    return {std::log(-r[0].real()), std::log(-r[1].real()), std::log(-r[2].real())};
  }
  if (c.size() == 2 && r.size() == 1) {
    shape = PoleShape::Complex;
    return {std::log(-c[0].real()), std::log(std::abs(c[0].imag())), std::log(-r[0].real())};
  }
  throw std::invalid_argument("poles: expected three real poles or a conjugate pair and a real pole");
}

GainModel make_gain_model(double omega, double dt, bool sampled) {
  GainModel g;
  g.sampled = sampled;
  g.omega = omega;
  g.dt = dt;
  Eigen::Matrix3d Phi;
  Eigen::Vector3d G;
  control::open_loop_zoh(omega, dt, Phi, G);
  const Eigen::Matrix3d D = Phi - Eigen::Matrix3d::Identity();
  Eigen::Matrix3d C;
  C << G, D * G, D * D * G;
  Eigen::RowVector3d r = C.transpose().fullPivLu().solve(Eigen::Vector3d(0, 0, 1)).transpose();
  for (int j = 0; j < 4; ++j) {
    for (int i = 0; i < 3; ++i) g.rows[std::size_t(j)][std::size_t(i)] = r(i);
    r = r * D;
  }
  return g;
}

namespace {

// =======================================================================================
// The generic engine: one log's model (all its residuals computed in one pass, cached),
// every sample its own residual block (so the robust loss acts per sample).
// =======================================================================================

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

struct Bounds {
  std::vector<double> lo, hi;
};

class Progress : public ceres::IterationCallback {
 public:
  Progress(const FitOptions& o, std::string what) : opt_(o), what_(std::move(what)) {}
  ceres::CallbackReturnType operator()(const ceres::IterationSummary& s) override {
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

 private:
  const FitOptions& opt_;
  std::string what_;
  std::chrono::steady_clock::time_point last_ = std::chrono::steady_clock::now();
};

std::unique_ptr<ceres::LossFunction> make_loss(const Loss& l) {
  switch (l.kind) {
    case LossKind::Huber: return std::make_unique<ceres::HuberLoss>(l.scale);
    case LossKind::Cauchy: return std::make_unique<ceres::CauchyLoss>(l.scale);
    default: return nullptr;
  }
}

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
                const FitOptions& opt, const std::string& what) {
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
  ceres::Solver::Options so;
  so.linear_solver_type = ceres::DENSE_QR;
  so.max_num_iterations = opt.max_iterations;
  so.function_tolerance = 1e-12;
  so.gradient_tolerance = 1e-14;
  so.parameter_tolerance = 1e-12;
  so.num_threads = 1;
  so.logging_type = ceres::SILENT;
  so.minimizer_progress_to_stdout = false;
  Progress cb(opt, what);
  so.callbacks.push_back(&cb);
  ceres::Solve(so, s.problem.get(), &s.summary);
  return s;
}

int iterations_of(const ceres::Solver::Summary& s) { return s.num_successful_steps + s.num_unsuccessful_steps; }

bool converged(const ceres::Solver::Summary& s) {
  return s.termination_type == ceres::CONVERGENCE || s.termination_type == ceres::USER_SUCCESS;
}

/// Robust scale per (log, channel) of the residuals at th; weights 1 / scale.
template <int P>
void reweight(Trajs<P>& trajs, const double* th, std::vector<LogReport>& reports) {
  for (auto& t : trajs) {
    std::vector<double> pred(t->size());
    t->predict(th, pred.data());
    std::vector<std::vector<double>> res(std::size_t(t->channels)), mv(std::size_t(t->channels));
    for (std::size_t i = 0; i < pred.size(); ++i) {
      res[std::size_t(t->channel[i])].push_back(pred[i] - t->meas[i]);
      mv[std::size_t(t->channel[i])].push_back(t->meas[i]);
    }
    std::vector<double> scale(std::size_t(t->channels), 1.0);
    for (int c = 0; c < t->channels; ++c) {
      const auto& r = res[std::size_t(c)];
      double rms_m = 0, rms_r = 0;
      for (double v : mv[std::size_t(c)]) rms_m += v * v;
      for (double v : r) rms_r += v * v;
      rms_m = std::sqrt(rms_m / double(std::max<std::size_t>(1, r.size())));
      rms_r = std::sqrt(rms_r / double(std::max<std::size_t>(1, r.size())));
      double s = mad_sigma(r);
      if (!(s > 1e-9 * rms_m)) s = std::max(rms_r, 1e-9 * rms_m);  // (nearly) exact data
      if (!(s > 0)) s = rms_m > 0 ? rms_m : 1.0;
      scale[std::size_t(c)] = s;
    }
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

/// Physical parameters of theta: names, values, d value / d theta (all are +-exp(theta)).
struct Phys {
  std::vector<std::string> names;
  std::vector<double> value, deriv;
};

void add_pole_phys(Phys& ph, const double* th, PoleShape shape) {
  if (shape == PoleShape::Real) {
    // theta is sorted descending (sort_real_poles): pole1 is the most negative
    for (int i = 0; i < 3; ++i) {
      ph.names.push_back("pole" + std::to_string(i + 1));
      ph.value.push_back(-std::exp(th[i]));
      ph.deriv.push_back(-std::exp(th[i]));
    }
  } else {
    ph.names.insert(ph.names.end(), {"pole_pair_re", "pole_pair_im", "pole_real"});
    ph.value.insert(ph.value.end(), {-std::exp(th[0]), std::exp(th[1]), -std::exp(th[2])});
    ph.deriv.insert(ph.deriv.end(), {-std::exp(th[0]), std::exp(th[1]), -std::exp(th[2])});
  }
}

// Real poles in theta are unordered: sort (theta, with its covariance rows) so that
// pole1 <= pole2 <= pole3, i.e. theta descending.
template <int P>
void sort_real_poles(std::array<double, P>& th, int first) {
  std::array<double, 3> t{th[std::size_t(first)], th[std::size_t(first + 1)], th[std::size_t(first + 2)]};
  std::sort(t.begin(), t.end(), std::greater<double>());
  for (int i = 0; i < 3; ++i) th[std::size_t(first + i)] = t[std::size_t(i)];
}

struct CovarianceOut {
  bool ok = false;
  Eigen::MatrixXd cov;                 ///< theta, scaled by s^2
  std::vector<bool> null_param;        ///< parameters spanning a (near) null space
  double sigma_scale = 1;
};

template <int P>
CovarianceOut covariance(Solved<P>& s, const std::vector<std::string>& names, std::vector<std::string>& notes) {
  CovarianceOut out;
  out.null_param.assign(P, false);
  const double N = double(s.residuals);
  out.sigma_scale = N > P ? std::sqrt(2 * s.summary.final_cost / (N - P)) : NAN;
  // Jacobian rank: eigen-analysis of the column-normalised J^T J (names the parameter)
  ceres::CRSMatrix crs;
  ceres::Problem::EvaluateOptions eo;
  double cost = 0;
  s.problem->Evaluate(eo, &cost, nullptr, nullptr, &crs);
  Eigen::Matrix<double, P, P> jtj = Eigen::Matrix<double, P, P>::Zero();
  for (int r = 0; r < crs.num_rows; ++r) {
    Eigen::Matrix<double, P, 1> row = Eigen::Matrix<double, P, 1>::Zero();
    for (int k = crs.rows[std::size_t(r)]; k < crs.rows[std::size_t(r) + 1]; ++k)
      row(crs.cols[std::size_t(k)]) = crs.values[std::size_t(k)];
    jtj += row * row.transpose();
  }
  Eigen::Matrix<double, P, 1> d = jtj.diagonal().cwiseSqrt();
  bool any_null = false;
  for (int p = 0; p < P; ++p)
    if (!(d(p) > 0) || !std::isfinite(d(p))) {
      out.null_param[std::size_t(p)] = true;
      any_null = true;
      notes.push_back(names[std::size_t(p)] + ": the residuals do not depend on it (zero Jacobian column)");
    }
  if (!any_null) {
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
  }
  if (!out.ok && !any_null) {
    notes.push_back("singular covariance (ceres::Covariance failed): no parameter is reported as identified");
    std::fill(out.null_param.begin(), out.null_param.end(), true);
  }
  return out;
}

// =======================================================================================
// Problem assembly
// =======================================================================================

struct Window {
  std::size_t begin = 0, end = 0;
};

Window window_of(const Log& log, const FitOptions& opt) {
  const auto& t = log[Sig::time];
  Window w{0, log.rows};
  while (w.begin < log.rows && t[w.begin] < opt.window_begin) ++w.begin;
  while (w.end > w.begin && t[w.end - 1] > opt.window_end) --w.end;
  if (w.end - w.begin < 3)
    throw InputError(log.source + ": fewer than 3 samples in the window [" + std::to_string(opt.window_begin) + ", " +
                     std::to_string(opt.window_end) + "] s");
  return w;
}

std::vector<PdisRow> pdis_rows(const Log& log, const LogContext& ctx, const std::string& who) {
  const auto& icx = log.require(Sig::ideal_com_x, who + " (r = x_B - x_zmp of (26)-(27))");
  const auto& icy = log.require(Sig::ideal_com_y, who + " (r = x_B - x_zmp of (26)-(27))");
  const auto& izx = log.require(Sig::ideal_zmp_x, who + " (r = x_B - x_zmp of (26)-(27))");
  const auto& izy = log.require(Sig::ideal_zmp_y, who + " (r = x_B - x_zmp of (26)-(27))");
  std::vector<PdisRow> r(log.rows);
  for (std::size_t k = 0; k < log.rows; ++k)
    r[k] = PdisRow::make(ctx.height[k], icx[k] - izx[k], icy[k] - izy[k], ctx.mass, ctx.gravity);
  return r;
}

/// Push detection on the best excitation signal of a log.
PushDetection log_push(const Log& log, const LogContext* ctx, const std::vector<double>* raw, const FitOptions& opt,
                       std::string& what) {
  std::vector<double> t(log[Sig::time]);
  if (raw) {
    what = "raw F_ext (24)";
    return detect_push(t, *raw, 3, opt.push_threshold, 1.0);
  }
  if (log.usable(Sig::fext_x) && log.usable(Sig::fext_y)) {
    std::vector<double> s(2 * log.rows);
    for (std::size_t k = 0; k < log.rows; ++k) s[2 * k] = log[Sig::fext_x][k], s[2 * k + 1] = log[Sig::fext_y][k];
    what = "filtered F_ext";
    return detect_push(t, s, 2, opt.push_threshold, 1.0);
  }
  std::vector<double> s(2 * log.rows);
  const auto& px = log[Sig::pdis_x];
  const auto& py = log[Sig::pdis_y];
  double scale = 1;  // N per m of p_dis for a horizontal push: M g / h
  if (ctx) scale = ctx->mass * ctx->gravity / ctx->height[0];
  for (std::size_t k = 0; k < log.rows; ++k) s[2 * k] = px[k] * scale, s[2 * k + 1] = py[k] * scale;
  what = "p_dis (as M g / h p_dis)";
  return detect_push(t, s, 2, opt.push_threshold > 0 ? opt.push_threshold : 0, 1.0);
}

void fill_push(LogReport& r, const PushDetection& p) {
  r.push_detected = p.detected;
  r.push_window = p.window;
  r.push_peak = p.peak;
  r.push_threshold = p.threshold;
}

// The report of one log: its extent, model and the push found in it (the signal is a
// force in N in every case of log_push); a note when there is none.
LogReport log_report(const Log& log, const LogContext& ctx, const std::vector<double>* raw, const FitOptions& opt,
                     std::vector<std::string>& notes, bool& any_push) {
  LogReport r;
  r.source = log.source;
  r.samples = log.rows;
  r.duration = log.t(log.rows - 1) - log.t(0);
  r.dt = ctx.dt[0];
  r.model_source = ctx.source;
  r.omega = ctx.omega_nominal;
  std::string what;
  const PushDetection pd = log_push(log, &ctx, raw, opt, what);
  fill_push(r, pd);
  if (pd.detected) {
    any_push = true;
  } else {
    std::ostringstream n;
    n << log.source << ": no push detected in the " << what << " (peak of the 50 ms mean " << pd.peak
      << " N <= threshold " << pd.threshold << " N)";
    notes.push_back(n.str());
  }
  return r;
}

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

// ---------------------------------------------------------------------------------------
// Shape-switchable trajectories and the two-stage driver
// ---------------------------------------------------------------------------------------

template <int P>
struct Start {
  std::array<double, P> theta{};
  PoleShape shape = PoleShape::Real;
};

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
struct Setup {
  Trajs<P> trajs;
  std::vector<std::vector<double>> times;  ///< per log: time of each prediction row
  std::vector<Start<P>> starts;
  Bounds bounds;
  std::size_t max_starts = 3;  ///< LM runs from the best starts by plain cost
  std::function<void(PoleShape)> set_shape;  ///< switches every model's pole shape
  int pole_offset = -1;                      ///< index of the first pole parameter (-1: none)
};

// set_shape for a setup whose trajectories are all ShapedTraj<P, Model>.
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

template <int P>
struct Outcome {
  Solved<P> final;
  PoleShape shape = PoleShape::Real;
  std::vector<double> start_costs;
  int total_iterations = 0;
  double stage1_cost = 0;
};

template <int P>
void canonical(std::array<double, P>& th, PoleShape shape, int pole_offset) {
  if (pole_offset >= 0 && shape == PoleShape::Real) sort_real_poles<P>(th, pole_offset);
}

template <int P>
Outcome<P> run_stages(Setup<P>& s, const FitOptions& opt, std::vector<LogReport>& reports, const std::string& what) {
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
  const std::size_t runs = std::min(s.max_starts, ranked.size());
  for (std::size_t r = 0; r < runs; ++r) {
    const Start<P>& st = s.starts[ranked[r].second];
    if (!std::isfinite(ranked[r].first)) continue;
    if (s.set_shape) s.set_shape(st.shape);
    std::ostringstream w;
    w << what << " stage 1, start " << r + 1 << "/" << runs;
    Solved<P> sol = solve<P>(s.trajs, st.theta, s.bounds, Loss{LossKind::Trivial, 1}, opt, w.str());
    out.total_iterations += iterations_of(sol.summary);
    out.start_costs.push_back(sol.summary.final_cost);
    if (sol.summary.IsSolutionUsable() && sol.summary.final_cost < best) {
      best = sol.summary.final_cost;
      best_start.theta = sol.theta();
      best_start.shape = st.shape;
    }
  }
  if (!std::isfinite(best)) throw NumericalError(what + ": no start gave a finite cost (the model diverges)");
  out.stage1_cost = best;
  out.shape = best_start.shape;
  if (s.set_shape) s.set_shape(out.shape);
  canonical<P>(best_start.theta, out.shape, s.pole_offset);
  // stage 2: residuals normalised by their robust scale, robust loss
  reweight<P>(s.trajs, best_start.theta.data(), reports);
  out.final = solve<P>(s.trajs, best_start.theta, s.bounds, opt.loss, opt, what + " stage 2 (" + to_string(opt.loss) + ")");
  out.total_iterations += iterations_of(out.final.summary);
  canonical<P>(out.final.theta(), out.shape, s.pole_offset);
  return out;
}

/// Fills the result from a solved problem: estimates, covariance, identifiability.
template <int P>
void finish(FitResult& res, Outcome<P>& o, const Setup<P>& s, bool has_lpf, bool has_poles, bool excited_lpf,
            bool excited_poles, const GainModel& gain0, const FitOptions& opt,
            const std::vector<std::vector<double>>& times) {
  const auto& th = o.final.theta();
  Phys ph;
  if (has_lpf) {
    ph.names.push_back("lpf_cutoff_radps");
    ph.value.push_back(std::exp(th[0]));
    ph.deriv.push_back(std::exp(th[0]));
  }
  const int po = has_lpf ? 1 : 0;
  if (has_poles) add_pole_phys(ph, th.data() + po, o.shape);
  res.shape = o.shape;
  res.cost = o.final.summary.final_cost;
  res.iterations = iterations_of(o.final.summary);
  res.total_iterations = o.total_iterations;
  res.converged = converged(o.final.summary);
  res.termination = ceres::TerminationTypeToString(o.final.summary.termination_type);
  res.message = o.final.summary.message;
  res.residuals = o.final.residuals;
  res.start_costs = o.start_costs;
  fill_curves<P>(s.trajs, th.data(), res.logs, times);

  CovarianceOut cov = covariance<P>(o.final, ph.names, res.notes);
  res.sigma_scale = cov.sigma_scale;
  // Autocorrelated residuals (model error or noise integrated by the model) carry fewer
  // independent samples than N: AR(1) correction of the covariance, (1 + rho) / (1 - rho),
  // when the lag-1 autocorrelation of the residuals is clearly not white (rho > 0.2).
  {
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
  std::vector<double> sd(P, NAN);
  if (cov.ok)
    for (int p = 0; p < P; ++p) sd[std::size_t(p)] = std::abs(ph.deriv[std::size_t(p)]) * std::sqrt(cov.cov(p, p));
  std::vector<bool> ident(P, true);
  for (int p = 0; p < P; ++p) {
    const bool is_lpf = has_lpf && p == 0;
    if (is_lpf ? !excited_lpf : !excited_poles) ident[std::size_t(p)] = false;
    if (!cov.ok || cov.null_param[std::size_t(p)]) ident[std::size_t(p)] = false;
    if (cov.ok && !(sd[std::size_t(p)] <= opt.max_relative_std * std::abs(ph.value[std::size_t(p)]))) {
      if (ident[std::size_t(p)] || (is_lpf ? excited_lpf : excited_poles)) {
        std::ostringstream n;
        n << ph.names[std::size_t(p)] << ": standard deviation " << sd[std::size_t(p)] << " exceeds "
          << opt.max_relative_std * 100 << " % of the value " << ph.value[std::size_t(p)];
        res.notes.push_back(n.str());
      }
      ident[std::size_t(p)] = false;
    }
  }
  for (int p = 0; p < P; ++p)
    res.parameters.push_back({ph.names[std::size_t(p)], ph.value[std::size_t(p)], sd[std::size_t(p)], ident[std::size_t(p)]});
  if (has_lpf) {
    res.lpf_cutoff = ph.value[0];
    res.lpf_cutoff_std = sd[0];
  }
  if (has_poles) {
    const double* pt = th.data() + po;
    std::array<double, 3> re, im;
    poles_of_theta(pt, o.shape, re, im);
    res.poles.clear();
    if (o.shape == PoleShape::Real) {
      for (int i = 0; i < 3; ++i) res.poles.push_back({re[std::size_t(i)], 0, sd[std::size_t(po + i)], 0});
    } else {
      res.poles.push_back({re[0], -std::abs(im[0]), sd[std::size_t(po)], sd[std::size_t(po + 1)]});
      res.poles.push_back({re[0], std::abs(im[0]), sd[std::size_t(po)], sd[std::size_t(po + 1)]});
      res.poles.push_back({re[2], 0, sd[std::size_t(po + 2)], 0});
    }
    std::stable_sort(res.poles.begin(), res.poles.end(),
                     [](const Pole& a, const Pole& b) { return a.re != b.re ? a.re < b.re : a.im < b.im; });
    res.poles_identifiable = true;
    for (int i = 0; i < 3; ++i) res.poles_identifiable = res.poles_identifiable && ident[std::size_t(po + i)];
    const std::array<double, 3> k = gain0.gains(pt, o.shape);
    res.gains = k;
  }
  // correlation of the identified parameters
  std::vector<int> idx;
  for (int p = 0; p < P; ++p)
    if (ident[std::size_t(p)]) idx.push_back(p);
  if (cov.ok) {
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
}

// ---------------------------------------------------------------------------------------
// lpf
// ---------------------------------------------------------------------------------------

struct LpfLogData {
  LogContext ctx;
  std::vector<double> raw;
  LpfModel::Target target;
  std::vector<int> channels;
  std::vector<PdisRow> pdis;
  Window win;
};

LpfModel lpf_model(const Log& log, const LpfLogData& d, int delay) {
  LpfModel m;
  m.target = d.target;
  m.channels = d.channels;
  const std::size_t b = d.win.begin;
  m.n = d.win.end - b;
  m.u.assign(d.raw.begin() + long(3 * b), d.raw.begin() + long(3 * d.win.end));
  m.dt.assign(d.ctx.dt.begin() + long(b), d.ctx.dt.begin() + long(d.win.end));
  m.delay = delay;
  m.first = std::size_t(delay) + 1;
  const std::size_t s0 = b + std::size_t(delay);  // state sample
  if (d.target == LpfModel::Target::Fext) {
    m.y0 = {log[Sig::fext_x][s0], log[Sig::fext_y][s0], log.usable(Sig::fext_z) ? log[Sig::fext_z][s0] : 0.0};
  } else {
    m.pdis.assign(d.pdis.begin() + long(b), d.pdis.begin() + long(d.win.end));
    m.y0 = {log[Sig::pdis_x][s0] / d.pdis[s0].cx, log[Sig::pdis_y][s0] / d.pdis[s0].cy, 0.0};
  }
  return m;
}

std::vector<double> lpf_measured(const Log& log, const LpfLogData& d, const LpfModel& m) {
  std::vector<double> meas;
  meas.reserve(m.size());
  const Sig fs[3] = {Sig::fext_x, Sig::fext_y, Sig::fext_z};
  const Sig ps[2] = {Sig::pdis_x, Sig::pdis_y};
  for (std::size_t k = m.first; k < m.n; ++k)
    for (int c : m.channels) meas.push_back(d.target == LpfModel::Target::Fext ? log[fs[c]][d.win.begin + k] : log[ps[c]][d.win.begin + k]);
  return meas;
}

/// Equation-error estimate of the filter gain a for a delay (closed form), and its SSE.
std::pair<double, double> lpf_equation_error(const std::vector<Log>& logs, const std::vector<LpfLogData>& data, int d) {
  double sxy = 0, sxx = 0, syy = 0;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const LpfModel m = lpf_model(logs[i], data[i], d);
    const std::vector<double> meas = lpf_measured(logs[i], data[i], m);
    const std::size_t C = m.channels.size();
    for (std::size_t k = m.first + 1; k < m.n; ++k) {
      const double* uk = &m.u[3 * (k - std::size_t(d))];
      for (std::size_t c = 0; c < C; ++c) {
        const double y = meas[(k - m.first) * C + c], yp = meas[(k - m.first - 1) * C + c];
        double uc;
        const int ch = m.channels[c];
        if (m.target == LpfModel::Target::Fext) uc = uk[ch];
        else uc = ch == 0 ? m.pdis[k].cx * uk[0] + m.pdis[k].cxz * uk[2] : m.pdis[k].cy * uk[1] + m.pdis[k].cyz * uk[2];
        const double phi = uc - yp, dy = y - yp;
        sxy += phi * dy, sxx += phi * phi, syy += dy * dy;
      }
    }
  }
  const double a = sxx > 0 ? sxy / sxx : 0.5;
  return {a, std::max(0.0, syy - a * sxy)};
}

double g_of_gain(double a, double dt) { return -std::log1p(-std::clamp(a, 1e-9, 1 - 1e-9)) / dt; }

FitResult fit_lpf(const std::vector<Log>& logs, const FitOptions& opt) {
  FitResult res;
  res.problem = ProblemKind::Lpf;
  std::vector<LpfLogData> data(logs.size());
  bool excited = false;
  double dt0 = 0;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const Log& log = logs[i];
    LpfLogData& d = data[i];
    d.ctx = log_context(log, "lpf");
    d.raw = raw_external_force(log, d.ctx, "lpf");
    d.win = window_of(log, opt);
    const bool fext = log.has(Sig::fext_x) || log.has(Sig::fext_y);
    const bool pdis = log.has(Sig::pdis_x) || log.has(Sig::pdis_y);
    LpfTarget tg = opt.lpf_target;
    if (tg == LpfTarget::Auto) {
      if (!fext && !pdis)
        throw InputError(log.source + ": the lpf problem needs a logged filtered estimate: columns '" +
                         log.column[int(Sig::fext_x)] + "', '" + log.column[int(Sig::fext_y)] + "' (F_ext) or '" +
                         log.column[int(Sig::pdis_x)] + "', '" + log.column[int(Sig::pdis_y)] + "' (p_dis) are missing");
      tg = fext ? LpfTarget::Fext : LpfTarget::Pdis;
    }
    if (tg == LpfTarget::Fext) {
      d.target = LpfModel::Target::Fext;
      log.require(Sig::fext_x, "lpf --target fext");
      log.require(Sig::fext_y, "lpf --target fext");
      d.channels = {0, 1};
      if (log.has(Sig::fext_z)) {
        log.require(Sig::fext_z, "lpf --target fext");
        d.channels.push_back(2);
      }
    } else {
      d.target = LpfModel::Target::Pdis;
      log.require(Sig::pdis_x, "lpf --target pdis");
      log.require(Sig::pdis_y, "lpf --target pdis");
      d.pdis = pdis_rows(log, d.ctx, "lpf --target pdis");
      d.channels = {0, 1};
    }
    LogReport r;
    r.source = log.source;
    r.samples = log.rows;
    r.duration = log.t(log.rows - 1) - log.t(0);
    r.dt = d.ctx.dt[0];
    r.model_source = d.ctx.source;
    r.omega = d.ctx.omega_nominal;
    std::string what;
    fill_push(r, log_push(log, &d.ctx, &d.raw, opt, what));
    // excitation of the filter: the raw force must not be flat
    double rms = 0;
    for (std::size_t k = d.win.begin; k < d.win.end; ++k)
      for (int c : d.channels) rms += d.raw[3 * k + std::size_t(c)] * d.raw[3 * k + std::size_t(c)];
    rms = std::sqrt(rms / double((d.win.end - d.win.begin) * d.channels.size()));
    if (rms > opt.flat_force) excited = true;
    else {
      std::ostringstream n;
      n << log.source << ": the raw F_ext (24) is flat (RMS " << rms << " N <= " << opt.flat_force
        << " N): no push and no sensor noise, nothing identifies the filter";
      res.notes.push_back(n.str());
    }
    res.logs.push_back(r);
    if (i == 0) dt0 = d.ctx.dt[0];
  }
  res.channels.clear();
  const bool fext_target = data[0].target == LpfModel::Target::Fext;
  for (int c : data[0].channels)
    res.channels.push_back({std::string(fext_target ? "fext_" : "pdis_") + "xyz"[c], fext_target ? "n" : "m"});
  for (const auto& d : data)
    if (d.target != data[0].target || d.channels != data[0].channels)
      throw InputError(logs[std::size_t(&d - data.data())].source + ": every log of one lpf fit needs the same target columns as " + logs[0].source);

  // delay: scan integer delays by equation error, refine the best three by output error
  std::vector<int> delays{0};
  if (opt.fit_delay) {
    const int D = int(std::llround(opt.max_delay / dt0));
    std::vector<std::pair<double, int>> scan;
    for (int d = 0; d <= D; ++d) scan.push_back({lpf_equation_error(logs, data, d).second, d});
    const int best = std::min_element(scan.begin(), scan.end())->second;
    delays.clear();
    for (int d = std::max(0, best - 1); d <= std::min(D, best + 1); ++d) delays.push_back(d);
  }
  const double glo = 1e-3, ghi = 50.0 / dt0;
  struct Candidate {
    int delay;
    double cost_per_residual;
  };
  std::vector<Candidate> cands;
  std::unique_ptr<Setup<1>> best_setup;
  Outcome<1> best_out;
  double best_cpr = INFINITY;
  std::vector<std::vector<double>> best_times;
  for (int d : delays) {
    auto s = std::make_unique<Setup<1>>();
    s->bounds = {{std::log(glo)}, {std::log(ghi)}};
    for (std::size_t i = 0; i < logs.size(); ++i) {
      LpfModel m = lpf_model(logs[i], data[i], d);
      auto t = std::make_unique<ShapedTraj<1, LpfModel>>(m);
      t->meas = lpf_measured(logs[i], data[i], m);
      t->weight.assign(t->meas.size(), 1.0);
      t->channels = int(m.channels.size());
      t->channel.resize(t->meas.size());
      for (std::size_t j = 0; j < t->meas.size(); ++j) t->channel[j] = int(j % m.channels.size());
      t->log_index = i;
      std::vector<double> times;
      for (std::size_t k = m.first; k < m.n; ++k) times.push_back(logs[i].t(data[i].win.begin + k));
      s->times.push_back(times);
      s->trajs.push_back(std::move(t));
    }
    const double a = lpf_equation_error(logs, data, d).first;
    const double g_ls = g_of_gain(a, dt0);
    for (double g : {g_ls, 5.0, 50.0}) s->starts.push_back({{std::log(std::clamp(g, glo, ghi))}, PoleShape::Real});
    s->max_starts = 2;
    std::vector<LogReport> reports = res.logs;
    Outcome<1> o = run_stages<1>(*s, opt, reports, "lpf (delay " + std::to_string(d) + ")");
    const double cpr = o.stage1_cost / double(o.final.residuals);
    cands.push_back({d, cpr});
    if (cpr < best_cpr) {
      best_cpr = cpr;
      best_out = std::move(o);
      best_setup = std::move(s);
      res.logs = reports;
      best_times = best_setup->times;
      res.delay_samples = d;
    }
  }
  res.loss = opt.loss;
  finish<1>(res, best_out, *best_setup, true, false, excited, false, GainModel{}, opt, best_times);
  if (!opt.fit_delay) res.delay_samples.reset();
  else {
    res.delay_dt = dt0;
    // the delay is identified when both neighbours are clearly worse (likelihood ratio > 10)
    const double N = double(best_out.final.residuals);
    const double s2 = 2 * best_cpr * N / std::max(1.0, N - 1);
    res.delay_identifiable = excited;
    for (const auto& c : cands)
      if (c.delay != *res.delay_samples && !(N * (c.cost_per_residual - best_cpr) * 2 / s2 > 10))
        res.delay_identifiable = false;
    if (cands.size() < 2) res.delay_identifiable = false;
    if (!res.delay_identifiable)
      res.notes.push_back("delay_s: neighbouring delays fit about as well (likelihood ratio <= 10): not identified");
  }
  return res;
}

// ---------------------------------------------------------------------------------------
// poles
// ---------------------------------------------------------------------------------------

bool sensors_usable(const Log& log) {
  for (Sig s : {Sig::rf_fx, Sig::rf_fy, Sig::rf_fz, Sig::lf_fx, Sig::lf_fy, Sig::lf_fz, Sig::imu_ax, Sig::imu_ay, Sig::imu_az})
    if (!log.usable(s)) return false;
  return true;
}

/// x_dis, xdot_dis per axis (logged, else COG estimate - ideal).
void disturbance(const Log& log, const std::string& who, std::vector<double>& xd, std::vector<double>& vd) {
  const std::size_t n = log.rows;
  xd.resize(2 * n);
  vd.resize(2 * n);
  const Sig X[2] = {Sig::xdis_x, Sig::xdis_y}, V[2] = {Sig::xdotdis_x, Sig::xdotdis_y};
  const Sig C[2] = {Sig::com_x, Sig::com_y}, CV[2] = {Sig::com_vx, Sig::com_vy};
  const Sig I[2] = {Sig::ideal_com_x, Sig::ideal_com_y}, IV[2] = {Sig::ideal_com_vx, Sig::ideal_com_vy};
  // x_dis (or xdot_dis) of axis a: the mapped column, else COG (velocity) minus the ideal one
  auto one_axis = [&](std::vector<double>& out, int a, Sig direct, Sig actual, Sig ideal, const char* name,
                         const char* what, const char* hint) {
    if (log.has(direct)) {
      const auto& x = log.require(direct, who);
      for (std::size_t k = 0; k < n; ++k) out[2 * k + std::size_t(a)] = x[k];
      return;
    }
    const auto& x = log.require(actual, who + " (" + name + " = " + what + "; or map " + hint + ")");
    const auto& i = log.require(ideal, who + " (" + name + " = " + what + ")");
    for (std::size_t k = 0; k < n; ++k) out[2 * k + std::size_t(a)] = x[k] - i[k];
  };
  for (int a = 0; a < 2; ++a) {
    one_axis(xd, a, X[a], C[a], I[a], "x_dis", "COG - ideal COG", "xdis_*");
    one_axis(vd, a, V[a], CV[a], IV[a], "xdot_dis", "COG velocity - ideal", "xdotdis_*");
  }
}

template <int P>
std::vector<Start<P>> pole_starts(const std::vector<std::complex<double>>& guess, double omega, int offset,
                                  const std::array<double, P>& base, const FitOptions& opt) {
  std::vector<std::vector<std::complex<double>>> sets;
  if (!guess.empty()) sets.push_back(guess);
  sets.push_back({-0.5, -omega, -20.0});
  sets.push_back({-1.0, -4.0, -10.0});
  sets.push_back({{-2.0, 2.0}, {-2.0, -2.0}, -10.0});
  sets.push_back({{-1.0, 1.0}, {-1.0, -1.0}, -20.0});
  std::vector<Start<P>> out;
  for (const auto& set : sets) {
    PoleShape shape;
    std::array<double, 3> th;
    try {
      th = theta_from_poles(set, shape);
    } catch (const std::invalid_argument&) {
      continue;
    }
    auto push = [&](PoleShape sh, const std::array<double, 3>& t) {
      if (opt.shape && *opt.shape != sh) return;
      Start<P> s;
      s.theta = base;
      for (int i = 0; i < 3; ++i) s.theta[std::size_t(offset + i)] = t[std::size_t(i)];
      s.shape = sh;
      out.push_back(s);
    };
    push(shape, th);
    // the other shape near the same poles
    if (shape == PoleShape::Real) {
      std::array<double, 3> p{-std::exp(th[0]), -std::exp(th[1]), -std::exp(th[2])};
      std::sort(p.begin(), p.end());
      // the closest pair becomes a complex pair
      int i = std::abs(p[0] - p[1]) < std::abs(p[1] - p[2]) ? 0 : 1;
      const double re = 0.5 * (p[i] + p[i + 1]), im = std::max(0.05 * std::abs(re), 0.5 * std::abs(p[i] - p[i + 1]));
      push(PoleShape::Complex, {std::log(-re), std::log(im), std::log(-p[i == 0 ? 2 : 0])});
    } else {
      const double re = -std::exp(th[0]), im = std::exp(th[1]);
      const double a = re - im, b = std::min(re + im, 0.5 * re);
      push(PoleShape::Real, {std::log(-a), std::log(-b), th[2]});
    }
  }
  if (out.empty()) throw InputError("--shape: no start of the requested pole shape");
  return out;
}

FitResult fit_poles(const std::vector<Log>& logs, const FitOptions& opt) {
  FitResult res;
  res.problem = ProblemKind::Poles;
  res.channels = {{"u_x", "mps"}, {"u_y", "mps"}};
  Setup<3> s;
  std::vector<double> omegas;
  std::vector<GainModel> gains;
  bool any_push = false;
  Eigen::Matrix3d A = Eigen::Matrix3d::Zero();
  Eigen::Vector3d bvec = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const Log& log = logs[i];
    const std::string who = "poles";
    const LogContext ctx = log_context(log, who);
    const Window win = window_of(log, opt);
    const auto& zc_x = log.require(Sig::zmp_cmd_x, who + " (the feedback state p_cmd - p_ideal)");
    const auto& zc_y = log.require(Sig::zmp_cmd_y, who + " (the feedback state p_cmd - p_ideal)");
    const auto& iz_x = log.require(Sig::ideal_zmp_x, who + " (the feedback state p_cmd - p_ideal)");
    const auto& iz_y = log.require(Sig::ideal_zmp_y, who + " (the feedback state p_cmd - p_ideal)");
    std::vector<double> xd, vd;
    disturbance(log, who, xd, vd);
    std::vector<double> pf(2 * log.rows);
    if (log.has(Sig::pdis_x) || log.has(Sig::pdis_y)) {
      const auto& px = log.require(Sig::pdis_x, who);
      const auto& py = log.require(Sig::pdis_y, who);
      for (std::size_t k = 0; k < log.rows; ++k) pf[2 * k] = px[k], pf[2 * k + 1] = py[k];
    } else {
      const auto& fx = log.require(Sig::fext_x, who + " (p_dis, or the filtered F_ext to compute it by (26)-(27))");
      const auto& fy = log.require(Sig::fext_y, who + " (p_dis from the filtered F_ext)");
      const std::vector<PdisRow> rows = pdis_rows(log, ctx, who + " (p_dis from the filtered F_ext)");
      const bool z = log.has(Sig::fext_z);
      for (std::size_t k = 0; k < log.rows; ++k) {
        const double fz = z ? log.require(Sig::fext_z, who)[k] : 0.0;
        pf[2 * k] = rows[k].cx * fx[k] + rows[k].cxz * fz;
        pf[2 * k + 1] = rows[k].cy * fy[k] + rows[k].cyz * fz;
      }
    }
    PolesModel m;
    m.gain = make_gain_model(ctx.omega_nominal, ctx.dt[0], opt.sampled_gains);
    gains.push_back(m.gain);
    omegas.push_back(ctx.omega_nominal);
    std::vector<double> meas, times;
    // tick k: u_k from (pd_{k+1} - pd_k) / dt (command before the update) or
    // (pd_k - pd_{k-1}) / dt (after it, the regressor then holds pd_{k-1})
    const bool before = opt.cmd_before_update;
    const std::size_t k0 = before ? win.begin : std::max<std::size_t>(1, win.begin);
    const std::size_t k1 = before ? std::min(win.end, log.rows - 1) : win.end;
    for (std::size_t k = k0; k < k1; ++k) {
      const std::size_t ka = before ? k : k - 1, kb = before ? k + 1 : k;  // pd_ka -> pd_kb
      const double pa[2] = {zc_x[ka] - iz_x[ka], zc_y[ka] - iz_y[ka]};
      const double pb[2] = {zc_x[kb] - iz_x[kb], zc_y[kb] - iz_y[kb]};
      for (int a = 0; a < 2; ++a) {
        const std::size_t j = 2 * k + std::size_t(a);
        const Eigen::Vector3d phi(xd[j], vd[j], pa[a] + pf[j]);
        m.phi.insert(m.phi.end(), {phi(0), phi(1), phi(2)});
        const double u = (pb[a] - pa[a]) / ctx.dt[kb];
        meas.push_back(u);
        A += phi * phi.transpose();
        bvec += phi * u;
      }
      times.push_back(log.t(k));
    }
    m.n = meas.size() / 2;
    auto t = std::make_unique<ShapedTraj<3, PolesModel>>(m);
    t->meas = meas;
    t->weight.assign(meas.size(), 1.0);
    t->channels = 2;
    t->channel.resize(meas.size());
    for (std::size_t j = 0; j < meas.size(); ++j) t->channel[j] = int(j % 2);
    t->log_index = i;
    s.trajs.push_back(std::move(t));
    s.times.push_back(times);

    std::vector<double> raw;
    if (sensors_usable(log)) raw = raw_external_force(log, ctx, who);
    res.logs.push_back(log_report(log, ctx, raw.empty() ? nullptr : &raw, opt, res.notes, any_push));
  }
  const bool excited = any_push || !opt.require_push;
  if (!excited) res.notes.push_back("poles: no push in any log: the disturbance feedback is not excited, the poles are not identified");
  // linear least squares for the gains: the start (and the shape)
  std::vector<std::complex<double>> guess;
  {
    const Eigen::Vector3d k = A.ldlt().solve(bvec);
    if (k.allFinite()) {
      const control::FeedbackGains kg{k(0), k(1), k(2)};
      const control::Poles p = opt.sampled_gains ? control::poles_for_sampled_gains(kg, omegas.front(), gains.front().dt)
                                                 : control::poles_for_gains(kg, omegas.front());
      bool ok = true;
      for (const auto& z : p) ok = ok && z.real() < 0 && std::isfinite(z.real());
      if (ok) guess.assign(p.begin(), p.end());
    }
  }
  s.starts = pole_starts<3>(guess, omegas.front(), 0, {0, 0, 0}, opt);
  // |pole| <= 0.5 / dt: beyond, the explicit-Euler feedback update of the controller
  // (pd += u dt with k3 = a + b + c) is no longer a stable discretisation
  const double pmax = std::log(0.5 / res.logs.front().dt);
  s.bounds = {{std::log(1e-3), std::log(1e-3), std::log(1e-3)}, {pmax, pmax, pmax}};
  s.max_starts = 4;
  s.pole_offset = 0;
  shape_all_as<3, PolesModel>(s);
  res.loss = opt.loss;
  Outcome<3> o = run_stages<3>(s, opt, res.logs, "poles");
  finish<3>(res, o, s, false, true, false, excited, gains.front(), opt, s.times);
  return res;
}

// ---------------------------------------------------------------------------------------
// joint
// ---------------------------------------------------------------------------------------

JointTargets resolve_targets(const Log& log, const JointTargets& want) {
  if (want.any()) return want;
  JointTargets t;
  if (log.has(Sig::zmp_cmd_x) && log.has(Sig::zmp_cmd_y)) t.zmp_cmd = true;
  else if (log.has(Sig::zmp_x) && log.has(Sig::zmp_y)) t.zmp = true;
  else t.com = true;
  return t;
}

JointModel joint_model(const Log& log, const LogContext& ctx, const JointTargets& tg, const std::vector<double>& raw,
                       const Window& w, const FitOptions& opt, ZmpSource zmp_source, std::vector<double>& meas) {
  const int zmp_lag = opt.zmp_lag;
  const double shooting = opt.shooting;
  const std::string who = "joint";
  JointModel m;
  m.closed_loop = tg.com;
  m.predict_com = tg.com;
  m.predict_zmp = tg.zmp_cmd || tg.zmp;
  m.zmp_lag = tg.zmp ? zmp_lag : 0;
  m.mass = ctx.mass;
  m.gravity = ctx.gravity;
  m.gain = make_gain_model(ctx.omega_nominal, ctx.dt[0], opt.sampled_gains);
  m.cmd_before_update = opt.cmd_before_update;
  // Replay: the model runs from the first sample of the log (the controller's state is
  // best known there; the replayed controller does not depend on the plant) to the end of
  // the window. Closed loop: it starts at the window with the logged COG state (before
  // it the plant may have done what the model does not know, e.g. a saturated ZMP).
  // Residuals are formed inside the window only and, when the simulation does not start
  // with the controller (t = 0), not in its first 0.25 s (burn-in of the guessed filter
  // and feedback states).
  const std::size_t b = m.closed_loop ? w.begin : 0, n = w.end - b;
  const bool starts_with_controller = b == 0 && std::abs(log.t(0)) < 0.5 * ctx.dt[0];
  m.n = n;
  m.out_begin = w.begin - b;
  if (!starts_with_controller)
    while (m.out_begin < n && log.t(b + m.out_begin) < log.t(b) + 0.25) ++m.out_begin;
  if (n - m.out_begin < 3)
    throw InputError(log.source + ": fewer than 3 samples to fit after the 0.25 s burn-in of the initial state");
  m.u.assign(raw.begin() + long(3 * b), raw.begin() + long(3 * w.end));
  m.dt.assign(ctx.dt.begin() + long(b), ctx.dt.begin() + long(w.end));
  const std::vector<PdisRow> rows = pdis_rows(log, ctx, who);
  m.pdis.assign(rows.begin() + long(b), rows.begin() + long(w.end));
  const auto& icx = log.require(Sig::ideal_com_x, who);
  const auto& icy = log.require(Sig::ideal_com_y, who);
  const auto& izx = log.require(Sig::ideal_zmp_x, who + " (p_cmd = p_ideal + pd)");
  const auto& izy = log.require(Sig::ideal_zmp_y, who + " (p_cmd = p_ideal + pd)");
  m.ideal_x.resize(2 * n);
  m.ideal_p.resize(2 * n);
  m.ideal_v.assign(2 * n, 0.0);
  for (std::size_t k = 0; k < n; ++k) {
    m.ideal_x[2 * k] = icx[b + k], m.ideal_x[2 * k + 1] = icy[b + k];
    m.ideal_p[2 * k] = izx[b + k], m.ideal_p[2 * k + 1] = izy[b + k];
  }
  if (m.closed_loop) {
    const auto& ivx = log.require(Sig::ideal_com_vx, who + " --target com (x_dis of the simulated COG)");
    const auto& ivy = log.require(Sig::ideal_com_vy, who + " --target com (x_dis of the simulated COG)");
    const auto& cx = log.require(Sig::com_x, who + " --target com");
    const auto& cy = log.require(Sig::com_y, who + " --target com");
    for (std::size_t k = 0; k < n; ++k) m.ideal_v[2 * k] = ivx[b + k], m.ideal_v[2 * k + 1] = ivy[b + k];
    double vx0, vy0;
    if (log.has(Sig::com_vx) && log.has(Sig::com_vy)) {
      vx0 = log.require(Sig::com_vx, who)[b];
      vy0 = log.require(Sig::com_vy, who)[b];
    } else {
      vx0 = (cx[b + 1] - cx[b]) / ctx.dt[b + 1];
      vy0 = (cy[b + 1] - cy[b]) / ctx.dt[b + 1];
    }
    m.com0 = {cx[b], cy[b], vx0, vy0};
    if (shooting > 0) {
      m.reset_every = std::max<std::size_t>(1, std::size_t(std::llround(shooting / ctx.dt[0])));
      m.com_log.resize(4 * n);
      const bool has_v = log.has(Sig::com_vx) && log.has(Sig::com_vy);
      for (std::size_t k = 0; k < n; ++k) {
        const std::size_t j = b + k, j1 = std::min(j + 1, log.rows - 1), j0 = j1 - 1;
        m.com_log[4 * k] = cx[j], m.com_log[4 * k + 1] = cy[j];
        m.com_log[4 * k + 2] = has_v ? log[Sig::com_vx][j] : (cx[j1] - cx[j0]) / ctx.dt[j1];
        m.com_log[4 * k + 3] = has_v ? log[Sig::com_vy][j] : (cy[j1] - cy[j0]) / ctx.dt[j1];
      }
    }
    m.omega.assign(ctx.omega.begin() + long(b), ctx.omega.begin() + long(w.end));
    m.ideal_pdot.assign(2 * n, 0.0);  // forward difference of the ideal ZMP
    for (std::size_t k = 0; k + 1 < n; ++k)
      for (int a = 0; a < 2; ++a)
        m.ideal_pdot[2 * k + std::size_t(a)] = (m.ideal_p[2 * (k + 1) + std::size_t(a)] - m.ideal_p[2 * k + std::size_t(a)]) / ctx.dt[b + k + 1];
    m.lipm_c.resize(n);
    m.lipm_s.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
      const double h = k + 1 < n ? ctx.dt[b + k + 1] : ctx.dt[b + k];
      m.lipm_c[k] = std::cosh(m.omega[k] * h);
      m.lipm_s[k] = std::sinh(m.omega[k] * h);
    }
  } else {
    std::vector<double> xd, vd;
    disturbance(log, who, xd, vd);
    m.xdis.assign(xd.begin() + long(2 * b), xd.begin() + long(2 * w.end));
    m.vdis.assign(vd.begin() + long(2 * b), vd.begin() + long(2 * w.end));
  }
  // initial states: the controller starts with the log at t = 0 (filter and feedback at
  // 0); otherwise the filter state is the median raw force over the first 0.1 s and the
  // feedback state the logged p_cmd - p_ideal just before the window (0 if not logged).
  if (!starts_with_controller) {
    const std::size_t k1 = std::min(w.end, b + std::max<std::size_t>(1, std::size_t(0.1 / ctx.dt[0])));
    for (int c = 0; c < 3; ++c) {
      std::vector<double> v;
      for (std::size_t k = b; k < k1; ++k) v.push_back(raw[3 * k + std::size_t(c)]);
      m.y0[std::size_t(c)] = median(v);
    }
    if (log.usable(Sig::zmp_cmd_x) && log.usable(Sig::zmp_cmd_y)) {
      const std::size_t k0 = b > 0 ? b - 1 : b;
      m.pd0 = {log[Sig::zmp_cmd_x][k0] - izx[k0], log[Sig::zmp_cmd_y][k0] - izy[k0]};
    }
  }
  // measured values per tick
  meas.clear();
  meas.reserve(m.size());
  const Sig zs[2] = {tg.zmp_cmd ? Sig::zmp_cmd_x : Sig::zmp_x, tg.zmp_cmd ? Sig::zmp_cmd_y : Sig::zmp_y};
  const std::vector<double>* zv[2] = {nullptr, nullptr};
  std::vector<double> zw[2];
  const bool from_wrenches = tg.zmp && zmp_source == ZmpSource::Wrenches;
  if (from_wrenches) {
    const std::vector<double> z = measured_zmp(log, ctx, who + " --target zmp");
    for (int a = 0; a < 2; ++a) {
      zw[a].resize(log.rows);
      for (std::size_t k = 0; k < log.rows; ++k) zw[a][k] = z[2 * k + std::size_t(a)];
      zv[a] = &zw[a];
    }
  } else if (m.predict_zmp) {
    for (int a = 0; a < 2; ++a)
      zv[a] = &log.require(zs[a], who + (tg.zmp_cmd ? " --target zmp_cmd" : " --target zmp --zmp-source log (measured ZMP)"));
  }
  const std::vector<double>* cv[2] = {nullptr, nullptr};
  if (m.predict_com)
    for (int a = 0; a < 2; ++a) cv[a] = &log.require(a ? Sig::com_y : Sig::com_x, who + " --target com");
  for (std::size_t k = m.out_begin; k < n; ++k) {
    if (m.predict_zmp) meas.insert(meas.end(), {(*zv[0])[b + k], (*zv[1])[b + k]});
    if (m.predict_com) meas.insert(meas.end(), {(*cv[0])[b + k], (*cv[1])[b + k]});
  }
  return m;
}

FitResult fit_joint(const std::vector<Log>& logs, const FitOptions& opt) {
  FitResult res;
  res.problem = ProblemKind::Joint;
  Setup<4> s;
  std::vector<double> omegas;
  std::vector<GainModel> gains;
  bool any_push = false;
  JointTargets first_targets;
  for (std::size_t i = 0; i < logs.size(); ++i) {
    const Log& log = logs[i];
    if (opt.progress && logs.size() > 1) opt.progress("joint: preparing log " + std::to_string(i + 1) + "/" + std::to_string(logs.size()));
    const LogContext ctx = log_context(log, "joint");
    const Window win = window_of(log, opt);
    const std::vector<double> raw = raw_external_force(log, ctx, "joint");
    const JointTargets tg = resolve_targets(log, opt.joint_targets);
    if (i == 0) first_targets = tg;
    else if (tg.zmp_cmd != first_targets.zmp_cmd || tg.zmp != first_targets.zmp || tg.com != first_targets.com)
      throw InputError(log.source + ": the logs of one joint fit must have the same targets (give --target)");
    std::vector<double> meas;
    const ZmpSource zsrc = opt.zmp_source != ZmpSource::Auto ? opt.zmp_source
                                                                  : (log.walk && log.has(Sig::rf_tx) ? ZmpSource::Wrenches : ZmpSource::Log);
    if (tg.zmp) res.notes.push_back(log.source + ": measured ZMP " + (zsrc == ZmpSource::Wrenches ? "computed from the ankle wrenches with the walk's contacts" : "read from the log"));
    JointModel m = joint_model(log, ctx, tg, raw, win, opt, zsrc, meas);
    omegas.push_back(ctx.omega_nominal);
    gains.push_back(m.gain);
    auto t = std::make_unique<ShapedTraj<4, JointModel>>(m);
    const int per = m.per_tick();
    t->meas = meas;
    t->weight.assign(meas.size(), 1.0);
    t->channels = per;
    t->channel.resize(meas.size());
    for (std::size_t j = 0; j < meas.size(); ++j) t->channel[j] = int(j % std::size_t(per));
    t->log_index = i;
    std::vector<double> times;
    for (std::size_t k = m.out_begin; k < m.n; ++k) times.push_back(log.t(k + (m.closed_loop ? win.begin : 0)));
    s.times.push_back(times);
    s.trajs.push_back(std::move(t));

    res.logs.push_back(log_report(log, ctx, &raw, opt, res.notes, any_push));
  }
  if (first_targets.zmp_cmd || first_targets.zmp)
    res.channels.push_back({first_targets.zmp_cmd ? "zmp_cmd_x" : "zmp_x", "m"}),
        res.channels.push_back({first_targets.zmp_cmd ? "zmp_cmd_y" : "zmp_y", "m"});
  if (first_targets.com) res.channels.push_back({"com_x", "m"}), res.channels.push_back({"com_y", "m"});
  res.joint_mode = first_targets.com ? "closed-loop" : "replay";
  if (first_targets.com)
    res.notes.push_back("closed loop: the LIPM is driven by the commanded ZMP (support-polygon saturation is not modelled) "
                        "and the raw force estimate (24); the COG residuals are autocorrelated, so the standard "
                        "deviations assume more independent samples than there are");
  if (first_targets.zmp)
    res.notes.push_back("measured-ZMP target: the realised ZMP equals the command only while it stays inside the support "
                        "polygon (saturation is not modelled)");
  const bool excited = any_push || !opt.require_push;
  if (!excited)
    res.notes.push_back("joint: no push in any log: neither the cut-off nor the poles are identified (use `gait-fit lpf` "
                        "for the cut-off when the filtered estimate is logged)");
  const double dt0 = res.logs.front().dt;
  const double pmax = std::log(0.5 / dt0);  // see fit_poles
  s.bounds = {{std::log(1e-2), std::log(1e-3), std::log(1e-3), std::log(1e-3)},
              {std::log(50.0 / dt0), pmax, pmax, pmax}};
  for (double g : {3.0, 10.0, 30.0, 100.0})
    for (const auto& st : pole_starts<4>({}, omegas.front(), 1, {std::log(g), 0, 0, 0}, opt)) s.starts.push_back(st);
  s.max_starts = 4;
  s.pole_offset = 1;
  shape_all_as<4, JointModel>(s);
  res.loss = opt.loss;
  Outcome<4> o = run_stages<4>(s, opt, res.logs, "joint");
  finish<4>(res, o, s, true, true, excited, excited, gains.front(), opt, s.times);
  return res;
}

}  // namespace

FitResult fit(ProblemKind problem, const std::vector<Log>& logs, const FitOptions& opt) {
  if (logs.empty()) throw InputError("gait-fit: no log given");
  switch (problem) {
    case ProblemKind::Lpf: return fit_lpf(logs, opt);
    case ProblemKind::Poles: return fit_poles(logs, opt);
    default: return fit_joint(logs, opt);
  }
}

JointModel make_joint_model(const Log& log, const LogContext& ctx, const JointTargets& targets,
                            const std::vector<double>& raw, const FitOptions& opt) {
  std::vector<double> meas;
  return joint_model(log, ctx, resolve_targets(log, targets), raw, Window{0, log.rows}, opt, ZmpSource::Log, meas);
}

}  // namespace gaitkit::fit
