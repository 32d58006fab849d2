#pragma once
// The models gait-fit identifies, written once as templates on the scalar type: double
// to simulate (and to write the fitted curves), ceres::Jet to differentiate (autodiff).
// Each model maps the parameter vector theta to predictions of measured samples; the
// residual of sample i is (prediction_i - measured_i) * weight_i.
//
// Parameters (unconstrained, so that the estimated quantities keep their sign):
//   g_LPF = exp(theta_g)                                   (rad/s, > 0)
//   real poles:    p_i = -exp(theta_i), i = 0..2           (all < 0)
//   complex pair:  re +- i im = -exp(theta_0) +- i exp(theta_1), third pole -exp(theta_2)
// Gains (9) with the ERRATA E1 sign, from the symmetric functions of the poles:
//   k1 = -s1 - s3 / w^2,  k2 = s2 / w^2 + 1,  k3 = s1,  s1 = a+b+c, s2 = ab+bc+ca, s3 = abc.
//
// LpfModel (problem 1): the exact discrete first-order filter (25), ERRATA E10,
//   y_k = y_{k-1} + (1 - exp(-g dt_k)) (u_{k-d} - y_{k-1}),
// on the raw F_ext (24) rebuilt from the logged sensors, u = M (imu + g e_z) - F_R - F_L,
// with an optional pure delay of d samples; the prediction is y (filtered-force target)
// or its ZMP equivalent (26)-(27), ERRATA E11 (p_dis target):
//   p_x = -(h F_x - r_x F_z) / (M g),  p_y = (r_y F_z - h F_y) / (M g),  r = ideal COG - ideal ZMP.
//
// PolesModel (problem 2, equation error): the feedback state pd = p_cmd - p_ideal is
// integrated by explicit Euler (u computed from the tick's state and held over the period),
//   u_k = k1 x_dis,k + k2 xdot_dis,k + k3 (pd_k + p_dis,k)   (6)-(9), ERRATA E1,
//   pd_{k+1} = pd_k + dt u_k,
// so u_k = (pd_{k+1} - pd_k) / dt is predicted from the regressors of tick k (the logged
// command being p_ideal + pd_k, before the update, as gait-sim logs it).
//
// JointModel (problem 3, output error): the estimator, the feedback and (closed loop) the
// LIPM simulated together from the logged sensors, tick by tick as the controller runs:
//   y_k   = LPF_g(u)_k,  p_F,k = (26)-(27) of y_k,
//   z_k   = pd_k + p_F,k,  u_k = k1 xd_k + k2 vd_k + k3 z_k,  p_cmd,k = p_ideal,k + pd_k,
//   pd_{k+1} = pd_k + dt u_k (cmd_before_update; else the command follows the update),
//   replay:      xd, vd are the logged disturbance (COG estimate - ideal);
//   closed loop: xd, vd come from the simulated COG, x_{k+1} = LIPM exact step over
//                [t_k, t_{k+1}) with the ZMP ramping from p_cmd,k with the slope of the
//                ideal ZMP + u_k (first-order hold, as gait-sim's plant; saturated: the
//                constant projection on the support) and the raw force estimate held, x'' = w^2 (x - p) + F / M; optionally
//                restarted from the logged COG state every reset_every ticks (multiple
//                shooting: the sensor noise in u makes a free simulation drift).
// Saturation: the robot realises the command projected on the support polygon of the feet
// in contact (the closed loop's plant, sim/lipm_plant.cpp), p_real,k = S_k(p_cmd,k); the
// controller never sees it (pd integrates on). With the polygons given, the measured ZMP
// is predicted as p_real (and the closed-loop plant is driven by it); S_k is applied as
// the affine map of its feature at the value (identity, edge, vertex), so the Jacobian
// is exact away from the kinks.
// Predicted: the ZMP command (compared with the logged command), the realised ZMP
// (compared with the measured ZMP `zmp_lag` ticks later) and/or the simulated COG.
#include <array>
#include <cmath>
#include <cstddef>
#include <type_traits>
#include <vector>

