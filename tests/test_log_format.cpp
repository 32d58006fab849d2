// The closed-loop log format (sim/log_format.h): one list of columns serves the writer,
// the header, the sidecar and the readers (fit/log.h).
#include <gtest/gtest.h>

#include <set>

#include "gaitkit/fit/log.h"
#include "gaitkit/io/output.h"
#include "gaitkit/sim/log_format.h"
#include "support/sim_runs.h"

using namespace gaitkit;

// The header is a published format (README, users' scripts): golden.
TEST(LogFormat, HeaderIsTheDocumentedOne) {
  EXPECT_EQ(sim::log_header(),
            "t_s,phase,step,ideal_com_x_m,ideal_com_y_m,ideal_com_vx_mps,ideal_com_vy_mps,ideal_zmp_x_m,ideal_zmp_y_m,"
            "com_x_m,com_y_m,com_vx_mps,com_vy_mps,com_ax_mps2,com_ay_mps2,zmp_x_m,zmp_y_m,zmp_cmd_x_m,zmp_cmd_y_m,"
            "zmp_meas_x_m,zmp_meas_y_m,rf_fx_n,rf_fy_n,rf_fz_n,rf_tx_nm,rf_ty_nm,rf_tz_nm,lf_fx_n,lf_fy_n,lf_fz_n,"
            "lf_tx_nm,lf_ty_nm,lf_tz_nm,imu_ax_mps2,imu_ay_mps2,imu_az_mps2,push_fx_n,push_fy_n,push_fz_n,"
            "fext_raw_x_n,fext_raw_y_n,fext_raw_z_n,fext_x_n,fext_y_n,fext_z_n,pdis_x_m,pdis_y_m,xdis_x_m,xdis_y_m,"
            "xdotdis_x_mps,xdotdis_y_mps,zdis_x_m,zdis_y_m,selector_x_m,selector_y_m,alpha_x,alpha_y,target_step,"
            "target_x_m,target_y_m");
}

TEST(LogFormat, ColumnsAndSignalsAreUnique) {
  std::set<std::string> names, signals;
  for (const auto& c : sim::log_columns()) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    if (!c.signal.empty()) EXPECT_TRUE(signals.insert(c.signal).second) << c.signal;
    EXPECT_EQ(c.kind == sim::LogColumn::Kind::Number, c.number != nullptr) << c.name;
    EXPECT_EQ(c.kind == sim::LogColumn::Kind::Integer, c.integer != nullptr) << c.name;
  }
  // every canonical signal of the reader is carried by exactly one column
  for (int s = 0; s < fit::kSignalCount; ++s) {
    const auto& info = fit::signal_info(static_cast<fit::Sig>(s));
    const sim::LogColumn* c = sim::log_column_of_signal(info.name);
    ASSERT_NE(c, nullptr) << info.name;
    EXPECT_EQ(std::string(info.sim_column), c->name);
  }
}

// Written by the simulator, read back by gait-fit's reader: every signal equal to the tick
// field it came from (round-trip precision), and the in-memory log of the same ticks equal.
TEST(LogFormat, WriterAndReaderRoundTrip) {
  const auto walk = test::walk(5);
  sim::SimConfig cfg;
  cfg.sensors.force = {1.5, 0, 0};
  cfg.sensors.imu = {0.03, 0.01, 0};
  const auto push = sim::SimPush::with_impulse(25, test::ss_start(walk, 2) + 0.1, 0.1, 0.8, sim::Profile::HalfSine);
  const auto ticks = test::run(walk, push, cfg);
  test::TempDir tmp;
  {
    io::OutputFile out((tmp / "log.csv").string());
    io::CsvWriter w(out, sim::log_header());
    for (const auto& t : ticks) sim::write_log_row(w, t);
    w.flush();
    out.commit();
  }
  const fit::Log read = fit::parse_log(test::read_file(tmp / "log.csv"), "log.csv", fit::gait_sim_map());
  const fit::Log mem = fit::log_from_ticks(ticks, test::default_robot(), walk);
  ASSERT_EQ(read.rows, ticks.size());
  for (int s = 0; s < fit::kSignalCount; ++s) {
    ASSERT_TRUE(read.has(static_cast<fit::Sig>(s))) << fit::signal_info(static_cast<fit::Sig>(s)).name;
    EXPECT_EQ(read.data[s], mem.data[s]) << fit::signal_info(static_cast<fit::Sig>(s)).name;
  }
  const auto& zx = read[fit::Sig::zmp_x];
  const auto& fz = read[fit::Sig::lf_fz];
  for (std::size_t k = 0; k < ticks.size(); k += 97) {
    EXPECT_EQ(zx[k], ticks[k].p_meas[0]);
    EXPECT_EQ(fz[k], ticks[k].left.force.z());
  }
}
