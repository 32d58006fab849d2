// Reactive re-planning and closed-loop simulation benchmarks.
#include <benchmark/benchmark.h>

#include <cmath>

#include "gaitkit/io/json.h"
#include "gaitkit/plan/preview.h"
#include "gaitkit/react/placement.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/react/step_timing.h"
#include "gaitkit/sim/closed_loop.h"

using namespace gaitkit;

namespace {

io::Json walk_json(int n, const char* phase) {
  io::Json steps = io::Json::array();
  for (int i = 0; i < n; ++i) {
    const bool rest = std::string(phase) == "rest";
    const double x = rest ? 0.2 * std::max(0, i - 1) : 0.2 * i;
    steps.push_back({{"side", i % 2 ? "right" : "left"}, {"position", {x, i % 2 ? -0.09 : 0.09, 0.0}}});
  }
  if (std::string(phase) == "rest") steps.back()["position"][0] = steps[n - 2]["position"][0];
  io::Json j = {{"schema", "gaitkit.footsteps/1"}, {"gravity", 9.81}, {"com_height", 0.81},
                {"timing", {{"single_support", 0.7}, {"double_support", 0.1}, {"rest_start", 1.0}, {"rest_end", 1.0}}},
                {"start", {{"phase", phase}}}, {"steps", steps}};
  if (std::string(phase) == "single") j["start"]["com"] = {{"x", {0.0, 0.35}}, {"y", {0.03, -0.1}}};
  return j;
}

plan::Footsteps footsteps(const io::Json& j) {
  return plan::footsteps_from_document(io::parse_document(j.dump(), "bench.json", "footsteps"));
}

}  // namespace

// One re-plan of 3 free steps (SS + 3 steps, 3.1 s window): layout, chain (14) and the
// QP (21) for x and y.
static void BM_Replan3Steps(benchmark::State& state) {
  plan::Footsteps f = footsteps(walk_json(4, "single"));
  react::PlacementOptions opt;
  react::Replanner replanner;  // workspace and result reused: no allocation after the first call
  react::Placement p;
  int k = 0;
  for (auto _ : state) {
    // as in a controller, the remaining time of the current phase changes every re-plan
    f.timing.first = 0.6 - 1e-3 * (k++ % 400);
    replanner.place(f, opt, p);
    benchmark::DoNotOptimize(p.axis[0]->solution.x.data());
    benchmark::DoNotOptimize(p.axis[1]->solution.x.data());
  }
}
BENCHMARK(BM_Replan3Steps);

// The same re-plan with the robot's step limits active (react/step_limits.h): the COG moving
// fast to the right over a right stance foot, so the left foot's free solution lands across
// it and the two-axis QP (dual active set) runs on every call; workspace reused.
static void BM_Replan3StepsLimited(benchmark::State& state) {
  io::Json j = walk_json(4, "single");
  for (auto& s : j["steps"]) s["side"] = s["side"] == "left" ? "right" : "left", s["position"][1] = -s["position"][1].get<double>();
  j["start"]["com"] = {{"x", {0.0, 0.3}}, {"y", {-0.02, -0.45}}};
  plan::Footsteps f = footsteps(j);
  react::PlacementOptions opt;
  robot::Robot rob;
  for (robot::Side s : robot::kSides) rob.foot(s).bounds_x = {-0.12, 0.12}, rob.foot(s).bounds_y = {-0.07, 0.07};
  opt.limits = react::step_limits(rob);
  react::Replanner replanner;
  react::Placement p;
  int k = 0, coupled = 0;
  for (auto _ : state) {
    f.timing.first = 0.6 - 1e-3 * (k++ % 400);
    replanner.place(f, opt, p);
    coupled += p.constraints.coupled;
    benchmark::DoNotOptimize(p.axis[0]->solution.x.data());
    benchmark::DoNotOptimize(p.axis[1]->solution.x.data());
  }
  state.counters["coupled_share"] = double(coupled) / double(std::max(k, 1));
}
BENCHMARK(BM_Replan3StepsLimited);

