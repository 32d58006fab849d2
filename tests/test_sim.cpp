// gait-sim's closed loop: feedback poles, estimator, selector (E12), stepping rules,
// determinism, and the tool's bad-input handling.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <Eigen/QR>
#include <cmath>

#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/sweep.h"
#include "support/plans.h"
#include "support/test_support.h"

using namespace gaitkit;

namespace {

robot::Robot default_robot() { return robot::load_robot((test::source_dir() / "data/robots/robot.json").string()); }

plan::Footsteps walk(int n = 10) {
  io::Json j = test::walk_json(n, "rest");
  j["com_height"] = 0.81;
  return test::footsteps(j);
}

// Time of the single support on step k.
double ss_start(const plan::Footsteps& f, int k) {
  const plan::Plan p = plan::plan_analytic(f);  // (a range-for over a temporary's member dangles)
  for (const auto& s : p.segments())
    if (s.spec.phase == plan::Phase::SS && s.spec.step == k) return s.t_start;
  return -1;
}

std::vector<sim::Tick> run(const plan::Footsteps& f, const std::optional<sim::SimPush>& push, const sim::SimConfig& cfg,
                           sim::SimResult* out = nullptr) {
  std::vector<sim::Tick> log;
  const auto res = sim::simulate(f, default_robot(), push, cfg, [&](const sim::Tick& t) { log.push_back(t); });
  if (out) *out = res;
  return log;
}

}  // namespace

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

// The measured ZMP (the standard formula on the two ankle wrenches) recovers the ZMP the
// plant applied over the last tick exactly when the sensors are perfect, in single and
// double support and during a push (the wrench is the state at t, the ZMP of [t - dt, t)).
TEST(SimSensors, MeasuredZmpIsTheAppliedZmpWithPerfectSensors) {
  const auto f = walk(6);
  sim::SimConfig cfg;
  const auto push = sim::SimPush::with_impulse(20, ss_start(f, 2) + 0.1, 0.1, 0.5, sim::Profile::Rectangle);
  const auto log = run(f, push, cfg);
  ASSERT_GT(log.size(), 1000u);
  double worst = 0;
  for (std::size_t k = 1; k < log.size(); ++k)
    for (int a = 0; a < 2; ++a) worst = std::max(worst, std::abs(log[k].p_meas[a] - log[k - 1].p[a]));
  EXPECT_LE(worst, 1e-9);
}

// A lifted foot's sensor reads only noise: it must not enter the measured ZMP even when
// its f_z is positive.
TEST(SimSensors, LiftedFootDoesNotCountInTheMeasuredZmp) {
  sim::Wrench right, lifted;
  right.force = {12, -3, 560};
  right.torque = {4.2, -7.5, 0.3};
  lifted.force = {0.4, -0.2, 2.5};  // noise on an unloaded sensor
  lifted.torque = {0.9, 0.6, 0};
  const Eigen::Vector3d sr(0.2, -0.09, 0.105), sl(0.4, 0.09, 0.105);
  Eigen::Vector2d alone, both, stance;
  ASSERT_TRUE(sim::foot_zmp(right, sr, 0.0, stance));
  ASSERT_TRUE(sim::measured_zmp(right, sr, lifted, sl, 0.0, alone, {true, false}));
  ASSERT_TRUE(sim::measured_zmp(right, sr, lifted, sl, 0.0, both));
  EXPECT_EQ(alone, stance);
  EXPECT_GT((both - stance).norm(), 1e-4) << "the lifted foot's noise would have moved it";
  Eigen::Vector2d none;
  EXPECT_FALSE(sim::measured_zmp(right, sr, lifted, sl, 0.0, none, {false, false}));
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
std::string sim_tool() { return test::tool("gait-sim").string(); }
}  // namespace

TEST(GaitSimCli, RunWritesLogSidecarAndSummary) {
  test::TempDir tmp;
  test::write_file(tmp / "push.json",
                   R"({"schema":"gaitkit.push/1","onset":{"step":3,"fraction":0.1},"duration":0.1,"profile":"rectangle","magnitude":120,"direction_deg":0,"height":0.8})");
  const std::string walkp = (test::source_dir() / "data/plans/straight.json").string();
  const std::string robotp = (test::source_dir() / "data/robots/robot.json").string();
  const auto r = test::run(sim_tool() + " run " + walkp + " --robot " + robotp + " --push " + (tmp / "push.json").string() +
                           " -o " + (tmp / "log.csv").string() + " --summary " + (tmp / "s.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = io::load_document((tmp / "s.json").string(), "");
  for (const char* k : {"recovered", "fall_time_s", "fall_reason", "peak_zmp_deviation_m", "modified_steps", "parameters"})
    EXPECT_TRUE(s.root.contains(k)) << k;
  for (const char* k : {"poles", "lpf_cutoff_radps", "strategy", "seed", "robot", "push"})
    EXPECT_TRUE(s.root["parameters"].contains(k)) << k;
  const auto meta = io::load_document((tmp / "log.csv.meta.json").string(), "");
  EXPECT_EQ(meta.root["schema"], "gaitkit.simlog/1");
  const std::string log = test::read_file(tmp / "log.csv");
  EXPECT_EQ(log.substr(0, log.find('\n')), sim::kLogHeader);
}

TEST(GaitSimCli, BadInputExits2WithMessage) {
  test::TempDir tmp;
  const std::string walkp = (test::source_dir() / "data/plans/straight.json").string();
  const std::string robotp = (test::source_dir() / "data/robots/robot.json").string();
  struct Case {
    std::string push, extra, message;
  };
  const std::vector<Case> cases = {
      {R"({"schema":"gaitkit.push/1","onset":{"time":3},"duration":-0.1,"magnitude":50,"direction_deg":0})", "",
       "push.json: /duration: expected a number > 0, got -0.1"},
      {R"({"schema":"gaitkit.push/2"})", "", "push.json: /schema: expected \"gaitkit.push/1\", got \"gaitkit.push/2\""},
      {R"({"schema":"gaitkit.push/1","onset":{"time":3},"duration":0.1,"magnitude":50,"direction_deg":0})", "--dt 0.003",
       "--dt 0.003"},
      {R"({"schema":"gaitkit.push/1","onset":{"step":99},"duration":0.1,"magnitude":50,"direction_deg":0})", "",
       "push.json: /onset/step: the walk has no single-support phase on step 99"},
  };
  for (const auto& c : cases) {
    test::write_file(tmp / "push.json", c.push);
    const auto r = test::run("cd " + tmp.path().string() + " && " + sim_tool() + " run " + walkp + " --robot " + robotp +
                             " --push push.json -o log.csv " + c.extra);
    EXPECT_EQ(r.exit_code, 2) << c.push << ": " << r.err;
    EXPECT_EQ(r.err.rfind(c.message, 0), 0u) << "got: " << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp / "log.csv"));
  }
  test::write_file(tmp / "robot.json", R"({"schema":"gaitkit.robot/1"})");
  const auto r = test::run(sim_tool() + " run " + walkp + " --robot " + (tmp / "robot.json").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("robot.json: "), std::string::npos) << r.err;
}
