// gait-fit's per-log signals (lib/gaitkit/fit/signals.h): the time grid, the raw external
// force (24) and the measured ZMP, against the simulator that made the log.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "gaitkit/fit/signals.h"
#include "support/fit_logs.h"

using namespace gaitkit;

namespace {
/// The message of the InputError f throws ("" when it throws none).
template <class F>
std::string input_error(F&& f) {
  try {
    f();
  } catch (const InputError& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(FitSignals, TimeStepsOfUniformAndJitteredGrids) {
  std::vector<double> t;
  for (int k = 0; k < 101; ++k) t.push_back(0.005 * k);
  const fit::TimeSteps u = fit::time_steps(t);
  EXPECT_TRUE(u.uniform);
  ASSERT_EQ(u.dt.size(), t.size());
  const double nominal = (t.back() - t.front()) / 100;
  for (double d : u.dt) EXPECT_EQ(d, nominal);  // every step the mean step, dt[0] too
  t[50] += 1e-4;                                // one late sample
  const fit::TimeSteps j = fit::time_steps(t);
  EXPECT_FALSE(j.uniform);
  EXPECT_EQ(j.dt[50], t[50] - t[49]);
  EXPECT_EQ(j.dt[51], t[51] - t[50]);
  EXPECT_EQ(j.dt[0], j.dt[1]);
}

TEST(FitSignals, RawForceIsTheSimulatorsBitForBit) {
  const test::SimLog s = test::simulate(test::SimSpec{});
  const fit::LogContext ctx = fit::log_context(s.log, "test");
  const std::vector<double> raw = fit::raw_external_force(s.log, ctx, "test");
  ASSERT_EQ(raw.size(), 3 * s.ticks.size());
  for (std::size_t k = 0; k < s.ticks.size(); ++k)
    for (int c = 0; c < 3; ++c) ASSERT_EQ(raw[3 * k + std::size_t(c)], s.ticks[k].fext_raw(c)) << "tick " << k;
}

TEST(FitSignals, MeasuredZmpAgreesWithTheSimulator) {
  // the simulator's measured ZMP is sim::measured_zmp of its sensor wrenches over the feet
  // in contact; the fit rebuilds it from the logged wrenches and the walk
  test::SimSpec spec;
  spec.torque_noise = 0.5;
  const test::SimLog s = test::simulate(spec);
  const std::vector<double> z = fit::measured_zmp(s.log, "test");
  ASSERT_EQ(z.size(), 2 * s.ticks.size());
  double max_diff = 0;
  for (std::size_t k = 0; k < s.ticks.size(); ++k)
    for (std::size_t a = 0; a < 2; ++a) max_diff = std::max(max_diff, std::abs(z[2 * k + a] - s.ticks[k].p_meas[a]));
  std::printf("measured ZMP: max |fit - sim| = %.3g m over %zu ticks\n", max_diff, s.ticks.size());
  EXPECT_LE(max_diff, 1e-12);
  // without the walk (planned or executed) there are no foot positions: an error in the
  // words of the log
  fit::Log no_walk = s.log;
  no_walk.walk.reset();
  no_walk.executed_walk.reset();
  const std::string e = input_error([&] { (void)fit::measured_zmp(no_walk, "test"); });
  EXPECT_NE(e.find("needs the walk"), std::string::npos) << e;
  EXPECT_EQ(e.find("--"), std::string::npos) << e;
}

TEST(FitSignals, NoRobotIsAnErrorInDomainWords) {
  const test::SimLog s = test::simulate(test::SimSpec{});
  fit::Log log = s.log;
  log.robot.reset();
  EXPECT_EQ(input_error([&] { (void)fit::log_context(log, "lpf"); }),
            "sim: no robot model: the log has no sidecar (sim.meta.json) with a robot and none was given; needed by "
            "lpf for the mass");
}
