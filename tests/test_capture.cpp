// The capturability envelope (capture/): the capture point's closed form and the push
// load against the LIPM plant, 0-step capturability against the support polygon, the
// N-step regions against a brute force over discretised step sequences (and random ZMP
// histories), and the envelope against the closed loop: no strategy recovers a push the
// envelope calls not capturable.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gaitkit/capture/envelope.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/contact.h"
#include "gaitkit/sim/lipm_plant.h"
#include "gaitkit/sim/sweep.h"
#include "support/test_support.h"

using namespace gaitkit;

namespace {

constexpr double kPi = 3.14159265358979323846;

const robot::Robot& the_robot() {
  static const robot::Robot r = robot::load_robot((test::source_dir() / "data/robots/robot.json").string());
  return r;
}
const plan::Footsteps& straight() {
  static const plan::Footsteps f = plan::load_footsteps((test::source_dir() / "data/plans/straight.json").string());
  return f;
}
const plan::Plan& straight_plan() {
  static const plan::Plan p = plan::plan_analytic(straight());
  return p;
}
double ss_start(int step) { return sim::reference_onset(straight_plan(), step); }

// the bounding box of a foot's sole on axis a, about its position (from the polygon's vertices)
std::array<double, 2> sole_box(const plan::Step& st, int a) {
  std::array<double, 2> b{INFINITY, -INFINITY};
  const sim::Polygon sole = sim::sole_polygon(the_robot(), st);  // (not a range-for over a temporary's member)
  for (const auto& v : sole.vertices())
    b = {std::min(b[0], v(a) - st.position(a)), std::max(b[1], v(a) - st.position(a))};
  return b;
}

}  // namespace

TEST(CapturePoint, ClosedFormIsTheLipmWithTheZmpHeld) {
  // x(t) = p + (x0 - p) cosh(wt) + v0/w sinh(wt): xi(t) = x + v/w
  const double w = 3.5, p = 0.03, x0 = 0.1, v0 = 0.4, t = 0.37;
  const double x = p + (x0 - p) * std::cosh(w * t) + v0 / w * std::sinh(w * t);
  const double v = (x0 - p) * w * std::sinh(w * t) + v0 * std::cosh(w * t);
  EXPECT_NEAR(capture::capture_point_after(capture::capture_point(x0, v0, w), p, w, t), capture::capture_point(x, v, w),
              1e-12);
}

// The push's shift against the plant: with the ZMP held, xi(t) - (free motion) = e^{w (t - t_b)} shift.
TEST(CapturePoint, PushShiftIsWhatTheLipmPlantApplies) {
  const auto& walk = straight();
  const auto& plan = straight_plan();
  const double dt = 0.001;
  for (auto profile : {sim::Profile::Rectangle, sim::Profile::HalfSine}) {
    for (double onset : {0.2, 0.2004}) {  // on a tick and between ticks
      const sim::SimPush push = sim::SimPush::with_impulse(30, onset, 0.1, 0.7, profile);
      sim::LipmPlant plant(the_robot(), dt, {});
      plant.reset(walk, plan);  // the initial rest: both feet, the ZMP at 0 inside them
      const double w = plan.segments().front().spec.omega;
      const capture::PushLoad load = capture::sampled_push_load(push, dt, the_robot().mass, w);
      // the first period with force is the one holding the onset (its share of the push;
      // also for the half-sine, whose mean over its first period is not zero)
      EXPECT_NEAR(load.t_begin, 0.2, 1e-12);
      EXPECT_GT(load.t_end, onset + 0.099);
      std::array<double, 2> xi0{};
      const int n = 400;
      for (int k = 0; k < n; ++k) {
        if (k == int(std::llround(load.t_begin / dt)))
          for (int a = 0; a < 2; ++a) xi0[a] = plant.truth().x[a] + plant.truth().v[a] / w;
        sim::ZmpCommand cmd;
        cmd.held = true;
        cmd.p = {0.0, 0.0};
        plant.measure(push.applied_force(std::size_t(k), dt));
        plant.advance(cmd, push.applied_force(std::size_t(k), dt));
      }
      const double t_end = n * dt;
      for (int a = 0; a < 2; ++a) {
        const double xi = plant.truth().x[a] + plant.truth().v[a] / w;
        const double free = capture::capture_point_after(xi0[a], 0.0, w, t_end - load.t_begin);
        EXPECT_NEAR(xi - free, std::exp(w * (t_end - load.t_begin)) * load.shift(a), 1e-9);
      }
      // the shift is about the impulse / (m w) (slightly less: discounted over the push)
      const double impulse = push.impulse() / (the_robot().mass * w);
      EXPECT_LT(load.shift.norm(), impulse * 1.01);
      EXPECT_GT(load.shift.norm(), impulse * std::exp(-w * 0.1) * 0.99);
    }
  }
}