#include "gaitkit/sim/support.h"

namespace gaitkit::fit {

/// The value of a scalar of a model: itself (double) or the value part of an autodiff Jet.
template <typename T>
double value_of(const T& x) {
  if constexpr (std::is_arithmetic_v<T>) return double(x);
  else return x.a;
}

enum class PoleShape { Real, Complex };

/// Poles of theta (see above): real parts and imaginary parts.
template <typename T>
void poles_of_theta(const T* th, PoleShape shape, std::array<T, 3>& re, std::array<T, 3>& im) {
  using std::exp;
  if (shape == PoleShape::Real) {
    for (int i = 0; i < 3; ++i) re[i] = -exp(th[i]), im[i] = T(0);
  } else {
    re[0] = re[1] = -exp(th[0]);
    im[0] = exp(th[1]);
    im[1] = -im[0];
    re[2] = -exp(th[2]);
    im[2] = T(0);
  }
}

/// Gains (9), ERRATA E1, of the poles parameterised by theta, for omega w.
template <typename T>
std::array<T, 3> gains_of_theta(const T* th, PoleShape shape, double w) {
  using std::exp;
  T s1, s2, s3;
  if (shape == PoleShape::Real) {
    const T a = -exp(th[0]), b = -exp(th[1]), c = -exp(th[2]);
    s1 = a + b + c;
    s2 = a * b + b * c + a * c;
    s3 = a * b * c;
  } else {
    const T r = -exp(th[0]), m = exp(th[1]), c = -exp(th[2]);
    const T ab = r * r + m * m;  // (r + i m)(r - i m)
    s1 = T(2) * r + c;
    s2 = ab + T(2) * r * c;
    s3 = ab * c;
  }
  const double w2 = w * w;
  return {-s1 - s3 / w2, s2 / w2 + T(1), s1};
}

/// How the controller turns poles into gains: the continuous formula (9) (ERRATA E1), or
/// the sampled-data gains of a controller that computes u every dt and holds it (gait-sim):
/// Ackermann's formula on the ZOH discretisation (Phi, Gamma) of (6),
///   K = -e3^T C^-1 prod_i (Phi - r_i I),  C = [Gamma, Phi Gamma, Phi^2 Gamma],  r_i = exp(p_i dt),
/// so that the sampled loop has exactly the eigenvalues exp(p_i dt). Written about the
/// identity to avoid cancellation (Phi = I + O(dt), C ~ dt^3): with D = Phi - I and
/// eps_i = r_i - 1 = expm1(p_i dt), prod (Phi - r_i I) = D^3 - e2 D^2 + e1 D - e0 I (e_k the
/// symmetric functions of eps) and e3^T C^-1 = e3^T [Gamma, D Gamma, D^2 Gamma]^-1, so
///   K = -(R3 - e2 R2 + e1 R1 - e0 R0),  R_j = e3^T [Gamma, D Gamma, D^2 Gamma]^-1 D^j,
/// every term O(1).
struct GainModel {
  bool sampled = true;
  double omega = 0, dt = 0;
  std::array<std::array<double, 3>, 4> rows{};  ///< R_0..R_3

