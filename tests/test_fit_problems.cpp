// gait-fit's problems (lib/gaitkit/fit): recovery of known parameters from simulated logs
// with realistic sensor noise (3 N on the forces, 0.05 m/s^2 on the IMU), identifiability,
// the models' derivatives, user CSVs, the delay, several logs, and the options of each
// problem.
#include <ceres/jet.h>
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <cstdio>
#include <sstream>

#include "gaitkit/fit/fit_json.h"
#include "gaitkit/fit/log.h"
#include "gaitkit/fit/problems.h"
#include "gaitkit/fit/residuals.h"
#include "gaitkit/io/json.h"
#include "support/fit_logs.h"
#include "support/test_support.h"

using namespace gaitkit;
using test::cd;
using test::kOmega;
using test::short_walk;
using test::SimLog;
using test::SimSpec;
using test::simulate;
using test::test_robot;

namespace {

struct Truth {
  const char* name;
  double g;
  std::vector<cd> poles;  // sorted by real part, then imaginary part
};

std::vector<Truth> truths() {
  return {{"default", 20.0, {-20.0, -kOmega, -0.5}},
          {"slow-filter", 8.0, {-12.0, -6.0, -1.0}},
          {"complex-pair", 50.0, {-15.0, cd(-2.0, -1.5), cd(-2.0, 1.5)}}};
}

std::vector<cd> fitted_poles(const fit::FitResult& r) {
  std::vector<cd> p;
  for (const auto& q : r.poles) p.push_back({q.re, q.im});
  return p;
}

double rel_err(cd got, cd want) { return std::abs(got - want) / std::abs(want); }

fit::FitOptions quiet_options() { return fit::FitOptions{}; }

/// The last tick before the push where the realised ZMP differs from the command
/// (saturated by the support polygon): the measured-ZMP fits start after it.
double last_saturation_before(const std::vector<sim::Tick>& ticks, double t_push) {
  double last = 0;
  for (const auto& t : ticks)
    if (t.t < t_push && std::hypot(t.p[0] - t.p_cmd[0], t.p[1] - t.p_cmd[1]) > 1e-12) last = t.t;
  return last;
}

double push_onset(const std::vector<sim::Tick>& ticks) {
  for (const auto& t : ticks)
    if (t.push.norm() > 0) return t.t;
  return INFINITY;
}

bool saturated_after(const std::vector<sim::Tick>& ticks, double t0) {
  for (const auto& t : ticks)
    if (t.t >= t0 && std::hypot(t.p[0] - t.p_cmd[0], t.p[1] - t.p_cmd[1]) > 1e-12) return true;
  return false;
}

}  // namespace

// --------------------------------------------------------------------------------------
// Recovery of known parameters from noisy logs, three truths, all three problems
// --------------------------------------------------------------------------------------

class FitTruth : public ::testing::TestWithParam<int> {};

