// The closed loop (sim/closed_loop.h) on the LIPM plant: feedback poles, estimator,
// selector (E12), stepping rules, strategies, determinism; the push it applies (the
// profile's mean over each control period), on the LIPM and the multibody plant.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <algorithm>
#include <cmath>

#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/plant_choice.h"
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


namespace {

constexpr double kPi = 3.14159265358979323846;

// Pushes at 30 deg (both horizontal components), with the impulse each must deliver worked
// out from its definition: onsets the 3.0500000000000003 (= 3050 dt as the loop
// computes it, its end an ulp past the tick at 3.15 s: sampled at the ticks, the rectangle
// was pushed on 101 of them), on the tick grid (3.2 = 3200 dt) and between ticks;
// durations 0.1, 0.05, 0.0125 and 0.0105 s (not a multiple of dt); a rectangle (peak x
// duration), a half-sine (2 / pi x peak x duration) and a series (its trapezoids; linear
// between samples, starting with a jump 10 % of the duration after the onset, a vertical
// component too).
struct ImpulseCase {
  sim::SimPush push;
  Eigen::Vector3d expected;
};

std::vector<ImpulseCase> impulse_cases() {
  const double dir = 30 * kPi / 180, peak = 240;
  const Eigen::Vector3d u(std::cos(dir), std::sin(dir), 0.0);
  std::vector<ImpulseCase> cases;
  for (double onset : {3.0500000000000003, 3.2, 3.12345678})
    for (double d : {0.1, 0.05, 0.0125, 0.0105}) {
      sim::SimPush p;
      p.onset = onset;
      p.duration = d;
      p.magnitude = peak;
      p.direction = dir;
      cases.push_back({p, peak * d * u});
      p.profile = sim::Profile::HalfSine;
      cases.push_back({p, 2 / kPi * peak * d * u});
      p.profile = sim::Profile::Series;
      p.series = {{0.1 * d, 80, -40, 20}, {0.35 * d, 250, 60, -10}, {0.7 * d, 150, 120, 0}, {d, 0, 30, 5}};
      Eigen::Vector3d J = Eigen::Vector3d::Zero();
      for (std::size_t i = 0; i + 1 < p.series.size(); ++i)
        for (int a = 0; a < 3; ++a)
          J(a) += 0.5 * (p.series[i + 1][0] - p.series[i][0]) * (p.series[i][a + 1] + p.series[i + 1][a + 1]);
      cases.push_back({p, J});
    }
  return cases;
}

// The profile at an instant as gaitkit.push/1 describes it, the reference the period means
// are checked against: rectangle and half-sine on [onset, onset + duration), a series
// linear between its samples (times from the onset) and zero outside them.
Eigen::Vector3d profile_at(const sim::SimPush& p, double t) {
  const double tau = t - p.onset;
  if (p.profile == sim::Profile::Series) {
    const auto& s = p.series;
    for (std::size_t i = 0; i + 1 < s.size(); ++i)
      if (tau >= s[i][0] && tau < s[i + 1][0]) {
        const double f = (tau - s[i][0]) / (s[i + 1][0] - s[i][0]);
        const Eigen::Vector3d a(s[i][1], s[i][2], s[i][3]), b(s[i + 1][1], s[i + 1][2], s[i + 1][3]);
        return (1 - f) * a + f * b;
      }
    return Eigen::Vector3d::Zero();
  }
  if (tau < 0 || tau >= p.duration) return Eigen::Vector3d::Zero();
  const double shape = p.profile == sim::Profile::Rectangle ? 1.0 : std::sin(kPi * tau / p.duration);
  return p.magnitude * shape * Eigen::Vector3d(std::cos(p.direction), std::sin(p.direction), 0.0);
}

// Int_{t0}^{t1} profile / dt by Gauss-Legendre (3 nodes on each of 64 pieces of every
// stretch between the profile's breakpoints, so that no jump or kink falls inside a piece:
// exact for the linear pieces, ~1e-14 relative for the sine).
Eigen::Vector3d quadrature_mean(const sim::SimPush& p, double t0, double t1, double dt) {
  std::vector<double> cuts{t0, t1};
  std::vector<double> marks{p.onset, p.onset + p.duration};
  for (const auto& r : p.series) marks.push_back(p.onset + r[0]);
  for (double m : marks)
    if (m > t0 && m < t1) cuts.push_back(m);
  std::sort(cuts.begin(), cuts.end());
  const double g = std::sqrt(0.6);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (std::size_t c = 0; c + 1 < cuts.size(); ++c) {
    const int pieces = 64;
    const double h = (cuts[c + 1] - cuts[c]) / pieces;
    for (int i = 0; i < pieces; ++i) {
      const double mid = cuts[c] + (i + 0.5) * h, half = 0.5 * h;
      sum += half * (5.0 / 9 * profile_at(p, mid - g * half) + 8.0 / 9 * profile_at(p, mid) +
                     5.0 / 9 * profile_at(p, mid + g * half));
    }
  }
  return sum / dt;
}

}  // namespace

