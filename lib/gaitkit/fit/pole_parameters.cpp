#include "gaitkit/fit/pole_parameters.h"

#include <Eigen/LU>
#include <algorithm>
#include <cmath>

#include "gaitkit/control/feedback.h"
#include "gaitkit/io/error.h"

namespace gaitkit::fit {

std::vector<Pole> poles_from_theta(const double* th, PoleShape shape) {
  std::array<double, 3> re, im;
  poles_of_theta(th, shape, re, im);
  std::vector<Pole> p(3);
  for (int i = 0; i < 3; ++i) p[i].re = re[i], p[i].im = im[i];
  std::sort(p.begin(), p.end(), [](const Pole& a, const Pole& b) { return a.re != b.re ? a.re < b.re : a.im < b.im; });
  return p;
}

std::optional<std::array<double, 3>> theta_from_poles(const std::vector<std::complex<double>>& p, PoleShape& shape) {
  std::vector<std::complex<double>> c, r;
  for (const auto& z : p) (std::abs(z.imag()) > 1e-9 * (1 + std::abs(z)) ? c : r).push_back(z);
  if (c.empty() && r.size() == 3) {
    shape = PoleShape::Real;
    return std::array<double, 3>{std::log(-r[0].real()), std::log(-r[1].real()), std::log(-r[2].real())};
  }
  if (c.size() == 2 && r.size() == 1) {
    shape = PoleShape::Complex;
    return std::array<double, 3>{std::log(-c[0].real()), std::log(std::abs(c[0].imag())), std::log(-r[0].real())};
  }
  return std::nullopt;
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

std::vector<PoleStart> pole_starts(const std::vector<std::complex<double>>& guess, double omega,
                                   std::optional<PoleShape> only) {
  std::vector<std::vector<std::complex<double>>> sets;
  if (!guess.empty()) sets.push_back(guess);
  sets.push_back({-0.5, -omega, -20.0});
  sets.push_back({-1.0, -4.0, -10.0});
  sets.push_back({{-2.0, 2.0}, {-2.0, -2.0}, -10.0});
  sets.push_back({{-1.0, 1.0}, {-1.0, -1.0}, -20.0});
  std::vector<PoleStart> out;
  for (const auto& set : sets) {
    PoleShape shape;
    const std::optional<std::array<double, 3>> found = theta_from_poles(set, shape);
    if (!found) continue;
    const std::array<double, 3>& th = *found;
    auto push = [&](PoleShape sh, const std::array<double, 3>& t) {
      if (!only || *only == sh) out.push_back({t, sh});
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
  if (out.empty()) throw InputError("no start of the requested pole shape");
  return out;
}

}  // namespace gaitkit::fit