// The timing decision of a re-plan of 3 free steps (react/step_timing.h): the window QP at
// the current timing (its step change's cost), the bounded 1-D search over the remaining
// single-support time, and the window QP at the chosen timing, x and y, reused workspace.
static void BM_ReplanTiming3Steps(benchmark::State& state) {
  plan::Footsteps f = footsteps(walk_json(4, "single"));
  const plan::Footsteps nominal = f;
  react::PlacementOptions opt;
  react::Replanner replanner;
  react::Placement p;
  const react::TimingLimits limits;
  const double w = std::sqrt(9.81 / 0.81);
  int k = 0;
  for (auto _ : state) {
    const double tau_c = 0.6 - 1e-3 * (k++ % 400), elapsed = 0.7 - tau_c;
    f.timing.first = tau_c;
    replanner.place(f, opt, p);
    double cost = 0;
    for (std::size_t i = 0; i < p.result.steps.size(); ++i)
      cost += (p.result.steps[i].position - nominal.steps[i].position).head<2>().squaredNorm();
    const react::TimingChoice c = react::choose_remaining_time(cost, w, elapsed, tau_c, tau_c, 1e-3, limits);
    f.timing.first = c.remaining;
    replanner.place(f, opt, p);
    benchmark::DoNotOptimize(p.axis[0]->solution.x.data());
    benchmark::DoNotOptimize(p.axis[1]->solution.x.data());
  }
}
BENCHMARK(BM_ReplanTiming3Steps);

// The same through the one-shot place_footsteps (fresh workspace and result, as gait-react
// calls it).
static void BM_Replan3StepsOneShot(benchmark::State& state) {
  const plan::Footsteps f = footsteps(walk_json(4, "single"));
  react::PlacementOptions opt;
  for (auto _ : state) {
    auto p = react::place_footsteps(f, opt);
    benchmark::DoNotOptimize(p.axis[0]->solution.x.data());
  }
}
BENCHMARK(BM_Replan3StepsOneShot);

// The preview-control equivalent of that re-plan: running the preview controller over the
// same 3.1 s window at 5 ms (gains precomputed, as a controller would have them).
static void BM_Replan3StepsPreview(benchmark::State& state) {
  const plan::Footsteps f = footsteps(walk_json(6, "rest"));
  plan::PreviewParams prm;
  prm.com_height = 0.81;
  const plan::PreviewGains gains = plan::preview_gains(prm);
  const int n = int(std::llround(3.1 / prm.dt));
  const auto ref = plan::reference_zmp_samples(f, prm.dt, std::size_t(gains.gp.size()) + 1);
  for (auto _ : state) {
    plan::PreviewController ctl(prm, gains);
    for (int k = 0; k < n; ++k) {
      auto z = ctl.step([&](int a, int j) { return ref[a][std::size_t(k + j)]; });
      benchmark::DoNotOptimize(z);
    }
  }
}
BENCHMARK(BM_Replan3StepsPreview)->Unit(benchmark::kMicrosecond);

// 10 s closed loop at 1 kHz: a 10-step walk (8.5 s) + 1.5 s settling, a 30 N s push in the
// single support of step 3 handled by the combined strategy (re-plans included), no log.
static void BM_Sim10s(benchmark::State& state) {
  const plan::Footsteps f = footsteps(walk_json(10, "rest"));
  robot::Robot r;
  r.name = "bench";
  r.mass = 58;
  r.com_height = 0.81;
  r.omega = std::sqrt(9.81 / 0.81);
  for (auto& ft : r.feet) {
    ft.length = 0.24;
    ft.width = 0.14;
    ft.ankle = {0, 0, 0.105};
    robot::complete_foot(ft, false);
  }
  sim::SimConfig cfg;
  cfg.settle = 1.5;  // plan 8.5 s + 1.5 s
  const auto push = sim::SimPush::with_impulse(state.range(0), 1.0 + 0.1 + 3 * 0.8 + 0.05, 0.1, 0.0, sim::Profile::Rectangle);
  std::size_t ticks = 0;
  for (auto _ : state) {
    auto res = sim::simulate(f, r, state.range(0) > 0 ? std::optional<sim::SimPush>(push) : std::nullopt, cfg);
    ticks = res.ticks;
    benchmark::DoNotOptimize(res.peak_zmp_deviation);
  }
  state.counters["ticks"] = double(ticks);
}
BENCHMARK(BM_Sim10s)->Arg(0)->Arg(30)->Unit(benchmark::kMillisecond);