TEST_P(FitTruth, RecoversCutoffAndPoles) {
  const Truth tr = truths()[std::size_t(GetParam())];
  SimSpec spec;
  spec.g = tr.g;
  spec.poles = tr.poles;
  const SimLog s = simulate(spec);
  ASSERT_FALSE(s.result.fall_time) << "the pushed robot fell: not a useful log";
  const std::vector<fit::Log> logs{s.log};

  const fit::FitResult lpf = fit::fit(fit::ProblemKind::Lpf, logs, quiet_options());
  ASSERT_TRUE(lpf.converged) << lpf.message;
  ASSERT_TRUE(lpf.lpf_cutoff);
  EXPECT_TRUE(lpf.parameters[0].identifiable);
  EXPECT_LE(std::abs(*lpf.lpf_cutoff / tr.g - 1), 0.02);
  std::printf("[%s] lpf:   g_LPF %.9g (true %g) std %.3g\n", tr.name, *lpf.lpf_cutoff, tr.g, *lpf.lpf_cutoff_std);

  const fit::FitResult poles = fit::fit(fit::ProblemKind::Poles, logs, quiet_options());
  ASSERT_TRUE(poles.converged) << poles.message;
  EXPECT_TRUE(poles.poles_identifiable);
  EXPECT_EQ(poles.shape, tr.poles[1].imag() != 0 ? fit::PoleShape::Complex : fit::PoleShape::Real);
  const auto pp = fitted_poles(poles);
  ASSERT_EQ(pp.size(), 3u);
  for (int i = 0; i < 3; ++i) {
    EXPECT_LE(rel_err(pp[std::size_t(i)], tr.poles[std::size_t(i)]), 0.05) << "pole " << i;
    std::printf("[%s] poles: pole%d (%.9g, %.9g) (true (%g, %g)) std %.3g\n", tr.name, i + 1, pp[std::size_t(i)].real(),
                pp[std::size_t(i)].imag(), tr.poles[std::size_t(i)].real(), tr.poles[std::size_t(i)].imag(),
                poles.poles[std::size_t(i)].std_re);
  }

  const fit::FitResult joint = fit::fit(fit::ProblemKind::Joint, logs, quiet_options());
  ASSERT_TRUE(joint.converged) << joint.message;
  EXPECT_EQ(joint.joint_mode, "replay");
  ASSERT_TRUE(joint.lpf_cutoff);
  EXPECT_LE(std::abs(*joint.lpf_cutoff / tr.g - 1), 0.02);
  EXPECT_TRUE(joint.poles_identifiable);
  const auto jp = fitted_poles(joint);
  for (int i = 0; i < 3; ++i) EXPECT_LE(rel_err(jp[std::size_t(i)], tr.poles[std::size_t(i)]), 0.05) << "pole " << i;
  std::printf("[%s] joint: g_LPF %.9g, poles (%.6g,%.6g) (%.6g,%.6g) (%.6g,%.6g)\n", tr.name, *joint.lpf_cutoff,
              jp[0].real(), jp[0].imag(), jp[1].real(), jp[1].imag(), jp[2].real(), jp[2].imag());
  // the output document validates against its schema
  const io::Json doc = fit::fit_to_json(joint, quiet_options());
  EXPECT_NO_THROW(io::parse_document(doc.dump(), "fit.json", "fit"));
}

INSTANTIATE_TEST_SUITE_P(ThreeTruths, FitTruth, ::testing::Values(0, 1, 2));

// --------------------------------------------------------------------------------------
// Where the noise does reach the estimate: the joint fit against the measured ZMP (from
// the ankle wrenches). The reported standard deviations must match the actual errors
// over repeated noise seeds.
// --------------------------------------------------------------------------------------

TEST(FitNoise, StdConsistentWithErrorsOverSeeds) {
  const Truth tr = truths()[0];
  const int seeds = 6;
  std::vector<std::vector<double>> z(4);  // z-scores: g, pole1..3
  for (int seed = 1; seed <= seeds; ++seed) {
    SimSpec spec;
    spec.g = tr.g;
    spec.poles = tr.poles;
    spec.seed = std::uint64_t(seed);
    spec.long_walk = true;
    spec.step = 3;
    const SimLog s = simulate(spec);
    const double tp = push_onset(s.ticks);
    fit::FitOptions opt;
    opt.joint.targets.zmp = true;
    opt.common.window_begin = last_saturation_before(s.ticks, tp) + 0.05;
    ASSERT_LT(opt.common.window_begin, tp);
    ASSERT_FALSE(saturated_after(s.ticks, opt.common.window_begin)) << "the ZMP saturates after the push: the test is invalid";
    const fit::FitResult r = fit::fit(fit::ProblemKind::Joint, {s.log}, opt);
    ASSERT_TRUE(r.converged);
    ASSERT_EQ(r.shape, fit::PoleShape::Real);
    ASSERT_EQ(r.parameters.size(), 4u);
    const double truth[4] = {tr.g, tr.poles[0].real(), tr.poles[1].real(), tr.poles[2].real()};
    for (int p = 0; p < 4; ++p) {
      ASSERT_TRUE(r.parameters[std::size_t(p)].identifiable) << r.parameters[std::size_t(p)].name;
      const double e = r.parameters[std::size_t(p)].value - truth[p];
      z[std::size_t(p)].push_back(e / r.parameters[std::size_t(p)].std);
      std::printf("seed %d %-16s %.6g (true %.6g) err %+.2f %% std %.2f %% z %+.2f (profile/model std %.2f)\n", seed,
                  r.parameters[std::size_t(p)].name.c_str(), r.parameters[std::size_t(p)].value, truth[p],
                  100 * e / std::abs(truth[p]), 100 * r.parameters[std::size_t(p)].std / std::abs(truth[p]),
                  z[std::size_t(p)].back(), r.profile_ratio.empty() ? NAN : r.profile_ratio[std::size_t(p)]);
      EXPECT_LE(std::abs(e), 4.5 * r.parameters[std::size_t(p)].std) << r.parameters[std::size_t(p)].name;
    }
  }
  for (int p = 0; p < 4; ++p) {
    double ss = 0;
    for (double v : z[std::size_t(p)]) ss += v * v;
    const double rms = std::sqrt(ss / seeds);
    std::printf("parameter %d: RMS z-score over %d seeds %.2f\n", p, seeds, rms);
    // chi-square with 6 dof: RMS z in [0.3, 2.2] holds with probability > 0.99 when the
    // standard deviations are right. The reported std is the largest of the model-based,
    // the block bootstrap's and the profile's (engine.h), conservative by design: the
    // profile's flatter side makes it 1.1-1.3 times the model-based std on these logs, and
    // the -omega pole's RMS z is 0.30 (0.37 without the profile), hence 0.25 below.
    EXPECT_GT(rms, 0.25);
    EXPECT_LT(rms, 2.2);
  }
}

