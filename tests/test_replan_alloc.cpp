// A controller's re-plan loop (react::Replanner) performs no heap allocation once its
// workspace is warm, and gives exactly place_footsteps' answer. This executable interposes
// malloc to count allocations (hence a test file of its own).
#include <gtest/gtest.h>

#include <atomic>
#include <cstdlib>
#include <new>

#include "gaitkit/react/placement.h"
#include "support/plans.h"

// Every heap allocation goes through malloc/calloc/realloc (operator new and Eigen's
// aligned allocator included): the executable interposes them to count the calls. Under
// AddressSanitizer, which owns these symbols, the count is not available.
#if defined(__SANITIZE_ADDRESS__)
#define GAITKIT_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define GAITKIT_COUNT_MALLOC 0
#endif
#endif
#ifndef GAITKIT_COUNT_MALLOC
#define GAITKIT_COUNT_MALLOC 1
#endif

namespace {
std::atomic<long> g_allocations{0};
}

#if GAITKIT_COUNT_MALLOC
extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* malloc(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_malloc(n);
}
void* calloc(std::size_t n, std::size_t m) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_calloc(n, m);
}
void* realloc(void* p, std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  return __libc_realloc(p, n);
}
}
#endif

namespace gaitkit {
namespace {

plan::Footsteps single_walk(int n) {
  io::Json j = test::walk_json(n, "single");
  j["start"]["com"] = {{"x", {0.0, 0.35}}, {"y", {0.03, -0.1}}};
  return test::footsteps(j);
}

TEST(ReplanAlloc, WarmReplannerDoesNotAllocate) {
  if (!GAITKIT_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by AddressSanitizer in this build: allocations not counted";
  const plan::Footsteps f = single_walk(4);
  react::PlacementOptions opt;
  react::Replanner r;
  react::Placement out;
  r.place(f, opt, out);  // warm-up: sizes the workspace and the result
  plan::Footsteps g = f;
  const long before = g_allocations.load();
  for (int k = 0; k < 10; ++k) {
    g.timing.first = 0.6 - 0.01 * k;  // the current phase's remaining time changes
    r.place(g, opt, out);
  }
  EXPECT_EQ(g_allocations.load() - before, 0) << "heap allocations in 10 warm re-plans";
}

TEST(ReplanAlloc, WarmReplannerWithActiveStepLimitsDoesNotAllocate) {
  // The COG moving fast to the right of a right stance foot: the free left foot would land
  // across it, so the step limits are active and the two-axis QP runs every re-plan.
  if (!GAITKIT_COUNT_MALLOC) GTEST_SKIP() << "malloc is owned by AddressSanitizer in this build: allocations not counted";
  io::Json j = test::walk_json(4, "single");
  for (auto& s : j["steps"]) s["side"] = s["side"] == "left" ? "right" : "left", s["position"][1] = -s["position"][1].get<double>();
  j["start"]["com"] = {{"x", {0.0, 0.3}}, {"y", {-0.02, -0.45}}};
  const plan::Footsteps f = test::footsteps(j);
  react::PlacementOptions opt;
  robot::Robot rob;
  for (robot::Side s : robot::kSides) rob.foot(s).bounds_x = {-0.12, 0.12}, rob.foot(s).bounds_y = {-0.07, 0.07};
  opt.limits = react::step_limits(rob);
  react::Replanner r;
  react::Placement out;
  r.place(f, opt, out);
  ASSERT_TRUE(out.constraints.coupled) << "the limits must be active for this test";
  plan::Footsteps g = f;
  const long before = g_allocations.load();
  for (int k = 0; k < 10; ++k) {
    g.timing.first = 0.6 - 0.01 * k;
    r.place(g, opt, out);
  }
  EXPECT_EQ(g_allocations.load() - before, 0) << "heap allocations in 10 warm re-plans with active step limits";
  EXPECT_TRUE(out.constraints.coupled);
  const react::Placement ref = react::place_footsteps(g, opt);
  for (int a = 0; a < 2; ++a) EXPECT_EQ(out.axis[a]->solution.x, ref.axis[a]->solution.x);
}

TEST(ReplanAlloc, ReplannerEqualsOneShotAcrossShapes) {
  // Reusing one workspace over documents of different shapes (3, 4, 4 free steps, single
  // and double starts, bounded or not) gives bit-identical results to a fresh solve.
  react::Replanner r;
  react::Placement out;
  // (the last two differ from the first only in the current phase's remaining time: the
  // cached transitions of the changed segment must be recomputed)
  for (const auto& [n, phase, bound, first] : std::vector<std::tuple<int, std::string, bool, double>>{
           {4, "single", false, 0}, {6, "double", true, 0}, {5, "single", true, 0}, {4, "single", false, 0},
           {4, "single", false, 0.45}, {4, "single", false, 0.3}}) {
    io::Json j = test::walk_json(n, phase);
    j["start"]["com"] = {{"x", {0.02, 0.3}}, {"y", {0.03, -0.12}}};
    if (first > 0) j["timing"]["first"] = first;
    const plan::Footsteps f = test::footsteps(j);
    react::PlacementOptions opt;
    opt.axes = {true, n != 5};  // one shape with y switched off
    if (bound) {  // a bound just inside the unbounded deviation: active on the largest move
      const react::Placement free_sol = react::place_footsteps(f, opt);
      double d = 0;
      for (const auto& ax : free_sol.axis)
        if (ax) d = std::max(d, (ax->solution.x - ax->problem.x_ref).cwiseAbs().maxCoeff());
      opt.max_deviation = 0.99 * d;
    }
    r.place(f, opt, out);
    const react::Placement ref = react::place_footsteps(f, opt);
    ASSERT_EQ(out.free_steps, ref.free_steps);
    for (int a = 0; a < 2; ++a) {
      ASSERT_EQ(out.axis[a].has_value(), ref.axis[a].has_value());
      if (!ref.axis[a]) continue;
      EXPECT_EQ(out.axis[a]->solution.x, ref.axis[a]->solution.x) << phase << " n=" << n << " axis " << a;
      EXPECT_EQ(out.axis[a]->solution.lambda, ref.axis[a]->solution.lambda);
      EXPECT_EQ(out.axis[a]->bounded, bound);
      EXPECT_LE(out.axis[a]->terminal_residual.cwiseAbs().maxCoeff(), 1e-9);
    }
    int active = 0;
    for (const auto& ax : out.axis)
      if (ax)
        for (auto act : ax->solution.active) active += act != react::Active::None;
    EXPECT_EQ(active > 0, bound) << "the bounded shapes have an active bound";
    for (std::size_t k = 0; k < f.steps.size(); ++k)
      EXPECT_EQ(out.result.steps[k].position, ref.result.steps[k].position);
  }
}

}  // namespace
}  // namespace gaitkit
