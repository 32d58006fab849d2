// The closed loop (sim/closed_loop.h) on the LIPM plant: feedback poles, estimator,
// selector (E12), stepping rules, strategies, determinism.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>

#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/sweep.h"
#include "support/sim_runs.h"

using namespace gaitkit;
using test::default_robot;
using test::run;
using test::ss_start;
using test::walk;

// Without saturation and noise, a small disturbance decays with the requested poles:
// a least-squares fit of z(k+1) = Phi z(k) on the logged disturbance state after the push.
TEST(SimFeedback, SmallDisturbanceDecaysWithTheRequestedPoles) {
  const auto f = walk();
  const double w = std::sqrt(9.81 / 0.81);
  for (auto poles : {std::array<double, 3>{-2, -w, -8}, std::array<double, 3>{-1.5, -5, -12}}) {
    sim::SimConfig cfg;
    cfg.strategy = sim::Strategy::Feedback;
    cfg.poles = control::Poles{poles[0], poles[1], poles[2]};
    cfg.lpf_cutoff = 300;
    const double onset = ss_start(f, 3) + 0.1;
    const auto push = sim::SimPush::with_impulse(3.0, onset, 0.05, 0.3, sim::Profile::Rectangle);
    sim::SimResult res;
    const auto log = run(f, push, cfg, &res);
    ASSERT_TRUE(res.recovered);
    std::vector<Eigen::Vector3d> zs;
    for (const auto& t : log)
      if (t.t > onset + 0.1 && t.t < onset + 1.6) zs.push_back({t.x_dis[0], t.xdot_dis[0], t.z_dis[0]});
    Eigen::MatrixXd X(3, zs.size() - 1), Y(3, zs.size() - 1);
    for (std::size_t i = 0; i + 1 < zs.size(); ++i) X.col(i) = zs[i], Y.col(i) = zs[i + 1];
    const Eigen::Matrix3d Phi = (X * X.transpose()).ldlt().solve(X * Y.transpose()).transpose();
    Eigen::EigenSolver<Eigen::Matrix3d> es(Phi);
    std::vector<double> got;
    for (int i = 0; i < 3; ++i) got.push_back(std::log(std::abs(es.eigenvalues()(i))) / cfg.dt);
    std::sort(got.begin(), got.end());
    std::sort(poles.begin(), poles.end());
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(got[i], poles[i], 0.01 * std::abs(poles[i])) << "pole " << i;
  }
}

TEST(SimEstimator, ConvergesToThePushWithTheLpfTimeConstant) {
  const auto f = walk();
  sim::SimConfig cfg;
  cfg.strategy = sim::Strategy::Feedback;
  cfg.lpf_cutoff = 15;
  const double onset = ss_start(f, 3);
  const auto push = sim::SimPush::with_impulse(20, onset, 0.5, 0.0, sim::Profile::Rectangle);  // 40 N for 0.5 s
  const auto log = run(f, push, cfg);
  for (const auto& t : log) {
    if (t.t < onset - 1e-9) EXPECT_LE(t.fext.norm(), 1e-6) << "t " << t.t;  // standing/walking: zero
    const double k = std::round((t.t - onset) / cfg.dt);
    if (k >= 0 && t.t < onset + 0.5 - 1e-9) {
      const double expected = 40.0 * (1 - std::pow(std::exp(-cfg.lpf_cutoff * cfg.dt), k + 1));
      EXPECT_NEAR(t.fext.x(), expected, 1e-6) << "t " << t.t;
      EXPECT_NEAR(t.fext_raw.x(), 40.0, 1e-6);
    }
  }
  // at one time constant after the onset: 63 %
  const auto& at_tau = log[std::size_t(std::llround((onset + 1.0 / 15) / cfg.dt))];
  EXPECT_NEAR(at_tau.fext.x() / 40.0, 1 - std::exp(-1.0), 0.01);
}

TEST(SimEstimator, StandingStillIsZeroUpToNoise) {
  const auto f = walk();
  sim::SimConfig cfg;
  cfg.sensors.force = {3.0, 0, 0};
  cfg.sensors.imu = {0.05, 0, 0};
  cfg.lpf_cutoff = 10;
  const auto log = run(f, std::nullopt, cfg);
  double sum = 0, sum2 = 0;
  for (const auto& t : log) sum += t.fext.x(), sum2 += t.fext.x() * t.fext.x();
  const double n = double(log.size()), mean = sum / n, sd = std::sqrt(sum2 / n - mean * mean);
  // white noise of the raw estimate: sqrt(2 * 3^2 + (58 * 0.05)^2) ~ 5 N, filtered by ~sqrt(g dt / 2)
  EXPECT_LT(std::abs(mean), 0.2);
  EXPECT_LT(sd, 1.0);
  EXPECT_GT(sd, 0.05);
}