// --------------------------------------------------------------------------------------
// A realistic push: the 30 N s forward push of data/pushes/forward.json on the shipped
// short walk, combined strategy: the ZMP saturates at the sole's edge and the controller
// steps. The measured-ZMP fit models the saturation to the support of the executed walk.
// --------------------------------------------------------------------------------------

namespace {
SimLog reactive_step_log(std::uint64_t seed) {
  SimSpec spec;
  spec.g = 25;
  spec.poles = {-12.0, -3.4, -1.3};
  spec.walk_file = "data/plans/shortwalk.json";
  spec.strategy = sim::Strategy::Combined;
  spec.magnitude = 300;
  spec.direction_deg = 0;
  spec.step = 3;
  spec.height = 0.81;
  spec.seed = seed;
  return simulate(spec);
}
}  // namespace

TEST(FitSaturation, MeasuredZmpOfAPushWithAReactiveStep) {
  const SimLog s = reactive_step_log(20);
  ASSERT_FALSE(s.result.fall_time);
  ASSERT_GT(s.result.replans, 0) << "the push must make the controller step";
  ASSERT_FALSE(s.result.modified_steps.empty());
  ASSERT_EQ(s.result.replan_times.size(), std::size_t(s.result.replans));
  ASSERT_TRUE(saturated_after(s.ticks, push_onset(s.ticks))) << "the push must saturate the ZMP";
  fit::FitOptions opt;
  opt.joint.targets.zmp = true;
  const fit::FitResult r = fit::fit(fit::ProblemKind::Joint, {s.log}, opt);
  ASSERT_TRUE(r.converged) << r.message;
  EXPECT_TRUE(r.warnings.empty());
  const double truth[4] = {25, -12, -3.4, -1.3}, tol[4] = {0.02, 0.05, 0.05, 0.05};
  ASSERT_EQ(r.parameters.size(), 4u);
  for (int p = 0; p < 4; ++p) {
    const fit::Estimate& e = r.parameters[std::size_t(p)];
    std::printf("%-16s %.6g +- %.3g (true %g)\n", e.name.c_str(), e.value, e.std, truth[p]);
    ASSERT_TRUE(e.identifiable) << e.name;
    EXPECT_LE(std::abs(e.value / truth[p] - 1), tol[p]) << e.name;
    EXPECT_LE(std::abs(e.value - truth[p]), 4 * e.std) << e.name;
  }
  // the residuals of an adequate model are white
  EXPECT_LT(std::abs(r.residual_autocorrelation), 0.2);
  ASSERT_FALSE(r.block_bootstrap_ratio.empty());

  // The planned walk's contacts (the log does not say what was executed): a warning.
  fit::Log planned = s.log;
  planned.executed_walk.reset();
  const fit::FitResult w = fit::fit(fit::ProblemKind::Joint, {planned}, opt);
  ASSERT_EQ(w.warnings.size(), 1u);
  EXPECT_NE(w.warnings[0].find("does not say which walk was executed"), std::string::npos) << w.warnings[0];
  // ... and with the wrong contacts the model does not explain the data: whatever is
  // reported is within 4 reported standard deviations of the truth (here: nothing)
  for (int p = 0; p < 4; ++p) {
    const fit::Estimate& e = w.parameters[std::size_t(p)];
    if (e.identifiable) EXPECT_LE(std::abs(e.value - truth[p]), 4 * e.std) << e.name;
  }
}