  template <typename T>
  std::array<T, 3> gains(const T* th, PoleShape shape) const {
    if (!sampled) return gains_of_theta(th, shape, omega);
    using std::cos;
    using std::exp;
    using std::expm1;
    using std::sin;
    T e2, e1, e0;
    if (shape == PoleShape::Real) {
      const T a = expm1(-exp(th[0]) * dt), b = expm1(-exp(th[1]) * dt), c = expm1(-exp(th[2]) * dt);
      e2 = a + b + c;
      e1 = a * b + b * c + a * c;
      e0 = a * b * c;
    } else {
      // pair r = rho e^{+-i phi}: eps + conj = 2 (rho cos phi - 1), |eps|^2 = (rho - 1)^2 + 4 rho sin^2(phi / 2)
      const T m = expm1(-exp(th[0]) * dt), phi = exp(th[1]) * dt, c = expm1(-exp(th[2]) * dt);
      const T s = sin(phi / T(2));
      const T sum = T(2) * (m * cos(phi) - T(2) * s * s);
      const T prod = m * m + T(4) * (m + T(1)) * s * s;
      e2 = sum + c;
      e1 = prod + sum * c;
      e0 = prod * c;
    }
    std::array<T, 3> k;
    for (int i = 0; i < 3; ++i)
      k[std::size_t(i)] = -(rows[3][std::size_t(i)] - e2 * rows[2][std::size_t(i)] + e1 * rows[1][std::size_t(i)] -
                            e0 * rows[0][std::size_t(i)]);
    return k;
  }
};

/// The filter gain of (25) over dt: 1 - exp(-g dt).
template <typename T>
T lpf_gain(const T& g, double dt) {
  using std::exp;
  return T(1) - exp(-g * dt);
}

/// ZMP-equivalent coefficients of one tick, (26)-(27) ERRATA E11 with Fz = M g:
/// p_x = cx * F_x + cxz * F_z,  p_y = cy * F_y + cyz * F_z.
struct PdisRow {
  double cx = 0, cxz = 0, cy = 0, cyz = 0;
  static PdisRow make(double h, double rx, double ry, double mass, double gravity) {
    const double fz = mass * gravity;
    return {-h / fz, rx / fz, -h / fz, ry / fz};
  }
};

// ---------------------------------------------------------------------------------------
struct LpfModel {
  enum class Target { Fext, Pdis };
  Target target = Target::Fext;
  std::size_t n = 0;               ///< samples
  std::vector<double> u;           ///< raw F_ext (24), n x 3
  std::vector<double> dt;          ///< period ending at each sample (dt[0]: nominal)
  std::vector<PdisRow> pdis;       ///< n (Pdis target)
  std::vector<int> channels;       ///< predicted components: 0,1,2 of F (Fext) or 0,1 of p_dis (Pdis)
  std::array<double, 3> y0{};      ///< filter state at sample `first - 1`
  std::size_t first = 1;           ///< first predicted sample (>= delay + 1)
  int delay = 0;                   ///< samples