// 0-step capturable = the capture point inside the support polygon (no push; single
// supports of unyawed feet, where the envelope's box is the polygon); in double support the
// box contains the hull: inside the polygon implies 0-step capturable.
TEST(CaptureEnvelope, ZeroStepIsTheCapturePointInTheSupport) {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> u(-0.25, 0.25);
  const auto& plan = straight_plan();
  const capture::PushLoad none;
  int inside = 0, checked = 0;
  for (const auto& seg : plan.segments()) {
    if (seg.spec.phase == plan::Phase::Rest) continue;
    capture::PushLoad load = none;
    load.t_begin = load.t_end = seg.t_start + 0.5 * seg.spec.duration;
    const capture::CaptureSchedule s = capture::capture_schedule(straight(), plan, the_robot(), load.t_begin, {});
    const capture::CaptureEnvelope env = capture::capture_envelope(s, load, {});
    ASSERT_FALSE(env.regions.empty());
    const sim::Polygon poly = sim::support_polygon(the_robot(), straight(), s.stance);
    const Eigen::Vector2d centre = 0.5 * (poly.vertices()[0] + poly.vertices()[2]);
    for (int i = 0; i < 200; ++i) {
      const Eigen::Vector2d xi = centre + Eigen::Vector2d(u(rng), u(rng));
      const bool in_polygon = poly.contains(xi);
      const bool zero_step = env.regions[0].contains(xi);
      if (seg.spec.phase == plan::Phase::SS) {
        EXPECT_EQ(zero_step, in_polygon) << "t0 " << load.t_begin << " xi " << xi.transpose();
      } else if (in_polygon) {
        EXPECT_TRUE(zero_step);
      }
      inside += in_polygon;
      ++checked;
    }
  }
  EXPECT_GT(inside, checked / 10);
  EXPECT_LT(inside, checked * 9 / 10);
}

namespace {

// Brute force on one axis: every step sequence on a grid of `grid` positions per moving step
// (over its range about the walk's step), the capture point simulated tick by tick under
// the push as the plant applies it, with the ZMP held at the low or the high edge of the
// support of the feet the walk has on the ground (or the kept double support after the
// k-th landing). Captured: the capture points reachable at tau (between the two extremes)
// meet the kept support there. Returns whether any sequence captures xi0.
struct Brute {
  const plan::Footsteps& walk;
  const plan::Plan& plan;
  const sim::SimPush& push;
  double dt, lock, reach;
  std::optional<double> max_step;
  int grid = 9;