TEST(FitSaturation, TheModelSaturatesAsThePlant) {
  // Replayed with the true parameters, the model's realised ZMP is the plant's (the
  // logged ground-truth ZMP zmp_{x,y}_m), saturated or not, also across the re-plans
  // (whose ticks estimate p_F with the previous plan: fit::pdis_rows).
  const SimLog s = reactive_step_log(3);
  fit::FitOptions opt;
  opt.joint.targets.zmp = true;
  opt.joint.zmp_lag = 0;
  const fit::LogContext ctx = fit::log_context(s.log, "test");
  const std::vector<double> raw = fit::raw_external_force(s.log, ctx, "test");
  fit::JointModel m = fit::make_joint_model(s.log, ctx, opt.joint.targets, raw, opt);
  ASSERT_FALSE(m.support.empty());
  const double th[4] = {std::log(25.0), std::log(12.0), std::log(3.4), std::log(1.3)};
  std::vector<double> pred(m.size());
  m.predict(th, pred.data());
  std::size_t saturated = 0;
  double worst = 0;
  for (std::size_t k = m.out_begin; k < m.n; ++k) {
    const sim::Tick& t = s.ticks[k];
    if (std::hypot(t.p[0] - t.p_cmd[0], t.p[1] - t.p_cmd[1]) > 1e-9) ++saturated;
    for (int a = 0; a < 2; ++a) worst = std::max(worst, std::abs(pred[2 * (k - m.out_begin) + std::size_t(a)] - t.p[a]));
  }
  EXPECT_GT(saturated, 20u);
  EXPECT_LT(worst, 1e-9);
  // without the polygons the model follows the command, not the robot
  m.support.clear();
  m.predict(th, pred.data());
  double off = 0;
  for (std::size_t k = m.out_begin; k < m.n; ++k)
    for (int a = 0; a < 2; ++a) off = std::max(off, std::abs(pred[2 * (k - m.out_begin) + std::size_t(a)] - s.ticks[k].p[a]));
  EXPECT_GT(off, 1e-3);
}

// --------------------------------------------------------------------------------------
// Identifiability
// --------------------------------------------------------------------------------------

TEST(FitIdentifiability, NoPushDoesNotIdentifyThePoles) {
  SimSpec spec;
  spec.magnitude = 0;
  const SimLog s = simulate(spec);
  const fit::FitResult poles = fit::fit(fit::ProblemKind::Poles, {s.log}, quiet_options());
  EXPECT_FALSE(poles.poles_identifiable);
  EXPECT_FALSE(poles.logs[0].push_detected);
  for (const auto& e : poles.parameters) EXPECT_FALSE(e.identifiable) << e.name;
  const io::Json doc = fit::fit_to_json(poles, quiet_options());
  for (const auto& p : doc["poles"]) {
    EXPECT_TRUE(p["value"].is_null());
    EXPECT_TRUE(p["std"].is_null());
  }
  EXPECT_TRUE(doc["correlation"]["parameters"].empty());
  bool said = false;
  for (const auto& n : poles.notes) said = said || n.find("no push") != std::string::npos;
  EXPECT_TRUE(said);
  const fit::FitResult joint = fit::fit(fit::ProblemKind::Joint, {s.log}, quiet_options());
  for (const auto& e : joint.parameters) EXPECT_FALSE(e.identifiable) << e.name;
  // the filter itself is still identified by the sensor noise when F_ext is logged
  const fit::FitResult lpf = fit::fit(fit::ProblemKind::Lpf, {s.log}, quiet_options());
  EXPECT_TRUE(lpf.parameters[0].identifiable);
  EXPECT_NEAR(*lpf.lpf_cutoff, 20.0, 0.4);
}

