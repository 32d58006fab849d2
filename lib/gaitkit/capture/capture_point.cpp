#include "gaitkit/capture/capture_point.h"

#include <cmath>

namespace gaitkit::capture {

double capture_point_after(double xi0, double p, double omega, double t) {
  return p + (xi0 - p) * std::exp(omega * t);
}

PushLoad sampled_push_load(const sim::SimPush& push, double dt, double mass, double omega) {
  PushLoad load;
  // the ticks that can carry force: from the one before its begin() to the one after its end()
  const auto first = std::int64_t(std::floor(push.begin() / dt)) - 1;
  const auto last = std::int64_t(std::ceil(push.end() / dt)) + 1;
  std::int64_t k_begin = -1, k_end = -1;
  for (std::int64_t k = std::max<std::int64_t>(first, 0); k <= last; ++k) {
    const Eigen::Vector3d f = push.applied_force(std::size_t(k), dt);  // as the closed loop applies it
    if (f.x() == 0 && f.y() == 0) continue;
    if (k_begin < 0) k_begin = k;
    k_end = k + 1;
  }
  if (k_begin < 0) {  // no force: the tick at or after the onset
    std::int64_t k = std::max<std::int64_t>(first, 0);
    while (double(k) * dt < push.onset) ++k;
    load.t_begin = load.t_end = double(k) * dt;
    return load;
  }
  load.t_begin = double(k_begin) * dt;
  load.t_end = double(k_end) * dt;
  // each held force f_k adds f_k / (m w^2) (e^{-w (k dt - t_b)} - e^{-w ((k + 1) dt - t_b)})
  const double gain = 1.0 / (mass * omega * omega);
  for (std::int64_t k = k_begin; k < k_end; ++k) {
    const Eigen::Vector3d f = push.applied_force(std::size_t(k), dt);
    const double a = double(k - k_begin) * dt, b = double(k + 1 - k_begin) * dt;
    load.shift += gain * (std::exp(-omega * a) - std::exp(-omega * b)) * f.head<2>();
  }
  return load;
}

}  // namespace gaitkit::capture