// SimPush::applied_force is the profile's mean over the control period [k dt, (k + 1) dt)
// (to 1e-9 N of peaks of 240 N), also with a period longer than the series' intervals, and
// exactly zero over the periods that end at or before its begin() or start at or after its
// end().
TEST(SimPush, AppliedForceIsTheProfileMeanOverThePeriod) {
  int pushed = 0;
  for (const ImpulseCase& c : impulse_cases()) {
    EXPECT_NEAR(c.push.impulse(), c.expected.norm(), 1e-12);
    for (double dt : {0.001, 0.004}) {
      const auto k0 = std::size_t(std::floor(c.push.onset / dt)) - 2;
      const auto k1 = std::size_t(std::ceil(c.push.end() / dt)) + 2;
      for (std::size_t k = k0; k <= k1; ++k) {
        const double t0 = double(k) * dt, t1 = double(k + 1) * dt;
        const Eigen::Vector3d f = c.push.applied_force(k, dt);
        if (t1 <= c.push.begin() || t0 >= c.push.end()) {
          EXPECT_EQ(f, Eigen::Vector3d::Zero()) << "tick " << k << " dt " << dt;
          continue;
        }
        const Eigen::Vector3d q = quadrature_mean(c.push, t0, t1, dt);
        for (int a = 0; a < 3; ++a)
          EXPECT_NEAR(f(a), q(a), 1e-9) << "profile " << int(c.push.profile) << " onset " << c.push.onset
                                        << " duration " << c.push.duration << " dt " << dt << " tick " << k << " axis "
                                        << a;
        pushed += f.norm() > 1;
      }
    }
  }
  EXPECT_GT(pushed, 500) << "(periods the push acts over, not only its edges)";
}

// The ticks of a run deliver the push's impulse: the sum over the logged ticks of the push
// column x dt is the impulse worked out from the profile to 1e-9 N s per component, on the
// LIPM and on the multibody plant, for every onset, duration and profile of
// impulse_cases(). Each case is a copy of one undisturbed start at 3 s (as a sweep's cells
// are), run without the judge to the second period after the push: quick on the multibody
// plant too.
TEST(SimPush, TicksDeliverTheImpulseOnEveryPlant) {
  const robot::Robot robot = default_robot();
  const plan::Footsteps f = plan::load_footsteps((test::source_dir() / "data/plans/shortwalk.json").string());
  const std::vector<ImpulseCase> cases = impulse_cases();
  for (const char* name : {"lipm", "mujoco"}) {
    sim::PlantChoice choice;
    choice.name = name;
    if (choice.name == "mujoco") choice.model = (test::source_dir() / "data/robots/hrp2class.xml").string();
    const sim::SimConfig cfg;
    const std::unique_ptr<sim::Plant> plant = sim::make_plant(choice, robot, f, cfg.dt, cfg.sensors);
    sim::ClosedLoop loop(f, robot, cfg);
    loop.start(*plant);
    loop.run_undisturbed_to(*plant, 3000);
    for (const ImpulseCase& c : cases) {
      sim::ClosedLoop copy_loop = loop;
      const std::unique_ptr<sim::Plant> copy = plant->clone();
      copy_loop.rebind(*copy);
      sim::RunOptions ro;
      ro.judge = false;
      ro.tick_limit = std::size_t(std::ceil(c.push.end() / cfg.dt)) + 2;
      Eigen::Vector3d J = Eigen::Vector3d::Zero();
      std::size_t ticks = 0;
      copy_loop.finish(*copy, c.push, [&](const sim::Tick& t) {
        J += t.push * cfg.dt;
        ++ticks;
      }, ro);
      ASSERT_EQ(ticks, ro.tick_limit - 3000) << name;
      for (int a = 0; a < 3; ++a)
        EXPECT_NEAR(J(a), c.expected(a), 1e-9) << name << " profile " << int(c.push.profile) << " onset "
                                               << c.push.onset << " duration " << c.push.duration << " axis " << a;
    }
  }
}