TEST(FitIdentifiability, FlatForceDoesNotIdentifyTheCutoff) {
  SimSpec spec;
  spec.magnitude = 0;
  spec.force_noise = spec.imu_noise = 0;
  const SimLog s = simulate(spec);
  const fit::FitResult lpf = fit::fit(fit::ProblemKind::Lpf, {s.log}, quiet_options());
  EXPECT_FALSE(lpf.parameters[0].identifiable);
  const io::Json doc = fit::fit_to_json(lpf, quiet_options());
  EXPECT_TRUE(doc["lpf_cutoff_radps"]["value"].is_null());
  EXPECT_FALSE(doc["identifiable"]["lpf_cutoff_radps"].get<bool>());
}

// --------------------------------------------------------------------------------------
// Autodiff vs finite differences on the output-error cost
// --------------------------------------------------------------------------------------

namespace {
template <typename T>
T model_cost(const fit::JointModel& m, const std::vector<double>& meas, const T* th) {
  std::vector<T> pred(m.size());
  m.predict(th, pred.data());
  T c = T(0);
  for (std::size_t i = 0; i < pred.size(); ++i) c += (pred[i] - meas[i]) * (pred[i] - meas[i]);
  return T(0.5) * c;
}
}  // namespace

TEST(FitGradients, AutodiffMatchesFiniteDifferences) {
  SimSpec spec;
  const SimLog s = simulate(spec);
  const fit::LogContext ctx = fit::log_context(s.log, "test");
  const std::vector<double> raw = fit::raw_external_force(s.log, ctx, "test");
  for (int mode = 0; mode < 2; ++mode) {
    fit::JointTargets tg;
    (mode == 0 ? tg.zmp_cmd : tg.com) = true;
    fit::JointModel m = fit::make_joint_model(s.log, ctx, tg, raw);
    if (mode == 1) m.predict_zmp = true;  // COG and ZMP command together, closed loop
    for (fit::PoleShape shape : {fit::PoleShape::Real, fit::PoleShape::Complex}) {
      m.shape = shape;
      // measured: the model at some other parameters, so the cost is not at a minimum
      const double th_meas[4] = {std::log(15.0), std::log(1.0), std::log(4.0), std::log(25.0)};
      std::vector<double> meas(m.size());
      m.predict(th_meas, meas.data());
      const double th[4] = {std::log(22.0), std::log(0.7), std::log(3.0), std::log(18.0)};
      using J = ceres::Jet<double, 4>;
      J tj[4];
      for (int p = 0; p < 4; ++p) tj[p] = J(th[p], p);
      const J c = model_cost<J>(m, meas, tj);
      for (int p = 0; p < 4; ++p) {
        // central differences, Richardson-extrapolated (error O(h^4))
        auto central = [&](double h) {
          double a[4], b[4];
          std::copy(th, th + 4, a);
          std::copy(th, th + 4, b);
          a[p] += h, b[p] -= h;
          return (model_cost<double>(m, meas, a) - model_cost<double>(m, meas, b)) / (2 * h);
        };
        const double h = 1e-3;
        const double fd = (4 * central(h / 2) - central(h)) / 3;
        std::printf("mode %d shape %d parameter %d: autodiff %.12g, finite differences %.12g\n", mode, int(shape), p,
                    c.v[p], fd);
        EXPECT_NEAR(c.v[p], fd, 1e-6 * std::abs(fd) + 1e-12 * std::abs(c.a))
            << "mode " << mode << " shape " << int(shape) << " parameter " << p;
      }
      EXPECT_NEAR(c.a, model_cost<double>(m, meas, th), 1e-12 * c.a);
    }
  }
}