  bool captures(int a, int k, double xi0_a, const std::function<double(double, double, double)>& zmp = {}) const {
    const double w = plan.segments().front().spec.omega, m = the_robot().mass;
    const std::size_t n = walk.steps.size();
    const std::vector<double> land = sim::landing_times(plan, n);
    // the first push tick and the steps landing after it
    std::int64_t k0 = 0;
    while (push.applied_force(std::size_t(k0), dt).head<2>().norm() == 0 && double(k0) * dt < push.onset + 1) ++k0;
    if (double(k0) * dt >= push.onset + 1) k0 = std::int64_t(std::ceil(push.onset / dt - 1e-9));
    const double t0 = double(k0) * dt;
    std::int64_t k_end = k0;
    for (std::int64_t j = k0; double(j) * dt < push.end() + 2 * dt; ++j)
      if (push.applied_force(std::size_t(j), dt).head<2>().norm() > 0) k_end = j + 1;
    std::vector<int> landings;
    for (std::size_t s = 2; s < n; ++s)
      if (land[s] > t0 + 1e-9) landings.push_back(int(s));
    if (k > int(landings.size())) return false;
    const std::vector<int> stance = sim::feet_in_contact(plan.segments()[plan.segment_at(t0)], plan.segment_at(t0), n);
    const int last = k == 0 ? -1 : landings[std::size_t(k) - 1];
    const double t_land = k == 0 ? t0 : land[std::size_t(last)];
    const std::int64_t k_land = std::llround(t_land / dt);
    const std::int64_t k_tau = std::max(k_land, k_end);
    const std::vector<int> kept = k == 0 ? stance : std::vector<int>{last - 1, last};
    // the moving steps among the first k landings
    std::vector<int> moving;
    for (int j = 0; j < k; ++j)
      if (land[std::size_t(landings[std::size_t(j)])] - t0 >= lock - 1e-9) moving.push_back(landings[std::size_t(j)]);
    std::vector<int> idx(moving.size(), 0);
    const plan::Plan& pl = plan;
    for (;;) {
      std::vector<double> c(n);
      for (std::size_t s = 0; s < n; ++s) c[s] = walk.steps[s].position(a);
      for (std::size_t j = 0; j < moving.size(); ++j)
        c[std::size_t(moving[j])] += -reach + 2 * reach * idx[j] / (grid - 1);
      bool ok = true;
      if (max_step)
        for (int j = 0; j < k; ++j) {
          const int s = landings[std::size_t(j)];
          if (std::abs(c[std::size_t(s)] - c[std::size_t(s) - 1]) > *max_step + 1e-12) ok = false;
        }
      if (ok) {
        const auto bounds = [&](const std::vector<int>& feet) {
          std::array<double, 2> b{INFINITY, -INFINITY};
          for (int f : feet) {
            const auto sb = sole_box(walk.steps[std::size_t(f)], a);
            b = {std::min(b[0], c[std::size_t(f)] + sb[0]), std::max(b[1], c[std::size_t(f)] + sb[1])};
          }
          return b;
        };
        const double e = std::exp(w * dt);
        std::array<double, 2> xi{xi0_a, xi0_a};  // ZMP at the high edge, at the low edge
        for (std::int64_t j = k0; j < k_tau; ++j) {
          const double t = double(j) * dt;
          std::vector<int> feet = kept;
          if (j < k_land) {
            const std::size_t sg = pl.segment_at(t + 0.5 * dt);
            feet = sim::feet_in_contact(pl.segments()[sg], sg, n);
          }
          const auto b = bounds(feet);
          const double f = push.applied_force(std::size_t(j), dt)(a) / (m * w * w);
          if (zmp) {
            const double p = zmp(t, b[0], b[1]);
            xi[0] = (p - f) + (xi[0] - (p - f)) * e;
            xi[1] = xi[0];
          } else {
            xi[0] = (b[1] - f) + (xi[0] - (b[1] - f)) * e;
            xi[1] = (b[0] - f) + (xi[1] - (b[0] - f)) * e;
          }
        }
        const auto kb = bounds(kept);
        if (xi[0] <= kb[1] + 1e-9 && xi[1] >= kb[0] - 1e-9) return true;
      }
      std::size_t j = 0;
      while (j < idx.size() && ++idx[j] == grid) idx[j++] = 0;
      if (j == idx.size()) return false;
    }
  }
};

}  // namespace

