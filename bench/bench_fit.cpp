// gait-fit costs on a 10 s log at 1 kHz (data/plans/straight.json with 1.5 s settle,
// 60 N x 0.1 s push, 3 N force / 0.05 m/s^2 IMU noise, feedback strategy).
//
//   BM_FitJoint10s     the joint problem (default target: the logged ZMP command, replay of
//                      estimator + feedback from the sensors): multi-start, two stages,
//                      covariance. Target <= 1 s.
//   BM_FitJoint10sZmp  the joint problem against the measured ZMP from the ankle wrenches
//                      (saturated to the support of the executed walk). Target <= 1 s.
//   BM_FitJoint10sCom  the joint problem against the COG (closed loop, multiple shooting).
//   BM_FitLpf10s, BM_FitPoles10s  the two equation/output-error sub-problems.
//   BM_ReadLog10s      parsing the 10 s gait-sim CSV (61 columns) into signals.
#include <benchmark/benchmark.h>

#include <cstdio>
#include <filesystem>
#include <fstream>

#include "gaitkit/fit/log.h"
#include "gaitkit/fit/problems.h"
#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/closed_loop.h"

#ifndef GAITKIT_BENCH_SOURCE_DIR
#define GAITKIT_BENCH_SOURCE_DIR "."
#endif

namespace {

using namespace gaitkit;

std::string source_dir() {
  if (const char* e = std::getenv("GAITKIT_SOURCE_DIR")) return e;
  // bench/ is beside lib/: find data/ from this file's location at build time or the cwd
  for (std::string d : {std::string(GAITKIT_BENCH_SOURCE_DIR), std::string("."), std::string(".."), std::string("../..")})
    if (std::filesystem::exists(d + "/data/plans/straight.json")) return d;
  return ".";
}

struct Data {
  fit::Log log;
  std::string csv;
};

const Data& data10s() {
  static const Data d = [] {
    const std::string src = source_dir();
    const plan::Footsteps walk = plan::load_footsteps(src + "/data/plans/straight.json");
    const robot::Robot robot = robot::load_robot(src + "/data/robots/robot.json");
    sim::SimConfig cfg;
    cfg.strategy = sim::Strategy::Feedback;
    cfg.settle = 1.5;
    cfg.sensors.force = {3, 0, 0};
    cfg.sensors.imu = {0.05, 0, 0};
    const std::string js = R"({"schema":"gaitkit.push/1","onset":{"step":3,"fraction":0.1},"duration":0.1,)"
                           R"("profile":"rectangle","magnitude":60,"direction_deg":20,"height":0.8})";
    const auto push = sim::sim_push_from_document(io::parse_document(js, "push.json", "push"), "push.json",
                                                  plan::plan_analytic(walk));
    std::vector<sim::Tick> ticks;
    const sim::SimResult res = sim::simulate(walk, robot, push, cfg, [&](const sim::Tick& t) { ticks.push_back(t); });
    Data out;
    out.log = fit::log_from_ticks(ticks, robot, walk, "bench", &res.final_walk, res.replan_times);
    // the same log as gait-sim writes it
    const std::string path = (std::filesystem::temp_directory_path() / "gaitkit-bench-fit.csv").string();
    {
      io::OutputFile f(path);
      io::CsvWriter w(f, sim::log_header());
      for (const auto& t : ticks) sim::write_log_row(w, t);
      w.flush();
      f.commit();
    }
    out.csv = io::read_text(path);
    std::filesystem::remove(path);
    return out;
  }();
  return d;
}

void run_fit(benchmark::State& state, fit::ProblemKind p, const fit::FitOptions& opt) {
  const Data& d = data10s();
  const std::vector<fit::Log> logs{d.log};
  double cost = 0;
  for (auto _ : state) {
    const fit::FitResult r = fit::fit(p, logs, opt);
    cost = r.cost;
    benchmark::DoNotOptimize(cost);
  }
  state.counters["samples"] = double(d.log.rows);
}

void BM_FitJoint10s(benchmark::State& state) { run_fit(state, fit::ProblemKind::Joint, {}); }
void BM_FitJoint10sZmp(benchmark::State& state) {
  fit::FitOptions o;
  o.joint.targets.zmp = true;
  run_fit(state, fit::ProblemKind::Joint, o);
}
void BM_FitJoint10sCom(benchmark::State& state) {
  fit::FitOptions o;
  o.joint.targets.com = true;
  run_fit(state, fit::ProblemKind::Joint, o);
}
void BM_FitLpf10s(benchmark::State& state) { run_fit(state, fit::ProblemKind::Lpf, {}); }
void BM_FitPoles10s(benchmark::State& state) { run_fit(state, fit::ProblemKind::Poles, {}); }

void BM_ReadLog10s(benchmark::State& state) {
  const Data& d = data10s();
  const fit::LogMap map = fit::gait_sim_map();
  for (auto _ : state) {
    fit::Log l = fit::parse_log(d.csv, "bench.csv", map);
    benchmark::DoNotOptimize(l.rows);
  }
  state.SetBytesProcessed(std::int64_t(state.iterations()) * std::int64_t(d.csv.size()));
}

}  // namespace

BENCHMARK(BM_FitJoint10s)->Unit(benchmark::kMillisecond)->MinTime(2.0);
BENCHMARK(BM_FitJoint10sZmp)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitJoint10sCom)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitLpf10s)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_FitPoles10s)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_ReadLog10s)->Unit(benchmark::kMillisecond);