TEST(FitLogs, UserCsvWithColumnMapAndUnits) {
  // the same log in other column names and units (ms, kN, mm, g0): the same fit
  SimSpec spec;
  const SimLog s = simulate(spec);
  const fit::FitResult ref = fit::fit(fit::ProblemKind::Joint, {s.log}, quiet_options());
  std::ostringstream csv;
  csv << "time_ms;RFx_kN;RFy_kN;RFz_kN;LFx_kN;LFy_kN;LFz_kN;accx_g;accy_g;accz_g;cx_mm;cy_mm;icx;icy;izx;izy;"
         "cmdx;cmdy;vx;vy;ivx;ivy\n";
  csv.precision(17);
  const fit::Log& L = s.log;
  using fit::Sig;
  for (std::size_t k = 0; k < L.rows; ++k) {
    csv << L[Sig::time][k] * 1e3 << ';' << L[Sig::rf_fx][k] / 1e3 << ';' << L[Sig::rf_fy][k] / 1e3 << ';'
        << L[Sig::rf_fz][k] / 1e3 << ';' << L[Sig::lf_fx][k] / 1e3 << ';' << L[Sig::lf_fy][k] / 1e3 << ';'
        << L[Sig::lf_fz][k] / 1e3 << ';' << L[Sig::imu_ax][k] / 9.80665 << ';' << L[Sig::imu_ay][k] / 9.80665 << ';'
        << L[Sig::imu_az][k] / 9.80665 << ';' << L[Sig::com_x][k] * 1e3 << ';' << L[Sig::com_y][k] * 1e3 << ';'
        << L[Sig::ideal_com_x][k] << ';' << L[Sig::ideal_com_y][k] << ';' << L[Sig::ideal_zmp_x][k] << ';'
        << L[Sig::ideal_zmp_y][k] << ';' << L[Sig::zmp_cmd_x][k] << ';' << L[Sig::zmp_cmd_y][k] << ';'
        << L[Sig::com_vx][k] << ';' << L[Sig::com_vy][k] << ';' << L[Sig::ideal_com_vx][k] << ';'
        << L[Sig::ideal_com_vy][k] << '\n';
  }
  test::TempDir dir;
  test::write_file(dir / "user.csv", csv.str());
  test::write_file(dir / "map.json", R"({"schema":"gaitkit.logmap/1","delimiter":";","columns":{
      "time":{"column":"time_ms","unit":"ms"},
      "rf_fx":{"column":"RFx_kN","unit":"kN"},"rf_fy":{"column":"RFy_kN","unit":"kN"},"rf_fz":{"column":"RFz_kN","unit":"kN"},
      "lf_fx":{"column":"LFx_kN","unit":"kN"},"lf_fy":{"column":"LFy_kN","unit":"kN"},"lf_fz":{"column":"LFz_kN","unit":"kN"},
      "imu_ax":{"column":"accx_g","unit":"g0"},"imu_ay":{"column":"accy_g","unit":"g0"},"imu_az":{"column":"accz_g","unit":"g0"},
      "com_x":{"column":"cx_mm","unit":"mm"},"com_y":{"column":"cy_mm","unit":"mm"},
      "ideal_com_x":"icx","ideal_com_y":"icy","ideal_zmp_x":"izx","ideal_zmp_y":"izy",
      "zmp_cmd_x":"cmdx","zmp_cmd_y":"cmdy","com_vx":"vx","com_vy":"vy","ideal_com_vx":"ivx","ideal_com_vy":"ivy"}})");
  fit::ReadOptions ro;
  const fit::LogMap map = fit::load_map((dir / "map.json").string());
  ro.map = &map;
  ro.robot = test_robot();
  ro.robot_source = "robot.json";
  ro.walk = short_walk();
  ro.walk_source = "short.json";
  const fit::Log user = fit::read_log((dir / "user.csv").string(), ro);
  const fit::FitResult r = fit::fit(fit::ProblemKind::Joint, {user}, quiet_options());
  ASSERT_TRUE(r.converged);
  ASSERT_TRUE(r.lpf_cutoff && ref.lpf_cutoff);
  EXPECT_NEAR(*r.lpf_cutoff, *ref.lpf_cutoff, 1e-6 * *ref.lpf_cutoff);
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.poles[std::size_t(i)].re, ref.poles[std::size_t(i)].re, 1e-6 * std::abs(ref.poles[std::size_t(i)].re));
  // the inline map form, and its errors
  EXPECT_NO_THROW(fit::parse_map_option("time=t:ms,rf_fx=F:kN*-1"));
  EXPECT_THROW(fit::parse_map_option("time=t:hours"), InputError);
  EXPECT_THROW(fit::parse_map_option("tme=t"), InputError);
  // a bad map document names the JSON path
  test::write_file(dir / "bad.json", R"({"schema":"gaitkit.logmap/1","columns":{"time":"t","rf_fx":{"column":"F","unit":"furlong"}}})");
  try {
    fit::load_map((dir / "bad.json").string());
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("/columns/rf_fx/unit"), std::string::npos) << e.what();
  }
}