// ERRATA E12: while stepping, the feedback keeps the selector at the bound.
TEST(SimSelector, CombinedStrategyKeepsTheSelectorAtTheBound) {
  const auto f = walk();
  sim::SimConfig cfg;
  cfg.shift_selector = true;  // hand the planner alpha e: the selector lands on the bound
  cfg.max_deviation.reset();  // no reach limit: every re-plan takes the whole share alpha
  cfg.replan_period = cfg.dt;
  const double onset = ss_start(f, 3) + 0.05;
  const auto push = sim::SimPush::with_impulse(18, onset, 0.1, 0.0, sim::Profile::Rectangle);
  sim::SimResult res;
  const auto log = run(f, push, cfg, &res);
  ASSERT_GT(res.replans, 0);
  int checked = 0;
  for (std::size_t i = 0; i + 1 < log.size(); ++i) {
    if (log[i].alpha[0] == 0) continue;
    // the tick after a re-plan: selector = (1 - alpha) e = bound, up to one tick of dynamics
    const double bound = (1 - log[i].alpha[0]) * log[i].selector[0];
    EXPECT_NEAR(log[i + 1].selector[0], bound, 5e-3) << "t " << log[i].t;
    ++checked;
  }
  EXPECT_GT(checked, 0);
  EXPECT_TRUE(res.recovered);
}

TEST(SimStepping, SmallPushKeepsStepsLargeEarlyPushMovesThemLockedFootStays) {
  const auto f = walk();
  sim::SimConfig cfg;
  const double t3 = ss_start(f, 3);
  sim::SimResult small, big, late;
  run(f, sim::SimPush::with_impulse(2, t3 + 0.05, 0.1, 0.0, sim::Profile::Rectangle), cfg, &small);
  EXPECT_TRUE(small.modified_steps.empty());
  EXPECT_EQ(small.replans, 0);
  EXPECT_TRUE(small.recovered);
  run(f, sim::SimPush::with_impulse(16, t3 + 0.05, 0.1, 0.0, sim::Profile::Rectangle), cfg, &big);
  ASSERT_FALSE(big.modified_steps.empty());
  EXPECT_EQ(big.modified_steps.front().index, 4);  // the swing foot of the SS on step 3
  EXPECT_GT(big.modified_steps.front().delta.x(), 0.03);
  // a push in the last 0.2 s of the SS: the swing foot (step 4) is locked
  cfg.lock = 0.2;
  run(f, sim::SimPush::with_impulse(16, t3 + 0.55, 0.1, 0.0, sim::Profile::Rectangle), cfg, &late);
  for (const auto& m : late.modified_steps) EXPECT_NE(m.index, 4);
}

TEST(SimDeterminism, SameSeedSameLogAndThreadIndependentSweep) {
  const auto f = walk(8);
  sim::SimConfig cfg;
  cfg.sensors.force = {2, 0.1, 0.002};
  cfg.sensors.imu = {0.05, 0.01, 0.001};
  cfg.sensors.seed = 42;
  const auto push = sim::SimPush::with_impulse(12, ss_start(f, 3), 0.1, 0.5, sim::Profile::HalfSine);
  const auto a = run(f, push, cfg), b = run(f, push, cfg);
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    ASSERT_EQ(a[i].x, b[i].x);
    ASSERT_EQ(a[i].fext, b[i].fext);
  }
  cfg.sensors.seed = 43;
  const auto c = run(f, push, cfg);
  EXPECT_NE(a[500].fext, c[500].fext);

  sim::SweepAxes axes;
  axes.impulse = {4, 14};
  axes.onset = {0.0, 0.4};
  axes.direction_deg = {0, 90};
  axes.strategy = {sim::Strategy::Combined, sim::Strategy::Feedback};
  const auto r1 = sim::run_sweep(f, default_robot(), axes, cfg, 1);
  const auto r2 = sim::run_sweep(f, default_robot(), axes, cfg, 2);
  ASSERT_EQ(r1.size(), 16u);
  for (std::size_t i = 0; i < r1.size(); ++i) {
    EXPECT_EQ(r1[i].recovered, r2[i].recovered);
    EXPECT_EQ(r1[i].peak_zmp_deviation, r2[i].peak_zmp_deviation);
    EXPECT_EQ(r1[i].fall_time, r2[i].fall_time);
  }
}

TEST(SimStrategies, CombinedRecoversWhereFeedbackAloneFalls) {
  const auto f = walk();
  const auto push = sim::SimPush::with_impulse(31, ss_start(f, 3) + 0.07, 0.1, 0.0, sim::Profile::Rectangle);
  sim::SimConfig cfg;
  sim::SimResult comb, fb, none;
  run(f, push, cfg, &comb);
  cfg.strategy = sim::Strategy::Feedback;
  run(f, push, cfg, &fb);
  cfg.strategy = sim::Strategy::None;
  run(f, push, cfg, &none);
  EXPECT_TRUE(comb.recovered);
  EXPECT_FALSE(fb.recovered);
  EXPECT_FALSE(none.recovered);
  EXPECT_TRUE(none.fall_time.has_value());
}