// The N-step regions against the brute force, on random pushes, onsets, reaches and locks:
// every state the brute force captures is in the region (soundness), and every state the
// region holds by more than a rounding error is captured by some sequence of the grid
// (with no max_step: the grid holds a point of the segment between the corners).
TEST(CaptureEnvelope, NStepRegionsMatchBruteForceOverStepSequences) {
  std::mt19937_64 rng(17);
  std::uniform_real_distribution<double> u(0, 1);
  const auto& plan = straight_plan();
  const double dt = 0.002;  // (the brute force's cost; the envelope takes any period)
  int agree_in = 0, agree_out = 0;
  for (int trial = 0; trial < 24; ++trial) {
    const double onset = ss_start(2) + 2.4 * u(rng);
    const sim::SimPush push =
        sim::SimPush::with_impulse(60 * u(rng), onset, 0.05 + 0.15 * u(rng), 2 * kPi * u(rng),
                                   trial % 2 ? sim::Profile::Rectangle : sim::Profile::HalfSine);
    capture::CaptureLimits lim;
    lim.max_deviation = 0.03 + 0.25 * u(rng);
    lim.lock = trial % 3 == 0 ? 0.0 : 0.2;
    if (trial % 4 == 3) lim.max_step = 0.25 + 0.1 * u(rng);
    const double w = plan.segments().front().spec.omega;
    const capture::PushLoad load = capture::sampled_push_load(push, dt, the_robot().mass, w);
    const capture::CaptureSchedule s = capture::capture_schedule(straight(), plan, the_robot(), load.t_begin, lim);
    const capture::CaptureEnvelope env = capture::capture_envelope(s, load, lim);
    const Brute brute{straight(), plan, push, dt, lim.lock, *lim.max_deviation, lim.max_step};
    for (const auto& r : env.regions) {
      if (r.steps > 2) continue;  // (grid^3 sequences: k = 3 is checked below on fewer states)
      for (int a = 0; a < 2; ++a) {
        const double lo = r.xi0[a][0], hi = r.xi0[a][1];
        ASSERT_TRUE(std::isfinite(lo) && std::isfinite(hi));
        for (int i = 0; i < 6; ++i) {
          const double xi = lo - 0.05 + (hi - lo + 0.1) * u(rng);
          const bool analytic = xi >= lo && xi <= hi;
          const bool found = brute.captures(a, r.steps, xi);
          if (found) EXPECT_TRUE(xi >= lo - 1e-9 && xi <= hi + 1e-9) << "trial " << trial << " k " << r.steps;
          if (analytic && !lim.max_step && std::min(xi - lo, hi - xi) > 1e-9)
            EXPECT_TRUE(found) << "trial " << trial << " k " << r.steps << " axis " << a << " xi " << xi << " in ["
                               << lo << ", " << hi << "]";
          (analytic ? agree_in : agree_out) += analytic == found;
        }
        // the region's ends are sharp: just inside is captured, just outside is not
        if (!lim.max_step) {
          EXPECT_TRUE(brute.captures(a, r.steps, lo + 1e-7));
          EXPECT_TRUE(brute.captures(a, r.steps, hi - 1e-7));
        }
        EXPECT_FALSE(brute.captures(a, r.steps, lo - 1e-7));
        EXPECT_FALSE(brute.captures(a, r.steps, hi + 1e-7));
      }
    }
    if (trial < 4 && env.regions.size() > 3) {  // three steps, coarser grid, the region's ends
      Brute coarse = brute;
      coarse.grid = 5;
      const auto& r = env.regions[3];
      for (int a = 0; a < 2; ++a) {
        EXPECT_FALSE(coarse.captures(a, 3, r.xi0[a][1] + 1e-7));
        EXPECT_FALSE(coarse.captures(a, 3, r.xi0[a][0] - 1e-7));
        if (!lim.max_step) {
          EXPECT_TRUE(coarse.captures(a, 3, r.xi0[a][1] - 1e-7));
          EXPECT_TRUE(coarse.captures(a, 3, r.xi0[a][0] + 1e-7));
        }
      }
    }
  }
  EXPECT_GT(agree_in, 50);
  EXPECT_GT(agree_out, 50);
}