  std::size_t rows() const { return n > first ? n - first : 0; }
  std::size_t size() const { return rows() * channels.size(); }
  /// theta = [log g]; pred: rows() x channels, row-major.
  template <typename T>
  void predict(const T* theta, T* pred) const {
    using std::exp;
    const T g = exp(theta[0]);
    std::array<T, 3> y{T(y0[0]), T(y0[1]), T(y0[2])};
    const std::size_t C = channels.size();
    double last_dt = -1;
    T a = T(0);
    for (std::size_t k = first; k < n; ++k) {
      if (dt[k] != last_dt) a = lpf_gain(g, dt[k]), last_dt = dt[k];
      const double* uk = &u[3 * (k - std::size_t(delay))];
      for (int c = 0; c < 3; ++c) y[c] += a * (uk[c] - y[c]);
      T* out = pred + (k - first) * C;
      if (target == Target::Fext) {
        for (std::size_t c = 0; c < C; ++c) out[c] = y[channels[c]];
      } else {
        const PdisRow& p = pdis[k];
        for (std::size_t c = 0; c < C; ++c)
          out[c] = channels[c] == 0 ? p.cx * y[0] + p.cxz * y[2] : p.cy * y[1] + p.cyz * y[2];
      }
    }
  }
};

// ---------------------------------------------------------------------------------------
struct PolesModel {
  PoleShape shape = PoleShape::Real;
  GainModel gain;                  ///< poles -> gains (omega of the walk, control period)
  std::size_t n = 0;               ///< rows (ticks with a successor)
  std::vector<double> phi;         ///< n x 2 axes x 3 regressors [x_dis, xdot_dis, pd + p_dis]
  std::size_t size() const { return 2 * n; }
  template <typename T>
  void predict(const T* theta, T* pred) const {
    const std::array<T, 3> k = gain.gains(theta, shape);
    for (std::size_t i = 0; i < 2 * n; ++i) {
      const double* f = &phi[3 * i];
      pred[i] = k[0] * f[0] + k[1] * f[1] + k[2] * f[2];
    }
  }
};

// ---------------------------------------------------------------------------------------
struct JointModel {
  PoleShape shape = PoleShape::Real;
  bool closed_loop = false;        ///< simulate the COG (else replay the logged disturbance)
  bool predict_zmp = true;         ///< predict p_cmd (2 values per tick)
  bool predict_com = false;        ///< predict the COG (closed loop only)
  double mass = 0, gravity = 9.81;
  GainModel gain;                  ///< poles -> gains
  /// The logged command is p_ideal + pd before the tick's update pd += u dt (gait-sim);
  /// false: after it.
  bool cmd_before_update = true;
  std::size_t n = 0;
  std::vector<double> u;           ///< raw F_ext (24), n x 3
  std::vector<double> dt;          ///< period ending at each sample (dt[0]: nominal)
  std::vector<PdisRow> pdis;       ///< n
  std::vector<double> ideal_x, ideal_v, ideal_p;  ///< n x 2
  std::vector<double> xdis, vdis;  ///< n x 2 (replay)
  std::vector<double> lipm_c, lipm_s, omega;      ///< n: cosh/sinh(w dt_{k+1}), w of tick k
  std::vector<double> ideal_pdot;  ///< n x 2: slope of the ideal ZMP over [t_k, t_{k+1}) (first-order hold)
  std::array<double, 3> y0{};      ///< filter state before sample 0
  std::array<double, 2> pd0{};     ///< feedback state before sample 0
  std::array<double, 4> com0{};    ///< closed loop: x, y, vx, vy at sample 0
  /// Measured-ZMP target: the ZMP measured at tick k is the one commanded `zmp_lag`
  /// ticks before (a command is applied over the following period; gait-sim: 1).
  int zmp_lag = 0;

  std::size_t out_begin = 0;       ///< first tick with predictions (the model runs from 0)
  /// Closed loop, multiple shooting: every `reset_every` ticks (0: never) the simulated COG
  /// restarts from the logged state com_log (n x 4: x, y, vx, vy), so that the drift the
  /// sensor noise causes in the simulated plant stays bounded.
  std::size_t reset_every = 0;
  std::vector<double> com_log;

  /// The measured-ZMP target: the prediction is the realised ZMP (saturated), not the command.
  bool zmp_realised = false;
  /// Saturation (sim/support.h): the support polygons and the polygon of each tick (n);
  /// empty: the command is realised as it is.
  std::vector<sim::Polygon> support;
  std::vector<std::size_t> support_of;

