// gait-log's library: push detection on the raw F_ext (24) rebuilt from the logged sensors
// of gait-sim runs with known pushes (truth never read), the false-positive rate on logs
// without a push, the uncertainty against the actual scatter, a user CSV with another
// column map and units, the step cycle, and the replay of the controller over a log.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>
#include <sstream>

#include "gaitkit/fit/log.h"
#include "gaitkit/log/push_detect.h"
#include "gaitkit/log/pushes.h"
#include "gaitkit/log/replay.h"
#include "gaitkit/log/step_cycle.h"
#include "gaitkit/sim/closed_loop.h"
#include "support/fit_logs.h"
#include "support/sim_runs.h"

namespace gaitkit {
namespace {

using test::test_robot;
constexpr double kDeg = 180.0 / std::numbers::pi;

struct Case {
  double impulse = 20, direction_deg = 0, fraction = 0.1;
  int step = 3;
  std::string profile = "rectangle";
  double duration = 0.1;
  double force_noise = 3, imu_noise = 0.05, imu_bias = 0, torque_noise = 0;
  std::uint64_t seed = 1;
  sim::Strategy strategy = sim::Strategy::Combined;
};

sim::SimConfig config(const Case& c) {
  sim::SimConfig cfg;
  cfg.strategy = c.strategy;
  cfg.sensors.force = {c.force_noise, 0, 0};
  cfg.sensors.torque = {c.torque_noise, 0, 0};
  cfg.sensors.imu = {c.imu_noise, c.imu_bias, 0};
  cfg.sensors.seed = c.seed;
  return cfg;
}

sim::SimPush push_of(const Case& c, const plan::Footsteps& walk) {
  const double peak = c.profile == "rectangle" ? c.impulse / c.duration : c.impulse * std::numbers::pi / (2 * c.duration);
  std::ostringstream js;
  js.precision(17);
  js << R"({"schema":"gaitkit.push/1","onset":{"step":)" << c.step << R"(,"fraction":)" << c.fraction
     << R"(},"duration":)" << c.duration << R"(,"profile":")" << c.profile << R"(","magnitude":)" << peak
     << R"(,"direction_deg":)" << c.direction_deg << R"(,"height":0.8})";
  return sim::sim_push_from_document(io::parse_document(js.str(), "push.json", "push"), "push.json",
                                     plan::plan_analytic(walk));
}

// A gait-sim run as a log of its signals (fit::log_from_ticks: no truth column is read by
// the detector; the push and fext_raw columns are not even signals).
struct SimRun {
  std::vector<sim::Tick> ticks;
  fit::Log log;
  std::optional<sim::SimPush> push;
  sim::SimResult result;
};

SimRun run_case(const Case& c, bool with_push = true) {
  const plan::Footsteps walk = test::straight_walk();
  SimRun r;
  if (with_push) r.push = push_of(c, walk);
  r.result = sim::simulate(walk, test_robot(), r.push, config(c), [&](const sim::Tick& t) { r.ticks.push_back(t); });
  r.log = fit::log_from_ticks(r.ticks, test_robot(), walk);
  return r;
}

double angle_diff_deg(double a, double b) {
  double d = std::fmod(a - b, 360.0);
  if (d > 180) d -= 360;
  if (d < -180) d += 360;
  return std::abs(d);
}

// The known push against the detected one: onset within 20 ms, impulse within 10 %,
// direction within 5 deg, the step and phase of the push document's onset.
struct Worst {
  double onset = 0, impulse = 0, direction = 0;
};

void expect_found(const Case& c, const SimRun& r, const log::LogPushes& lp, Worst& worst) {
  ASSERT_EQ(lp.pushes.size(), 1u) << "impulse " << c.impulse << " direction " << c.direction_deg << " profile "
                                  << c.profile << " noise " << c.force_noise;
  const log::LogPush& p = lp.pushes[0];
  const double J = r.push->impulse();
  EXPECT_NEAR(p.force.onset, r.push->onset, 0.020);
  EXPECT_NEAR(p.force.impulse_norm, J, 0.10 * J);
  EXPECT_LT(angle_diff_deg(p.force.direction * kDeg, c.direction_deg), 5.0);
  ASSERT_TRUE(p.cycle && p.cycle->step);
  EXPECT_EQ(*p.cycle->step, c.step);
  EXPECT_EQ(p.cycle->phase, plan::Phase::SS);
  EXPECT_NEAR(p.cycle->phase_fraction, c.fraction, 0.03);
  worst.onset = std::max(worst.onset, std::abs(p.force.onset - r.push->onset));
  if (std::getenv("GAITLOG_DEBUG"))
    std::printf("J %g dir %g %s %g s noise %g: onset %+.4f (std %.4f) impulse %+.4f dir %+.2f\n", c.impulse, c.direction_deg,
                c.profile.c_str(), c.duration, c.force_noise, p.force.onset - r.push->onset, p.force.onset_std,
                (p.force.impulse_norm - J) / J, p.force.direction * kDeg - c.direction_deg);
  worst.impulse = std::max(worst.impulse, std::abs(p.force.impulse_norm - J) / J);
  worst.direction = std::max(worst.direction, angle_diff_deg(p.force.direction * kDeg, c.direction_deg));
}

TEST(LogPushes, KnownPushesAreFoundOnTheirStepAndPhase) {
  // magnitudes x directions x onsets x profiles x sensor noise options
  std::vector<Case> cases;
  const double impulses[] = {3, 12, 30};
  const double directions[] = {0, 45, 90, 160, 270, 330};
  int i = 0;
  for (double J : impulses)
    for (double d : directions) {
      Case c;
      c.impulse = J, c.direction_deg = d;
      c.step = 2 + i % 5;
      c.fraction = 0.05 + 0.15 * (i % 5);
      c.profile = i % 2 ? "half-sine" : "rectangle";
      c.duration = i % 3 == 0 ? 0.2 : 0.1;
      c.seed = std::uint64_t(10 + i);
      switch (i % 4) {
        case 0: c.force_noise = 0, c.imu_noise = 0; break;                  // noise-free
        case 1: break;                                                      // 3 N, 0.05 m/s^2
        case 2: c.force_noise = 8, c.imu_noise = 0.15, c.torque_noise = 0.5; break;
        case 3: c.imu_bias = 0.1; break;                                    // biased IMU
      }
      cases.push_back(c);
      ++i;
    }
  Worst worst;
  for (const Case& c : cases) {
    const SimRun r = run_case(c);
    ASSERT_GT(r.ticks.back().t, r.push->end()) << "the run must outlast the push";
    expect_found(c, r, log::analyse_pushes(r.log, {}), worst);
  }
  std::printf("%zu pushes: worst onset error %.4f s, impulse %.4f (relative), direction %.3f deg\n", cases.size(),
              worst.onset, worst.impulse, worst.direction);
}

TEST(LogPushes, UncertaintyMatchesTheScatterOverSeeds) {
  // 40 noisy runs of one push: the z-scores of impulse and direction have an RMS near 1
  double z2_imp = 0, z2_dir = 0, z2_on = 0;
  const int n = 40;
  for (int s = 0; s < n; ++s) {
    Case c;
    c.impulse = 8, c.direction_deg = 30, c.seed = std::uint64_t(100 + s), c.force_noise = 6, c.imu_noise = 0.1;
    c.strategy = sim::Strategy::Feedback;
    const SimRun r = run_case(c);
    const log::LogPushes lp = log::analyse_pushes(r.log, {});
    ASSERT_EQ(lp.pushes.size(), 1u) << "seed " << c.seed;
    const auto& p = lp.pushes[0].force;
    // the reference: the applied force summed over the same samples (the detector's window)
    std::array<double, 2> J{};
    for (std::size_t k = p.first; k <= p.last; ++k)
      for (int a = 0; a < 2; ++a) J[a] += r.ticks[k].push(a) * 0.001;
    z2_imp += std::pow((p.impulse_norm - std::hypot(J[0], J[1])) / p.impulse_std, 2);
    z2_dir += std::pow(angle_diff_deg(p.direction * kDeg, std::atan2(J[1], J[0]) * kDeg) / (p.direction_std * kDeg), 2);
    z2_on += std::pow((p.onset - r.push->onset) / p.onset_std, 2);
    if (std::getenv("GAITLOG_DEBUG")) std::printf("onset error %+.4f std %.4f\n", p.onset - r.push->onset, p.onset_std);
    EXPECT_FALSE(p.white_noise_std);
  }
  const double rms_imp = std::sqrt(z2_imp / n), rms_dir = std::sqrt(z2_dir / n), rms_on = std::sqrt(z2_on / n);
  std::printf("RMS z-scores over %d seeds: impulse %.2f, direction %.2f, onset %.2f\n", n, rms_imp, rms_dir, rms_on);
  EXPECT_GT(rms_imp, 0.5);
  EXPECT_LT(rms_imp, 1.6);
  EXPECT_GT(rms_dir, 0.5);
  EXPECT_LT(rms_dir, 1.6);
  EXPECT_LT(rms_on, 2.0) << "onset errors beyond the stated uncertainty";
}

TEST(LogPushes, NoPushOnLogsWithoutOne) {
  // False-positive rate over seeds and noise levels (README: 0 of 90 logs).
  int false_pushes = 0, logs = 0;
  for (int level = 0; level < 3; ++level)
    for (int s = 0; s < (level == 0 ? 10 : 40); ++s) {
      Case c;
      c.seed = std::uint64_t(1000 + s);
      c.force_noise = level == 0 ? 0 : level == 1 ? 3 : 10;
      c.imu_noise = level == 0 ? 0 : level == 1 ? 0.05 : 0.2;
      c.imu_bias = level == 2 ? 0.1 : 0;
      const SimRun r = run_case(c, false);
      false_pushes += int(log::analyse_pushes(r.log, {}).pushes.size());
      ++logs;
    }
  EXPECT_EQ(false_pushes, 0) << "false positives in " << logs << " logs without a push";
}

TEST(LogPushes, NoiseLevelIsEstimatedFromTheQuietStretches) {
  // a synthetic series: white noise of known sigma per axis, a bias and one rectangle
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 1);
  const std::size_t n = 5000;
  std::vector<double> t(n), f(2 * n);
  for (std::size_t k = 0; k < n; ++k) {
    t[k] = 0.001 * double(k);
    const bool on = k >= 2000 && k < 2150;
    f[2 * k] = 1.5 + 4.0 * g(rng) + (on ? -60.0 : 0.0);
    f[2 * k + 1] = -0.5 + 2.0 * g(rng) + (on ? 60.0 : 0.0);
  }
  const log::Detection d = log::detect_pushes(t, f, 2, {});
  EXPECT_NEAR(d.noise.baseline[0], 1.5, 0.3);
  EXPECT_NEAR(d.noise.baseline[1], -0.5, 0.15);
  EXPECT_NEAR(d.noise.sample_std[0], 4.0, 0.2);
  EXPECT_NEAR(d.noise.sample_std[1], 2.0, 0.1);
  ASSERT_EQ(d.pushes.size(), 1u);
  EXPECT_EQ(d.pushes[0].first, 2000u);
  EXPECT_NEAR(double(d.pushes[0].last), 2149.0, 2.0);
  EXPECT_NEAR(d.pushes[0].impulse[0], -9.0, 0.3);
  EXPECT_NEAR(d.pushes[0].impulse[1], 9.0, 0.3);
  EXPECT_NEAR(d.pushes[0].direction * kDeg, 135.0, 2.0);
}

TEST(LogPushes, ShortSpikesAreRejectedAndTwoPushesAreTwo) {
  const std::size_t n = 4000;
  std::vector<double> t(n), f(2 * n, 0.0);
  for (std::size_t k = 0; k < n; ++k) t[k] = 0.001 * double(k);
  for (std::size_t k = 500; k < 503; ++k) f[2 * k] = 500;     // 3 ms spike: shorter than 10 ms above T_hi
  for (std::size_t k = 1000; k < 1100; ++k) f[2 * k] = 100;   // push 1
  for (std::size_t k = 2500; k < 2550; ++k) f[2 * k + 1] = -200;  // push 2
  log::DetectorOptions opt;
  opt.smooth = 0.002;
  const log::Detection d = log::detect_pushes(t, f, 2, opt);
  EXPECT_EQ(d.rejected, 1);
  ASSERT_EQ(d.pushes.size(), 2u);
  EXPECT_EQ(d.pushes[0].first, 1000u);
  EXPECT_EQ(d.pushes[0].last, 1099u);
  EXPECT_NEAR(d.pushes[0].impulse_norm, 10.0, 1e-9);
  EXPECT_EQ(d.pushes[1].first, 2500u);
  EXPECT_NEAR(d.pushes[1].direction * kDeg, 270.0, 1e-9);
}

TEST(LogPushes, StepCycleOfAnInstant) {
  const plan::Footsteps walk = test::straight_walk();
  const plan::Plan p = plan::plan_analytic(walk);
  const double ss3 = test::ss_start(walk, 3);
  const log::StepCycle a = log::step_cycle_at(p, ss3 + 0.35);
  EXPECT_EQ(a.phase, plan::Phase::SS);
  EXPECT_NEAR(a.phase_fraction, 0.5, 1e-9);
  ASSERT_TRUE(a.step);
  EXPECT_EQ(*a.step, 3);
  EXPECT_NEAR(a.cycle_fraction, 0.35 / 0.8, 1e-9);
  const log::StepCycle b = log::step_cycle_at(p, ss3 + 0.75);  // the double support after it
  EXPECT_EQ(b.phase, plan::Phase::DS);
  EXPECT_EQ(*b.step, 3);
  EXPECT_NEAR(b.cycle_fraction, 0.75 / 0.8, 1e-9);
  EXPECT_FALSE(log::step_cycle_at(p, 0.01).step) << "the initial rest has no step cycle";
}

// The same run written as a user's CSV: other column names, time in ms, forces in kN,
// torques in N mm, the IMU in g0 with the opposite sign convention.
TEST(LogPushes, UserCsvWithAColumnMapGivesTheSameAnswer) {
  Case c;
  c.impulse = 15, c.direction_deg = 120, c.step = 4, c.fraction = 0.3;
  const SimRun r = run_case(c);
  const log::LogPushes ref = log::analyse_pushes(r.log, {});
  ASSERT_EQ(ref.pushes.size(), 1u);
  std::ostringstream csv;
  csv.precision(17);
  csv << "time_ms;RF_Fx;RF_Fy;RF_Fz;RF_Tx;RF_Ty;RF_Tz;LF_Fx;LF_Fy;LF_Fz;LF_Tx;LF_Ty;LF_Tz;acc_x;acc_y;acc_z\n";
  for (const auto& t : r.ticks) {
    csv << t.t * 1e3;
    for (const sim::Wrench* w : {&t.right, &t.left}) {
      for (int i = 0; i < 3; ++i) csv << ';' << w->force(i) / 1e3;
      for (int i = 0; i < 3; ++i) csv << ';' << w->torque(i) * 1e3;
    }
    for (int i = 0; i < 3; ++i) csv << ';' << -t.imu(i) / 9.80665;
    csv << '\n';
  }
  std::string map = "time=time_ms:ms";
  for (const char* side : {"rf", "lf"}) {
    const std::string S = side == std::string("rf") ? "RF" : "LF";
    for (const char* a : {"x", "y", "z"}) map += std::string(",") + side + "_f" + a + "=" + S + "_F" + a + ":kN";
    for (const char* a : {"x", "y", "z"}) map += std::string(",") + side + "_t" + a + "=" + S + "_T" + a + ":N.mm";
  }
  map += ",imu_ax=acc_x:g0*-1,imu_ay=acc_y:g0*-1,imu_az=acc_z:g0*-1";
  fit::LogMap m = fit::parse_map_option(map);
  m.delimiter = ';';
  fit::Log user = fit::parse_log(csv.str(), "user.csv", m);
  user.robot = test_robot();
  user.walk = test::straight_walk();
  const log::LogPushes got = log::analyse_pushes(user, {});
  ASSERT_EQ(got.pushes.size(), 1u);
  const auto &a = ref.pushes[0].force, &b = got.pushes[0].force;
  EXPECT_EQ(a.first, b.first);
  EXPECT_EQ(a.last, b.last);
  EXPECT_NEAR(a.onset, b.onset, 1e-9);
  EXPECT_NEAR(a.impulse_norm, b.impulse_norm, 1e-9 * a.impulse_norm);
  EXPECT_NEAR(a.direction, b.direction, 1e-9);
  EXPECT_NEAR(a.peak, b.peak, 1e-9 * a.peak);
  EXPECT_EQ(*ref.pushes[0].cycle->step, *got.pushes[0].cycle->step);
}

// --- replay

// The gait-sim log of a run as CSV text (every column) and its sidecar, read back.
struct Recorded {
  std::vector<sim::Tick> ticks;
  fit::Log log;
  io::Document sidecar;
  sim::SimResult result;
};

Recorded record(const Case& c, const sim::SimConfig& cfg) {
  const plan::Footsteps walk = test::straight_walk();
  Recorded r;
  const sim::SimPush push = push_of(c, walk);
  io::CsvWriter w(sim::log_header());
  r.result = sim::simulate(walk, test_robot(), push, cfg, [&](const sim::Tick& t) {
    r.ticks.push_back(t);
    sim::write_log_row(w, t);
  });
  r.log = fit::parse_log(w.text(), "log.csv", fit::gait_sim_map());
  r.sidecar = io::parse_document(sim::log_meta_json(walk, test_robot(), push, cfg, r.result).dump(), "log.csv.meta.json", "");
  return r;
}

TEST(LogReplay, RecordedParametersGiveTheRecordedColumns) {
  struct Variant {
    const char* name;
    Case c;
    sim::SimConfig cfg;
  };
  std::vector<Variant> variants;
  {
    Case c;  // combined, re-plans
    c.impulse = 30;
    variants.push_back({"combined 30 N s", c, config(c)});
    Case f = c;
    f.strategy = sim::Strategy::Feedback, f.impulse = 12, f.direction_deg = 90;
    sim::SimConfig cf = config(f);
    cf.lpf_cutoff = 7.5;
    cf.poles = control::Poles{-1.0, -3.0, -15.0};
    variants.push_back({"feedback, g 7.5, poles", f, cf});
    Case s = c;
    s.strategy = sim::Strategy::Step, s.direction_deg = 200, s.force_noise = 8;
    sim::SimConfig cs = config(s);
    cs.max_deviation = 0.1;
    cs.lock = 0.3;
    cs.support_margin = 0.01;
    variants.push_back({"step, reach 0.1, lock 0.3, margin", s, cs});
  }
  for (const Variant& v : variants) {
    Recorded r = record(v.c, v.cfg);
    r.log.robot = test_robot(), r.log.walk = test::straight_walk();
    const log::ReplaySetup setup = log::replay_setup(r.log, &r.sidecar, {});
    const log::Replay rp = log::replay_log(r.log, setup.cfg);
    ASSERT_EQ(rp.ticks.size(), r.ticks.size()) << v.name;
    double worst = 0;
    int target_diff = 0;
    for (std::size_t k = 0; k < rp.ticks.size(); ++k) {
      const sim::Tick &a = rp.ticks[k], &b = r.ticks[k];
      worst = std::max({worst, (a.fext_raw - b.fext_raw).cwiseAbs().maxCoeff(), (a.fext - b.fext).cwiseAbs().maxCoeff()});
      for (int x = 0; x < 2; ++x)
        worst = std::max({worst, std::abs(a.p_dis[x] - b.p_dis[x]), std::abs(a.selector[x] - b.selector[x]),
                          std::abs(a.alpha[x] - b.alpha[x]), std::abs(a.x_dis[x] - b.x_dis[x]),
                          std::abs(a.z_dis[x] - b.z_dis[x]), std::abs(a.p_cmd[x] - b.p_cmd[x]),
                          std::abs(a.target[x] - b.target[x])});
      target_diff += a.target_step != b.target_step;
    }
    EXPECT_LE(worst, 1e-12) << v.name;
    EXPECT_EQ(target_diff, 0) << v.name;
    EXPECT_EQ(int(rp.decisions.size()), r.result.replans) << v.name;
    ASSERT_EQ(rp.result.modified_steps.size(), r.result.modified_steps.size()) << v.name;
    for (std::size_t i = 0; i < rp.result.modified_steps.size(); ++i)
      EXPECT_LE((rp.result.modified_steps[i].delta - r.result.modified_steps[i].delta).norm(), 1e-12) << v.name;
    EXPECT_EQ(setup.from["lpf_cutoff_radps"], "sidecar");
  }
}

TEST(LogReplay, OtherParametersChangeTheDecisions) {
  Case c;
  c.impulse = 30;
  Recorded r = record(c, config(c));
  r.log.robot = test_robot(), r.log.walk = test::straight_walk();
  const log::Replay same = log::replay_log(r.log, log::replay_setup(r.log, &r.sidecar, {}).cfg);
  log::ReplayOverrides slow;
  slow.lpf_cutoff = 2.0;  // a slow estimator: the force reaches p_dis later
  const log::Replay late = log::replay_log(r.log, log::replay_setup(r.log, &r.sidecar, slow).cfg);
  ASSERT_FALSE(same.decisions.empty());
  double fext_diff = 0;
  for (std::size_t k = 0; k < same.ticks.size(); ++k) fext_diff = std::max(fext_diff, std::abs(same.ticks[k].fext.x() - late.ticks[k].fext.x()));
  EXPECT_GT(fext_diff, 50.0);
  log::ReplayOverrides narrow;
  narrow.support_margin = 0.03;  // bounds 3 cm inside the soles: out of bounds earlier and longer
  const log::Replay wary = log::replay_log(r.log, log::replay_setup(r.log, &r.sidecar, narrow).cfg);
  auto out_ticks = [](const log::Replay& x) {
    int n = 0;
    for (const auto& t : x.ticks) n += t.alpha[0] != 0 || t.alpha[1] != 0;
    return n;
  };
  EXPECT_GT(out_ticks(wary), out_ticks(same));
  ASSERT_FALSE(wary.decisions.empty());
  EXPECT_LE(wary.decisions.front().t, same.decisions.front().t);
  log::ReplayOverrides feedback;
  feedback.strategy = sim::Strategy::Feedback;
  EXPECT_TRUE(log::replay_log(r.log, log::replay_setup(r.log, &r.sidecar, feedback).cfg).decisions.empty());
}

TEST(LogReplay, RowsOffTheControlPeriodAreRefused) {
  Case c;
  Recorded r = record(c, config(c));
  r.log.robot = test_robot(), r.log.walk = test::straight_walk();
  sim::SimConfig cfg = log::replay_setup(r.log, &r.sidecar, {}).cfg;
  cfg.dt = 0.002;
  try {
    log::replay_log(r.log, cfg);
    FAIL() << "expected an InputError";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "log.csv: line 3: t = 0.001 s, expected 0.002 s: the replay needs one row per control period "
                           "of 0.002 s from the walk's start (t = 0)");
  }
}

}  // namespace
}  // namespace gaitkit