// Any ZMP history inside the support: random piecewise-constant ZMPs (switching every 10-50
// ms, anywhere in the support) with random feet never capture a state outside the region.
TEST(CaptureEnvelope, NoZmpHistoryCapturesOutsideTheRegion) {
  std::mt19937_64 rng(23);
  std::uniform_real_distribution<double> u(0, 1);
  const auto& plan = straight_plan();
  const double dt = 0.002;
  int captured = 0;
  for (int trial = 0; trial < 12; ++trial) {
    const double onset = ss_start(3) + 0.8 * u(rng);
    const sim::SimPush push = sim::SimPush::with_impulse(50 * u(rng), onset, 0.1, 2 * kPi * u(rng), sim::Profile::Rectangle);
    capture::CaptureLimits lim;
    lim.max_deviation = 0.1;
    const double w = plan.segments().front().spec.omega;
    const capture::PushLoad load = capture::sampled_push_load(push, dt, the_robot().mass, w);
    const capture::CaptureSchedule s = capture::capture_schedule(straight(), plan, the_robot(), load.t_begin, lim);
    const capture::CaptureEnvelope env = capture::capture_envelope(s, load, lim);
    Brute brute{straight(), plan, push, dt, lim.lock, *lim.max_deviation, {}};
    brute.grid = 3;
    for (const auto& r : env.regions) {
      if (r.steps > 2) continue;
      for (int a = 0; a < 2; ++a) {
        for (int i = 0; i < 8; ++i) {
          const double xi = r.xi0[a][0] - 0.03 + (r.xi0[a][1] - r.xi0[a][0] + 0.06) * u(rng);
          double p_frac = u(rng), next_switch = 0;
          const auto zmp = [&](double t, double lo, double hi) {
            if (t >= next_switch) p_frac = u(rng), next_switch = t + 0.01 + 0.04 * u(rng);
            return lo + p_frac * (hi - lo);
          };
          if (brute.captures(a, r.steps, xi, zmp)) {
            ++captured;
            EXPECT_TRUE(xi >= r.xi0[a][0] - 1e-9 && xi <= r.xi0[a][1] + 1e-9) << "trial " << trial;
          }
        }
      }
    }
  }
  EXPECT_GT(captured, 10);
}

// The undisturbed walk comes to rest with its own steps: capturable at every instant.
TEST(CaptureEnvelope, TheUndisturbedWalkIsCapturable) {
  const auto& plan = straight_plan();
  capture::CaptureLimits lim;
  lim.max_steps = 20;
  for (int i = 1; i * 0.05 < plan.t_end() - 0.01; ++i) {
    const double t = i * 0.05;
    const sim::SimPush none = sim::SimPush::with_impulse(0, t, 0.1, 0, sim::Profile::Rectangle);
    EXPECT_TRUE(capture::push_capturability(straight(), plan, the_robot(), none, 0.001, lim)) << "t " << t;
  }
  // a reach of zero and no push: the walk's own steps, still capturable
  lim.max_deviation = 0.0;
  const sim::SimPush none = sim::SimPush::with_impulse(0, ss_start(3) + 0.3, 0.1, 0, sim::Profile::Rectangle);
  EXPECT_TRUE(capture::push_capturability(straight(), plan, the_robot(), none, 0.001, lim));
}

// More reach, a shorter lock or more steps never shrink the envelope (its regions grow).
TEST(CaptureEnvelope, MonotoneInTheLimits) {
  const auto& plan = straight_plan();
  int capturable = 0, gained = 0;
  for (double onset : {0.1, 0.45, 0.6}) {
    for (double dir : {0.0, 90.0, 180.0, 270.0}) {
      for (double j = 0; j <= 80; j += 4) {
        const sim::SimPush push =
            sim::SimPush::with_impulse(j, ss_start(3) + onset, 0.1, dir * kPi / 180, sim::Profile::Rectangle);
        capture::CaptureLimits small;
        small.max_deviation = 0.1;
        capture::CaptureLimits big = small;
        big.max_deviation = 0.3;
        big.lock = 0.1;
        big.max_steps = 5;
        const auto a = capture::push_capturability(straight(), plan, the_robot(), push, 0.001, small);
        const auto b = capture::push_capturability(straight(), plan, the_robot(), push, 0.001, big);
        if (a) {
          EXPECT_TRUE(b.has_value()) << "onset " << onset << " dir " << dir << " J " << j;
          if (b) EXPECT_LE(*b, *a);
        }
        capturable += a.has_value();
        gained += b.has_value() && !a.has_value();
      }
    }
  }
  EXPECT_GT(capturable, 20);
  EXPECT_GT(gained, 5);
}

