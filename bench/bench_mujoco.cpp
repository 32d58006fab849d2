// The multibody plant: a 10 s walk on the HRP-2-class MuJoCo model against bare mj_step.
#include <benchmark/benchmark.h>

#include <mujoco/mujoco.h>

#include <chrono>
#include <ctime>
#include <string>

#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/mujoco_model.h"
#include "gaitkit/sim/mujoco_plant.h"

using namespace gaitkit;

namespace {
std::string source(const std::string& rel) { return std::string(GAITKIT_SOURCE_DIR) + "/" + rel; }
}  // namespace

// straight.json (9.5 s with the settling time) at 1 ms, combined strategy, no push: the whole
// loop (controller, IK, servos, sensors, plant) per iteration. Counters: the ratio of the loop's
// time to bare mj_step on the same model for the same number of ticks (the robot standing at its
// initial posture; CPU time, and wall time), and the real-time factor (simulated s per wall s,
// and per CPU s).
static void BM_MujocoWalk10s(benchmark::State& state) {
  const plan::Footsteps walk = plan::load_footsteps(source("data/plans/straight.json"));
  const robot::Robot robot = robot::load_robot(source("data/robots/robot.json"));
  const std::string model = source("data/robots/hrp2class.xml");
  sim::SimConfig cfg;
  std::size_t ticks = 0;
  double loop_s = 0, step_s = 0, loop_cpu = 0, step_cpu = 0;  // wall and process CPU time
  using clock = std::chrono::steady_clock;
  for (auto _ : state) {
    const auto t0 = clock::now();
    const std::clock_t c0 = std::clock();
    sim::ClosedLoop loop(walk, robot, cfg);
    sim::MujocoPlant plant(robot, model, walk, cfg.dt, cfg.sensors);
    const sim::SimResult res = loop.run(plant, std::nullopt);
    const auto t1 = clock::now();
    const std::clock_t c1 = std::clock();
    ticks = res.ticks;
    benchmark::DoNotOptimize(res.peak_zmp_deviation);
    state.PauseTiming();
    mjData* d = mj_makeData(plant.model());
    const sim::MujocoIndex index = sim::index_mujoco_model(plant.model(), model);
    sim::reset_to_init(plant.model(), d, index);
    const auto t2 = clock::now();
    const std::clock_t c2 = std::clock();
    for (std::size_t k = 0; k < ticks; ++k) mj_step(plant.model(), d);
    const auto t3 = clock::now();
    const std::clock_t c3 = std::clock();
    loop_cpu += double(c1 - c0) / CLOCKS_PER_SEC;
    step_cpu += double(c3 - c2) / CLOCKS_PER_SEC;
    mj_deleteData(d);
    state.ResumeTiming();
    loop_s += std::chrono::duration<double>(t1 - t0).count();
    step_s += std::chrono::duration<double>(t3 - t2).count();
  }
  state.counters["ticks"] = double(ticks);
  state.counters["ratio_to_mj_step"] = loop_cpu / step_cpu;  // CPU time: independent of other load
  state.counters["ratio_to_mj_step_wall"] = loop_s / step_s;
  state.counters["realtime_factor"] = double(ticks) * cfg.dt * double(state.iterations()) / loop_s;
  state.counters["realtime_factor_cpu"] = double(ticks) * cfg.dt * double(state.iterations()) / loop_cpu;
}
BENCHMARK(BM_MujocoWalk10s)->Unit(benchmark::kMillisecond)->Iterations(3);
