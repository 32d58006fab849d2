// Early stop (sim/early_stop.h): a run that ends once its outcome is decided reports the
// outcome and the peaks of the full-length run, bit for bit; the deviation model it
// predicts with is the closed loop; it applies only where its premises hold.
#include <gtest/gtest.h>

#include <cmath>

#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/sweep.h"
#include "support/test_support.h"

using namespace gaitkit;

namespace {

const robot::Robot& default_robot() {
  static const robot::Robot r = robot::load_robot((test::source_dir() / "data/robots/robot.json").string());
  return r;
}
const plan::Footsteps& straight() {
  static const plan::Footsteps f = plan::load_footsteps((test::source_dir() / "data/plans/straight.json").string());
  return f;
}
constexpr double kPi = 3.14159265358979323846;

sim::SimPush push_at(double impulse, double onset, double direction_deg) {
  const double t_ref = sim::reference_onset(plan::plan_analytic(straight()), 3);
  return sim::SimPush::with_impulse(impulse, t_ref + onset, 0.1, direction_deg * kPi / 180, sim::Profile::Rectangle);
}

}  // namespace

// The README maps' setting on a small grid: 7 impulses x 5 onsets x 4 directions x the
// three strategies. Outcomes, fall times, peaks, modified steps and re-plans agree exactly.
TEST(EarlyStop, SweepEqualsFullLengthOnASmallGrid) {
  sim::SweepAxes axes;
  axes.impulse = sim::parse_range("0:60:7");
  axes.onset = sim::parse_range("0:0.8:5");
  axes.direction_deg = {0, 90, 180, 270};
  axes.strategy = {sim::Strategy::Combined, sim::Strategy::Feedback, sim::Strategy::Step};
  std::vector<std::size_t> all(sim::sweep_size(axes));
  for (std::size_t i = 0; i < all.size(); ++i) all[i] = i;
  sim::SweepOptions early, full;
  early.threads = full.threads = 2;
  full.early_stop = false;
  const auto a = sim::run_sweep_cells(straight(), default_robot(), axes, sim::SimConfig{}, all, early);
  const auto b = sim::run_sweep_cells(straight(), default_robot(), axes, sim::SimConfig{}, all, full);
  ASSERT_EQ(a.size(), 420u);
  ASSERT_EQ(b.size(), 420u);
  int recovered = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].index, i);
    EXPECT_EQ(a[i].recovered, b[i].recovered) << "cell " << i;
    EXPECT_EQ(a[i].fall_time, b[i].fall_time) << "cell " << i;
    EXPECT_EQ(a[i].peak_zmp_deviation, b[i].peak_zmp_deviation) << "cell " << i;  // bits
    EXPECT_EQ(a[i].modified_steps, b[i].modified_steps) << "cell " << i;
    EXPECT_EQ(a[i].replans, b[i].replans) << "cell " << i;
    recovered += a[i].recovered;
  }
  EXPECT_GT(recovered, 100);
  EXPECT_LT(recovered, 350);
}

// Single runs: the early-stopped run reports what the full run does (both peaks, the final
// walk), ends earlier for most recovered cells, and never "decides" a fall.
TEST(EarlyStop, DecidedRunsReportTheFullRun) {
  sim::RunOptions early;
  early.early_stop = true;
  int decided = 0, recovered = 0;
  for (sim::Strategy s : {sim::Strategy::Combined, sim::Strategy::Feedback, sim::Strategy::Step})
    for (double impulse : {8.0, 16.0, 24.0, 32.0})
      for (double direction : {0.0, 90.0, 200.0})
        for (double onset : {0.05, 0.45}) {
          sim::SimConfig cfg;
          cfg.strategy = s;
          const auto push = push_at(impulse, onset, direction);
          const auto full = sim::simulate(straight(), default_robot(), push, cfg);
          const auto fast = sim::simulate(straight(), default_robot(), push, cfg, {}, early);
          ASSERT_FALSE(full.decided_at.has_value());
          EXPECT_EQ(fast.recovered, full.recovered);
          EXPECT_EQ(fast.fall_time, full.fall_time);
          EXPECT_EQ(fast.fall_reason, full.fall_reason);
          EXPECT_EQ(fast.peak_zmp_deviation, full.peak_zmp_deviation);
          EXPECT_EQ(fast.peak_cog_deviation, full.peak_cog_deviation);
          EXPECT_EQ(fast.replans, full.replans);
          ASSERT_EQ(fast.modified_steps.size(), full.modified_steps.size());
          for (std::size_t k = 0; k < fast.modified_steps.size(); ++k)
            EXPECT_EQ(fast.modified_steps[k].delta, full.modified_steps[k].delta);
          if (fast.decided_at) {
            ++decided;
            EXPECT_TRUE(fast.recovered);
            EXPECT_GE(*fast.decided_at, push.end());
            EXPECT_LT(fast.ticks, full.ticks);
          }
          recovered += full.recovered;
        }
  EXPECT_GT(decided, recovered / 2) << "early stop decided " << decided << " of " << recovered << " recovered runs";
}