  int per_tick() const { return (predict_zmp ? 2 : 0) + (predict_com ? 2 : 0); }
  std::size_t size() const { return (n - out_begin) * std::size_t(per_tick()); }
  /// theta = [log g, pole parameters (3)]; pred per tick: [p_cmd x, y][, com x, y].
  template <typename T>
  void predict(const T* theta, T* pred) const {
    using std::exp;
    const T g = exp(theta[0]);
    const std::array<T, 3> k = gain.gains(theta + 1, shape);
    std::array<T, 3> y{T(y0[0]), T(y0[1]), T(y0[2])};
    std::array<T, 2> pd{T(pd0[0]), T(pd0[1])};
    std::array<T, 2> x{T(com0[0]), T(com0[1])}, v{T(com0[2]), T(com0[3])};
    const int P = per_tick();
    const std::size_t lag = std::size_t(zmp_lag);
    std::vector<T> hist(lag > 0 ? 2 * lag : 0);  // ring of the last `lag` commands
    for (std::size_t i = 0; i < hist.size(); ++i) hist[i] = T(ideal_p[i % 2] + pd0[i % 2]);
    double last_dt = -1;
    T a = T(0);
    for (std::size_t t = 0; t < n; ++t) {
      if (dt[t] != last_dt) a = lpf_gain(g, dt[t]), last_dt = dt[t];
      if (closed_loop && reset_every > 0 && t > 0 && t % reset_every == 0)
        for (int ax = 0; ax < 2; ++ax) x[ax] = T(com_log[4 * t + std::size_t(ax)]), v[ax] = T(com_log[4 * t + 2 + std::size_t(ax)]);
      const double* ut = &u[3 * t];
      for (int c = 0; c < 3; ++c) y[c] += a * (ut[c] - y[c]);
      const PdisRow& pr = pdis[t];
      const T pf[2] = {pr.cx * y[0] + pr.cxz * y[2], pr.cy * y[1] + pr.cyz * y[2]};
      const bool emit = t >= out_begin;
      T* out = pred + (emit ? t - out_begin : 0) * std::size_t(P);
      const double h = t + 1 < n ? dt[t + 1] : dt[t];  // the tick's period
      std::array<T, 2> p_cmd, uu;
      for (int ax = 0; ax < 2; ++ax) {  // the controller: estimator, feedback
        const std::size_t i = 2 * t + std::size_t(ax);
        T xd, vd;
        if (closed_loop) {
          xd = x[ax] - ideal_x[i];
          vd = v[ax] - ideal_v[i];
        } else {
          xd = T(xdis[i]);
          vd = T(vdis[i]);
        }
        const T z = pd[ax] + pf[ax];
        uu[ax] = k[0] * xd + k[1] * vd + k[2] * z;
        if (cmd_before_update) {
          p_cmd[ax] = ideal_p[i] + pd[ax];
          pd[ax] += h * uu[ax];
        } else {
          pd[ax] += h * uu[ax];
          p_cmd[ax] = ideal_p[i] + pd[ax];
        }
      }
      const std::array<T, 2> p_real = realised(t, p_cmd);
      const std::array<T, 2>& shown = zmp_realised ? p_real : p_cmd;
      for (int ax = 0; ax < 2; ++ax) {
        const std::size_t i = 2 * t + std::size_t(ax);
        int o = 0;
        if (predict_zmp) {
          if (lag == 0) {
            if (emit) out[o + ax] = shown[ax];
          } else {
            T& slot = hist[2 * (t % lag) + std::size_t(ax)];
            if (emit) out[o + ax] = slot;
            slot = shown[ax];
          }
          o += 2;
        }
        if (predict_com && emit) out[o + ax] = x[ax];
        if (closed_loop) {  // plant over [t_k, t_{k+1}): exact, F held, the ZMP ramping (first-order hold)
          const double w = omega[t];
          const bool saturated = std::abs(value_of(p_real[ax]) - value_of(p_cmd[ax])) > 1e-12;  // as the plant
          const T q = p_real[ax] - ut[ax] / (mass * w * w);
          const T qdot = saturated ? T(0) : ideal_pdot[i] + (cmd_before_update ? uu[ax] : T(0));
          const T e = x[ax] - q, f = v[ax] - qdot;
          const T xn = q + qdot * h + e * lipm_c[t] + f / w * lipm_s[t];
          v[ax] = qdot + e * w * lipm_s[t] + f * lipm_c[t];
          x[ax] = xn;
        }
      }
    }
  }

  /// The ZMP realised over [t_k, t_{k+1}) for the command p: saturated to the support of
  /// tick k (sim::Polygon::projection_at, the plant's saturation) when one is given.
  template <typename T>
  std::array<T, 2> realised(std::size_t t, const std::array<T, 2>& p) const {
    if (support.empty()) return p;
    const sim::Affine2 m = support[support_of[t]].projection_at({value_of(p[0]), value_of(p[1])});
    return {m.A(0, 0) * p[0] + m.A(0, 1) * p[1] + m.b(0), m.A(1, 0) * p[0] + m.A(1, 1) * p[1] + m.b(1)};
  }
};

}  // namespace gaitkit::fit
