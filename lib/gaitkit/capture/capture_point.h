#pragma once
// The capture point of the LIPM and its closed-form motion (Koolen et al. 2012, Part 1,
// Sec. III; the DCM of Englsberger et al.): per axis, with the ZMP p and a horizontal
// force f on the COG,
//   x'' = w^2 (x - p) + f / m,     xi = x + x' / w,     xi' = w (xi - p) + f / (m w),
// so with p held at a fixed point and no force  xi(t) = p + (xi0 - p) e^{w t}: the capture
// point runs away from the ZMP exponentially, and x converges to xi when p = xi.
//
// Any ZMP history p(s) in a convex set S over [0, t] moves xi(t) like one constant ZMP
// p_bar in S: xi(t) = e^{wt} xi0 - w Int e^{w(t-s)} p(s) ds + load, and the weights
// w e^{w(t-s)} integrate to e^{wt} - 1, so the integral is (e^{wt} - 1) p_bar with p_bar
// in S. The envelope (envelope.h) rests on this.
//
// The push's share of xi(t) is Int_{t_b}^{t} e^{w(t-s)} f(s) / (m w) ds = e^{w(t - t_b)} shift
// once the force is over, with shift = Int e^{-w(s - t_b)} f(s) / (m w) ds: the push acts like
// an instantaneous jump of the capture point by `shift` at its start t_b. The closed loop
// holds over each control period [k dt, (k + 1) dt) the profile's mean over it
// (SimPush::applied_force); the shift is computed for that force, so the envelope speaks of
// the push the simulation applies.
#include <Eigen/Core>

#include "gaitkit/sim/push_profile.h"

namespace gaitkit::capture {

/// xi = x + v / w.
inline double capture_point(double x, double v, double omega) { return x + v / omega; }

/// xi(t) = p + (xi0 - p) e^{w t}: the capture point after t with the ZMP held at p and no force.
double capture_point_after(double xi0, double p, double omega, double t);

/// A push as the capture point feels it: the force acts on [t_begin, t_end) (ticks of the
/// control period), and shift = Int_{t_begin}^{t_end} e^{-w (s - t_begin)} f(s) / (m w) ds
/// per axis, m: for t >= t_end the push has added e^{w (t - t_begin)} shift to xi(t).
struct PushLoad {
  double t_begin = 0, t_end = 0;
  Eigen::Vector2d shift = Eigen::Vector2d::Zero();
};

/// The load of `push` as the closed loop applies it: push.applied_force(k, dt) held over
/// each control period dt (horizontal components). t_begin is the first tick with a
/// non-zero force, the one whose period holds begin() (the tick at or after the onset
/// for a push of zero impulse, then t_end = t_begin).
PushLoad sampled_push_load(const sim::SimPush& push, double dt, double mass, double omega);

}  // namespace gaitkit::capture
