// Planning and sampling costs: the analytic plan (closed form (13), rest BVP of [9]) and
// the preview controller of Kajita et al. 2003 it is compared with (paper Sec. II, Fig. 2).
//
//   BM_PlanRest100       plan_analytic of a 100-step rest walk (layout + BVP), per plan.
//   BM_SampleAnalytic    plan::Sampler over that plan at dt = 1 ms, items = samples.
//   BM_SamplePreview     PreviewController over the same walk at dt = 1 ms (N = 1600
//                        preview samples per axis), items = samples. The gains and the
//                        reference ZMP samples are computed outside the timed loop, as the
//                        plan is for BM_SampleAnalytic: both measure the per-sample cost of
//                        producing COG/ZMP from a precomputed description of the walk.
//   BM_SamplePreviewFull the same including preview_gains and reference_zmp_samples in
//                        the timed loop (the whole cost of gait-plan --method preview
//                        apart from the CSV).
#include <benchmark/benchmark.h>

#include <sstream>
#include <string>

#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/plan/preview.h"
#include "gaitkit/plan/sampler.h"

namespace {

namespace plan = gaitkit::plan;

constexpr double kDt = 1e-3;

/// A rest walk of `n` steps: alternating feet at y = +-0.09 m, 0.2 m per step, the last
/// step closing beside the previous one; SS 0.7 s, DS 0.1 s, rests of 1 s, z_c = 0.8 m.
plan::Footsteps rest_walk(int n) {
  std::ostringstream js;
  js << R"({"schema":"gaitkit.footsteps/1","gravity":9.81,"com_height":0.8,)"
     << R"("timing":{"single_support":0.7,"double_support":0.1,"rest_start":1.0,"rest_end":1.0},)"
     << R"("start":{"phase":"rest"},"steps":[)";
  for (int i = 0; i < n; ++i) {
    const bool left = i % 2 == 0;
    const int advance = i == 0 ? 0 : (i == n - 1 ? i - 2 : i - 1);
    js << (i ? "," : "") << R"({"side":")" << (left ? "left" : "right") << R"(","position":[)" << 0.2 * advance
       << "," << (left ? 0.09 : -0.09) << ",0]}";
  }
  js << "]}";
  return plan::footsteps_from_document(gaitkit::io::parse_document(js.str(), "bench.json", "footsteps"));
}

const plan::Footsteps& walk100() {
  static const plan::Footsteps f = rest_walk(100);
  return f;
}

plan::PreviewParams preview_params(const plan::Footsteps& f) {
  plan::PreviewParams p;
  p.dt = kDt;
  p.com_height = *f.com_height;
  p.gravity = f.gravity;
  p.q = 1.0;
  p.r = 1e-6;
  p.horizon = 1.6;
  return p;
}

void BM_PlanRest100(benchmark::State& state) {
  const plan::Footsteps& f = walk100();
  for (auto _ : state) {
    plan::Plan p = plan::plan_analytic(f);
    benchmark::DoNotOptimize(p);
  }
  state.counters["segments"] = double(plan::plan_analytic(f).segments().size());
}
BENCHMARK(BM_PlanRest100)->Unit(benchmark::kMicrosecond);

void BM_SampleAnalytic(benchmark::State& state) {
  const plan::Plan p = plan::plan_analytic(walk100());
  std::size_t samples = 0;
  for (auto _ : state) {
    plan::Sampler sampler(p, kDt);
    plan::PlanState s;
    while (sampler.next(s)) {
      benchmark::DoNotOptimize(s.axis[0].x);
      benchmark::DoNotOptimize(s.axis[1].x);
      ++samples;
    }
  }
  state.SetItemsProcessed(int64_t(samples));
  state.counters["samples"] = double(plan::Sampler(p, kDt).size());
}
BENCHMARK(BM_SampleAnalytic)->Unit(benchmark::kMillisecond);

/// Runs the controller over `ref` from rest (coordinates relative to the first ZMP).
std::size_t run_preview(const plan::PreviewParams& prm, const plan::PreviewGains& gains,
                        const std::array<std::vector<double>, 2>& ref) {
  plan::PreviewController ctl(prm, gains);
  const std::size_t n = std::size_t(ctl.horizon_samples());
  const std::size_t count = ref[0].size() - n;
  const double o[2] = {ref[0][0], ref[1][0]};
  for (std::size_t k = 0; k < count; ++k) {
    const auto zmp = ctl.step([&](int a, int j) { return ref[a][k + std::size_t(j)] - o[a]; });
    benchmark::DoNotOptimize(zmp);
    benchmark::DoNotOptimize(ctl.state(0)(0));
    benchmark::DoNotOptimize(ctl.state(1)(0));
  }
  return count;
}

void BM_SamplePreview(benchmark::State& state) {
  const plan::Footsteps& f = walk100();
  const plan::PreviewParams prm = preview_params(f);
  const plan::PreviewGains gains = plan::preview_gains(prm);
  const auto ref = plan::reference_zmp_samples(f, kDt, std::size_t(gains.gp.size()));
  std::size_t samples = 0;
  for (auto _ : state) samples += run_preview(prm, gains, ref);
  state.SetItemsProcessed(int64_t(samples));
  state.counters["horizon"] = double(gains.gp.size());
}
BENCHMARK(BM_SamplePreview)->Unit(benchmark::kMillisecond);

void BM_SamplePreviewFull(benchmark::State& state) {
  const plan::Footsteps& f = walk100();
  const plan::PreviewParams prm = preview_params(f);
  std::size_t samples = 0;
  for (auto _ : state) {
    const plan::PreviewGains gains = plan::preview_gains(prm);
    const auto ref = plan::reference_zmp_samples(f, kDt, std::size_t(gains.gp.size()));
    samples += run_preview(prm, gains, ref);
  }
  state.SetItemsProcessed(int64_t(samples));
}
BENCHMARK(BM_SamplePreviewFull)->Unit(benchmark::kMillisecond);

}  // namespace