// The recursion of DeviationModel is the closed loop: started from the logged deviation
// of a recovered run after its push, it follows the logged deviations to the end of the
// run within 1e-10 m (the header's claim; the rule keeps 1e-6).
TEST(EarlyStop, DeviationModelPredictsTheClosedLoop) {
  for (sim::Strategy s : {sim::Strategy::Feedback, sim::Strategy::Combined}) {
    sim::SimConfig cfg;
    cfg.strategy = s;
    const auto push = push_at(14, 0.1, 30);
    std::vector<sim::Tick> ticks;
    const auto res = sim::simulate(straight(), default_robot(), push, cfg, [&](const sim::Tick& t) { ticks.push_back(t); });
    ASSERT_TRUE(res.recovered);
    const plan::Plan plan = plan::plan_analytic(straight());
    const double w = plan.segments().front().spec.omega;
    const sim::ClosedLoop loop(straight(), default_robot(), cfg);
    const auto gains = control::sampled_gains_for_poles(loop.poles(), w, cfg.dt);
    const sim::DeviationModel model(w, cfg.dt, gains, control::LowPass(cfg.lpf_cutoff, cfg.dt).gain());
    const sim::Tick& last = ticks.back();  // the terminal state of the plan in use (re-planned or not)
    const std::size_t k0 = std::size_t(std::llround((push.end() + 1.0) / cfg.dt));  // 1 s after the push
    std::array<sim::Deviation, 2> d;
    for (int a = 0; a < 2; ++a)
      d[a] = {ticks[k0].x_dis[a], ticks[k0].xdot_dis[a], ticks[k0].z_dis[a] - ticks[k0].p_dis[a], ticks[k0].p_dis[a]};
    double worst = 0;
    for (std::size_t k = k0; k < ticks.size(); ++k) {
      for (int a = 0; a < 2; ++a) {
        worst = std::max({worst, std::abs(d[a].x - ticks[k].x_dis[a]), std::abs(d[a].v - ticks[k].xdot_dis[a]),
                          std::abs(d[a].pd - (ticks[k].z_dis[a] - ticks[k].p_dis[a]))});
        if (double(k) * cfg.dt < plan.t_end())
          model.step(d[a]);
        else
          model.step_held(d[a], last.ideal_x[a], last.ideal_v[a], last.ideal_p[a]);
      }
    }
    EXPECT_LT(worst, 1e-10) << sim::to_string(s);
    EXPECT_GT(std::abs(ticks[k0].x_dis[0]), 1e-4) << "(a deviation worth predicting)";
  }
}

// The rule needs its premises: ideal sensors, the linear feedback law.
TEST(EarlyStop, AppliesOnlyWithIdealSensorsAndTheLinearFeedback) {
  sim::RunOptions early;
  early.early_stop = true;
  const auto push = push_at(10, 0.1, 0);
  sim::SimConfig cfg;
  EXPECT_TRUE(sim::simulate(straight(), default_robot(), push, cfg, {}, early).decided_at.has_value());
  sim::SimConfig noisy = cfg;
  noisy.sensors.force = {0.5, 0, 0};
  EXPECT_FALSE(sim::simulate(straight(), default_robot(), push, noisy, {}, early).decided_at.has_value());
  sim::SimConfig biased = cfg;
  biased.sensors.imu = {0, 0.01, 0};
  EXPECT_FALSE(sim::simulate(straight(), default_robot(), push, biased, {}, early).decided_at.has_value());
  sim::SimConfig limit = cfg;
  limit.limit_poles = true;
  EXPECT_FALSE(sim::simulate(straight(), default_robot(), push, limit, {}, early).decided_at.has_value());
  // and without a push nothing is decided: the peaks of an undisturbed run are rounding
  EXPECT_FALSE(sim::simulate(straight(), default_robot(), std::nullopt, cfg, {}, early).decided_at.has_value());
}
