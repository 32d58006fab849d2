#include "gaitkit/plan/sampler.h"

#include <cmath>
#include <cstdio>

#include "gaitkit/io/error.h"
#include "gaitkit/io/text.h"

namespace gaitkit::plan {

namespace {
constexpr double kGridTol = 1e-9;  // relative tolerance deciding that T is on the grid
}

void check_sampling_period(const Plan& plan, double dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("the sampling period must be a positive number");
  const double span = plan.t_end() - plan.t_begin();
  char span_text[32];  // the sum of the phases, without its rounding noise (6.9, not 6.8999999999999995)
  std::snprintf(span_text, sizeof span_text, "%.12g s", span);
  const std::string dts = io::format_number(dt) + " s", spans = span_text;
  if (dt > span * (1 + kGridTol)) throw InputError("the sampling period " + dts + " is longer than the walk (" + spans + ")");
  const double ratio = span / dt;
  if (std::abs(ratio - std::round(ratio)) > kGridTol * std::max(1.0, ratio))
    throw InputError("the sampling period " + dts + " does not divide the duration of the walk, " + spans +
                     " (the last interval would be shorter)");
}

Sampler::Sampler(const Plan& plan, double dt, std::size_t first) : plan_(plan), dt_(dt), t0_(plan.t_begin()) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("expected a positive sampling period");
  const double span = plan.t_end() - t0_;
  const double ratio = span / dt;
  const double r = std::round(ratio);
  if (std::abs(ratio - r) <= kGridTol * std::max(1.0, ratio)) {
    grid_last_ = std::size_t(r);
    final_off_grid_ = false;
  } else {
    grid_last_ = std::size_t(std::floor(ratio));
    final_off_grid_ = true;
  }
  count_ = grid_last_ + 1 + (final_off_grid_ ? 1 : 0);
  if (first == 0 || first >= count_) {
    enter(0, 0.0);
    k_ = std::min(first, count_);
    return;
  }
  // the segment of sample `first - 1` as next() would have reached it, then on as usual
  const double t = t0_ + double(first - 1) * dt_;
  const auto& segs = plan_.segments();
  std::size_t j = 0;
  while (j + 1 < segs.size() && t >= segs[j].t_end() - kGridTol * dt_) ++j;
  enter(j, t - segs[j].t_start);
  k_ = first;
}

void Sampler::enter(std::size_t seg, double tau) {
  seg_ = seg;
  const Segment& s = plan_.segments()[seg];
  const double w = s.spec.omega;
  eu_ = std::exp(w * (tau - s.spec.duration));
  es_ = std::exp(-w * tau);
  ru_ = std::exp(w * dt_);
  rs_ = 1.0 / ru_;
  since_sync_ = 0;
  next_boundary_ = s.t_end() - kGridTol * dt_;
  dz_rate_ = (s.spec.com_z_end - s.spec.com_z_start) / s.spec.duration;
}

bool Sampler::next(PlanState& out) {
  if (k_ >= count_) return false;
  const bool last_extra = final_off_grid_ && k_ == count_ - 1;
  const double t = last_extra ? plan_.t_end() : t0_ + double(k_) * dt_;
  const auto& segs = plan_.segments();
  if (k_ > 0) {
    if (t >= next_boundary_ && seg_ + 1 < segs.size()) {
      std::size_t j = seg_ + 1;
      while (j + 1 < segs.size() && t >= segs[j].t_end() - kGridTol * dt_) ++j;
      enter(j, t - segs[j].t_start);
    } else if (last_extra || ++since_sync_ >= kResync) {
      enter(seg_, t - segs[seg_].t_start);
    } else {
      eu_ *= ru_;
      es_ *= rs_;
    }
  }
  const Segment& s = segs[seg_];
  const double tau = t - s.t_start, w = s.spec.omega, w2 = w * w;
  out.t = t;
  out.segment = seg_;
  out.phase = s.spec.phase;
  for (int a = 0; a < 2; ++a) {
    const lipm::AxisSegment& ax = s.axis[a];
    const lipm::Poly& q = ax.particular();
    lipm::AxisState& st = out.axis[a];
    const double hu = ax.alpha() * eu_, hs = ax.beta() * es_;
    st.p = ax.zmp()(tau);
    st.x = q(tau) + hu + hs;
    st.v = q.d1(tau) + w * (hu - hs);
    st.a = w2 * (st.x - st.p);
  }
  out.com_z = s.spec.com_z_start + dz_rate_ * tau;
  ++k_;
  return true;
}

}  // namespace gaitkit::plan