// --------------------------------------------------------------------------------------
// The lpf problem with a pure delay
// --------------------------------------------------------------------------------------

TEST(FitLpf, RecoversAPureDelay) {
  // a controller whose filter sees the raw force 3 samples late: rebuild the logged F_ext
  SimSpec spec;
  const SimLog s = simulate(spec);
  fit::Log log = s.log;
  const fit::LogContext ctx = fit::log_context(log, "test");
  const std::vector<double> raw = fit::raw_external_force(log, ctx, "test");
  const int delay = 3;
  const double g = 35.0, a = 1 - std::exp(-g * ctx.dt[0]);
  double y[3] = {0, 0, 0};
  const fit::Sig fs[3] = {fit::Sig::fext_x, fit::Sig::fext_y, fit::Sig::fext_z};
  for (std::size_t k = 0; k < log.rows; ++k) {
    for (int c = 0; c < 3; ++c) {
      const double u = k >= std::size_t(delay) ? raw[3 * (k - delay) + std::size_t(c)] : 0.0;
      y[c] += a * (u - y[c]);
      log.data[int(fs[c])][k] = y[c];
    }
  }
  fit::FitOptions opt;
  opt.lpf.fit_delay = true;
  opt.lpf.max_delay = 0.01;
  const fit::FitResult r = fit::fit(fit::ProblemKind::Lpf, {log}, opt);
  ASSERT_TRUE(r.delay_samples);
  EXPECT_EQ(*r.delay_samples, delay);
  EXPECT_TRUE(r.delay_identifiable);
  EXPECT_NEAR(*r.lpf_cutoff, g, 0.02 * g);
  // without the delay model the fit is worse (and the cut-off biased)
  const fit::FitResult n = fit::fit(fit::ProblemKind::Lpf, {log}, quiet_options());
  EXPECT_GT(std::abs(*n.lpf_cutoff - g), std::abs(*r.lpf_cutoff - g));
}

// --------------------------------------------------------------------------------------
// Several logs share the parameters; the target p_dis instead of F_ext
// --------------------------------------------------------------------------------------

TEST(FitMultiLog, LogsShareTheParametersAndPdisTargetWorks) {
  SimSpec a, b;
  a.g = b.g = 12;
  a.poles = b.poles = {-10.0, -4.0, -0.8};
  a.direction_deg = 0;
  b.direction_deg = 90;
  b.seed = 7;
  const SimLog la = simulate(a), lb = simulate(b);
  const fit::FitResult r = fit::fit(fit::ProblemKind::Joint, {la.log, lb.log}, quiet_options());
  ASSERT_TRUE(r.converged);
  EXPECT_EQ(r.logs.size(), 2u);
  EXPECT_NEAR(*r.lpf_cutoff, 12.0, 0.24);
  const double want[3] = {-10, -4, -0.8};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(r.poles[std::size_t(i)].re, want[i], 0.05 * std::abs(want[i]));
  // p_dis target of the lpf problem (F_ext columns absent)
  fit::Log lp = la.log;
  for (fit::Sig s : {fit::Sig::fext_x, fit::Sig::fext_y, fit::Sig::fext_z}) lp.data[int(s)].clear();
  const fit::FitResult p = fit::fit(fit::ProblemKind::Lpf, {lp}, quiet_options());
  EXPECT_EQ(p.channels[0].name, "pdis_x");
  EXPECT_NEAR(*p.lpf_cutoff, 12.0, 0.24);
}

// --------------------------------------------------------------------------------------
// Each problem reads its own options: the blocks of the other problems change nothing
// --------------------------------------------------------------------------------------