// With step timing, the region of each number of steps holds the fixed-timing regions of
// every walk whose single supports (the current one and the next) last a duration within
// the bounds: the same walk, re-timed after t0.
TEST(CaptureEnvelope, TimingRegionsHoldEveryTimingWithinTheBounds) {
  std::mt19937_64 rng(29);
  std::uniform_real_distribution<double> u(0, 1);
  const auto& walk = straight();
  const auto& plan = straight_plan();
  const double dt = 0.001;
  const capture::Interval bounds{0.45, 0.95};
  int checked = 0;
  for (int trial = 0; trial < 30; ++trial) {
    const int stance = 3 + trial % 3;
    const double t_ss = ss_start(stance);
    const double onset = t_ss + 0.4 * u(rng);
    const sim::SimPush push = sim::SimPush::with_impulse(50 * u(rng), onset, 0.1, 2 * kPi * u(rng), sim::Profile::Rectangle);
    capture::CaptureLimits lim;
    lim.single_support = bounds;
    const double w = plan.segments().front().spec.omega;
    const capture::PushLoad load = capture::sampled_push_load(push, dt, the_robot().mass, w);
    const capture::CaptureEnvelope timed =
        capture::capture_envelope(capture::capture_schedule(walk, plan, the_robot(), load.t_begin, lim), load, lim);
    capture::CaptureLimits fixed = lim;
    fixed.single_support.reset();
    fixed.lock = lim.lock;
    for (int i = 0; i < 6; ++i) {
      // the current single support at least as long as what has passed, on the tick grid
      const double elapsed = load.t_begin - t_ss;
      const double d1 = std::round((std::max(bounds[0], elapsed + dt) + (bounds[1] - std::max(bounds[0], elapsed + dt)) * u(rng)) / dt) * dt;
      const double d2 = std::round((bounds[0] + (bounds[1] - bounds[0]) * u(rng)) / dt) * dt;
      if (d1 <= elapsed) continue;
      plan::Footsteps re = walk;
      re.steps[std::size_t(stance)].single_support = d1;
      re.steps[std::size_t(stance) + 1].single_support = d2;
      const plan::Plan re_plan = plan::plan_analytic(re);
      ASSERT_NEAR(sim::reference_onset(re_plan, stance), t_ss, 1e-12);
      const capture::CaptureEnvelope one =
          capture::capture_envelope(capture::capture_schedule(re, re_plan, the_robot(), load.t_begin, fixed), load, fixed);
      ASSERT_EQ(one.regions.size(), timed.regions.size());
      for (std::size_t k = 0; k < one.regions.size(); ++k)
        for (int a = 0; a < 2; ++a) {
          const auto& o = one.regions[k].xi0[a];
          const auto& t = timed.regions[k].xi0[a];
          EXPECT_LE(t[0], o[0] + 1e-12) << "trial " << trial << " k " << k << " d " << d1 << ", " << d2;
          EXPECT_GE(t[1], o[1] - 1e-12) << "trial " << trial << " k " << k << " d " << d1 << ", " << d2;
          ++checked;
        }
    }
    // and it is not much wider than the union of the timings (the cells' widening)
    for (std::size_t k = 1; k < timed.regions.size(); ++k)
      for (int a = 0; a < 2; ++a) EXPECT_LT(timed.regions[k].xi0[a][1] - timed.regions[k].xi0[a][0], 3.0);
  }
  EXPECT_GT(checked, 500);
}