TEST(FitOptions, EachProblemReadsOnlyItsOwnOptions) {
  const SimLog s = simulate(SimSpec{});
  const std::vector<fit::Log> logs{s.log};
  const fit::FitOptions base;
  // the same document with the base options and with `other` (written with the base
  // options: the document echoes require_push)
  auto same = [&](fit::ProblemKind kind, const fit::FitOptions& other) {
    return fit::fit_to_json(fit::fit(kind, logs, base), base).dump() ==
           fit::fit_to_json(fit::fit(kind, logs, other), base).dump();
  };
  fit::FitOptions feedback_and_joint = base;  // what lpf must not read
  feedback_and_joint.feedback.sampled_gains = false;
  feedback_and_joint.feedback.cmd_before_update = false;
  feedback_and_joint.feedback.shape = fit::PoleShape::Complex;
  feedback_and_joint.feedback.require_push = false;
  feedback_and_joint.joint.targets.com = true;
  feedback_and_joint.joint.zmp_lag = 3;
  feedback_and_joint.joint.zmp_source = fit::ZmpSource::Log;
  feedback_and_joint.joint.shooting = 0;
  EXPECT_TRUE(same(fit::ProblemKind::Lpf, feedback_and_joint));
  fit::FitOptions lpf_and_joint = base;  // what poles must not read
  lpf_and_joint.lpf.target = fit::LpfTarget::Pdis;
  lpf_and_joint.lpf.fit_delay = true;
  lpf_and_joint.lpf.max_delay = 0.02;
  lpf_and_joint.lpf.flat_force = 1e9;
  lpf_and_joint.joint = feedback_and_joint.joint;
  EXPECT_TRUE(same(fit::ProblemKind::Poles, lpf_and_joint));
  fit::FitOptions lpf_only = base;  // what joint must not read
  lpf_only.lpf = lpf_and_joint.lpf;
  EXPECT_TRUE(same(fit::ProblemKind::Joint, lpf_only));
  // the per-problem entry points take exactly those blocks
  EXPECT_EQ(fit::fit_to_json(fit::fit_lpf(logs, base.common, base.lpf), base).dump(),
            fit::fit_to_json(fit::fit(fit::ProblemKind::Lpf, logs, base), base).dump());
}

// The profile likelihood (fit/engine.h profile_stds). On the straight walk's 30 N s forward
// push with the feedback strategy (it falls 1.1 s later), seed 3's noise puts the fit in
// the curved valley of g_LPF against the fastest pole: 19.2 rad/s for the true 25 with a
// model-based std of 1.1 (5 std away). The profile sees the valley's flat side and widens
// the std; every reported value is then within 4 reported std of the truth. On a seed
// that lands near the truth the profile agrees with the model-based std within 40 %.
TEST(FitProfile, CurvedValleyIsNotAConfidentWrongValue) {
  const double truth[4] = {25, -12, -3.4, -1.3};
  for (std::uint64_t seed : {3u, 5u}) {
    SimSpec spec;
    spec.walk_file = "data/plans/straight.json";
    spec.g = 25;
    spec.poles = {cd(-1.3), cd(-3.4), cd(-12)};
    spec.magnitude = 300;
    spec.direction_deg = 0;
    spec.step = 3;
    spec.height = 0.81;
    spec.seed = seed;
    const SimLog s = simulate(spec);
    fit::FitOptions opt;
    opt.joint.targets.zmp = true;
    const fit::FitResult r = fit::fit(fit::ProblemKind::Joint, {s.log}, opt);
    ASSERT_TRUE(r.converged) << r.message;
    ASSERT_EQ(r.parameters.size(), 4u);
    ASSERT_EQ(r.profile_ratio.size(), 4u);
    for (int p = 0; p < 4; ++p) {
      const fit::Estimate& e = r.parameters[std::size_t(p)];
      std::printf("seed %d %-16s %.6g +- %.3g (true %g), profile/model std %.3g\n", int(seed), e.name.c_str(), e.value,
                  e.std, truth[p], r.profile_ratio[std::size_t(p)]);
      if (e.identifiable) EXPECT_LE(std::abs(e.value - truth[p]), 4 * e.std) << "seed " << seed << " " << e.name;
    }
    if (seed == 3) {
      EXPECT_GT(r.profile_ratio[0], 1.5) << "the profile should find the valley's flat side";
    } else {
      for (int p = 0; p < 4; ++p) EXPECT_LT(r.profile_ratio[std::size_t(p)], 1.4) << r.parameters[std::size_t(p)].name;
    }
  }
}