namespace {

// Cells of the README's sweep (straight.json, the default robot and controller) run in
// closed loop with every strategy; each recovered cell must lie inside the envelope taken
// with every step the walk has left (the closed loop may use them all).
struct Check {
  int runs = 0, recovered = 0, capturable = 0, beyond_three = 0, timing_recovered = 0, timing_beyond_fixed = 0;
};
Check check_cells(const std::vector<std::array<double, 3>>& cells) {  // impulse, onset, direction
  const auto& plan = straight_plan();
  Check out;
  sim::SimConfig cfg;
  capture::CaptureLimits all, three;
  all.max_deviation = three.max_deviation = cfg.max_deviation;
  all.lock = three.lock = cfg.lock;
  all.max_steps = 20;
  const double t_ref = ss_start(3);
  sim::RunOptions ro;
  ro.early_stop = true;
  for (const auto& [j, onset, dir] : cells) {
    const sim::SimPush push = sim::SimPush::with_impulse(j, t_ref + onset, 0.1, dir * kPi / 180, sim::Profile::Rectangle);
    const auto cap = capture::push_capturability(straight(), plan, the_robot(), push, cfg.dt, all);
    const auto cap3 = capture::push_capturability(straight(), plan, the_robot(), push, cfg.dt, three);
    out.capturable += cap.has_value();
    out.beyond_three += cap.has_value() && !cap3.has_value();
    for (auto st : {sim::Strategy::Combined, sim::Strategy::Feedback, sim::Strategy::Step}) {
      cfg.strategy = st;
      const sim::SimResult res = sim::simulate(straight(), the_robot(), push, cfg, {}, ro);
      ++out.runs;
      out.recovered += res.recovered;
      EXPECT_TRUE(!res.recovered || cap.has_value())
          << to_string(st) << " recovers J " << j << " N s at onset " << onset << " s, direction " << dir
          << " deg, outside the envelope";
    }
    // the timing strategy, against the envelope with its bounds on the step times
    cfg.strategy = sim::Strategy::Timing;
    const sim::SimResult res = sim::simulate(straight(), the_robot(), push, cfg, {}, ro);
    capture::CaptureLimits timed = all;
    timed.single_support = {cfg.timing.min_single_support, cfg.timing.max_single_support};
    out.timing_recovered += res.recovered;
    out.timing_beyond_fixed += res.recovered && !cap.has_value();
    if (!res.recovered || cap.has_value()) continue;  // (the envelope with timing holds the fixed-timing one)
    const auto cap_timed = capture::push_capturability(straight(), plan, the_robot(), push, cfg.dt, timed);
    EXPECT_TRUE(cap_timed.has_value())
        << "timing recovers J " << j << " N s at onset " << onset << " s, direction " << dir
        << " deg, outside the envelope with its step times";
  }
  return out;
}

}  // namespace

TEST(CaptureEnvelope, NoSimulatedRecoveryOutsideTheEnvelopeOnRandomCells) {
  std::mt19937_64 rng(5);
  std::uniform_real_distribution<double> u(0, 1);
  std::vector<std::array<double, 3>> cells;
  for (int i = 0; i < 60; ++i) cells.push_back({80 * u(rng), 0.8 * u(rng), 360 * u(rng)});
  const Check c = check_cells(cells);
  std::printf("random cells: %d runs, %d recovered; %d of %zu pushes capturable (%d only with more than 3 steps); "
              "timing: %d recovered, %d of them beyond the fixed-timing envelope\n",
              c.runs, c.recovered, c.capturable, cells.size(), c.beyond_three, c.timing_recovered, c.timing_beyond_fixed);
  EXPECT_GT(c.recovered, c.runs / 5);
  EXPECT_LT(c.capturable, int(cells.size()));
}

// A subsample of the README grid (impulse 0:60:50 x onset 0:0.8:50 x 4 directions): every
// 37th cell (271 pushes, x 4 strategies; 37 is prime to the grid's strides, so the sample
// covers every onset, impulse and direction).
TEST(CaptureEnvelope, NoSimulatedRecoveryOutsideTheEnvelopeOnTheReadmeGrid) {
  const auto impulse = sim::parse_range("0:60:50"), onset = sim::parse_range("0:0.8:50");
  const std::vector<double> dirs{0, 90, 180, 270};
  std::vector<std::array<double, 3>> cells;
  std::size_t i = 0;
  for (double j : impulse)
    for (double o : onset)
      for (double d : dirs)
        if (i++ % 37 == 0) cells.push_back({j, o, d});
  const Check c = check_cells(cells);
  std::printf("README grid subsample: %d runs, %d recovered; %d of %zu pushes capturable (%d only with more than 3 steps); "
              "timing: %d recovered, %d of them beyond the fixed-timing envelope\n",
              c.runs, c.recovered, c.capturable, cells.size(), c.beyond_three, c.timing_recovered, c.timing_beyond_fixed);
  EXPECT_GT(c.recovered, c.runs / 4);
}
