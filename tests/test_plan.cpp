// The analytic planner: layout (ERRATA E6), propagation (14), rest-to-rest BVP, sampling.
#include <gtest/gtest.h>

#include <cmath>

#include "gaitkit/plan/plan.h"
#include "gaitkit/plan/plan_io.h"
#include "gaitkit/plan/sampler.h"
#include "support/ode.h"
#include "support/plans.h"

using namespace gaitkit;

namespace {

// Every segment of the plan against RK4 (errors in m, relative to max(1 m, |x|): a
// single/double start from an arbitrary COG state diverges to many metres) from the closed-form state at its start, and
// continuity of x, xdot at every boundary. (Integrating the whole plan in one go would
// measure the unstable mode amplifying round-off, e^{w T_total}, not the closed form.)
double max_ode_error(const plan::Plan& p) {
  double err = 0;
  const auto& segs = p.segments();
  for (std::size_t j = 0; j < segs.size(); ++j) {
    const auto& s = segs[j];
    for (int a = 0; a < 2; ++a) {
      const auto& ax = s.axis[a];
      const auto s0 = ax.at(0);
      const int n = std::max(200, int(s.spec.duration * 4000));
      for (double frac : {0.5, 1.0}) {
        const auto ref = test::integrate_lipm(ax.omega(), [&](double t) { return ax.zmp()(t); }, {s0.x, s0.v},
                                              frac * s.spec.duration, int(n * frac));
        const auto st = ax.at(frac * s.spec.duration);
        const double scale = std::max({1.0, std::abs(ref.x), std::abs(ref.v) / ax.omega()});
        err = std::max({err, std::abs(st.x - ref.x) / scale, std::abs(st.v - ref.v) / ax.omega() / scale});
      }
      if (j + 1 < segs.size()) {
        const auto e = ax.at(s.spec.duration), b = segs[j + 1].axis[a].at(0);
        const double scale = std::max({1.0, std::abs(e.x), std::abs(e.v) / ax.omega()});
        err = std::max({err, std::abs(e.x - b.x) / scale, std::abs(e.v - b.v) / ax.omega() / scale});
      }
    }
  }
  return err;
}

}  // namespace

struct RandomCase {
  unsigned seed;
  const char* phase;
  bool vary_height;
};

class RandomPlans : public ::testing::TestWithParam<RandomCase> {};

TEST_P(RandomPlans, ClosedFormAgreesWithOdeIntegration) {
  const auto c = GetParam();
  const auto f = test::footsteps(test::random_plan_json(c.seed, c.phase, c.vary_height));
  const auto p = plan::plan_analytic(f);
  EXPECT_LE(max_ode_error(p), 1e-9);
}

TEST_P(RandomPlans, ZmpAtSupportBoundsIsFootPlusRotatedOffset) {
  const auto c = GetParam();
  const auto f = test::footsteps(test::random_plan_json(c.seed, c.phase, c.vary_height));
  const auto p = plan::plan_analytic(f);
  int ss = 0;
  for (const auto& s : p.segments()) {
    if (s.spec.phase != plan::Phase::SS) continue;
    ++ss;
    const auto& foot = f.steps[s.spec.step];
    const Eigen::Vector3d ini = foot.position + plan::yaw_rotation(foot.yaw) * f.zmp_ini;
    const Eigen::Vector3d end = foot.position + plan::yaw_rotation(foot.yaw) * f.zmp_end;
    for (int a = 0; a < 2; ++a) {
      if (!(c.phase == std::string("single") && s.spec.step == 0)) EXPECT_NEAR(s.axis[a].at(0).p, ini(a), 1e-12);
      EXPECT_NEAR(s.axis[a].at(s.spec.duration).p, end(a), 1e-12);
      EXPECT_NEAR(s.axis[a].zmp().d1(0), 0.0, 1e-12);  // (17)
      EXPECT_NEAR(s.axis[a].zmp().d1(s.spec.duration), 0.0, 1e-11);
    }
  }
  EXPECT_GT(ss, 0);
}

INSTANTIATE_TEST_SUITE_P(All, RandomPlans,
                         ::testing::Values(RandomCase{1, "rest", false}, RandomCase{2, "rest", true},
                                           RandomCase{3, "rest", true}, RandomCase{4, "single", false},
                                           RandomCase{5, "single", true}, RandomCase{6, "double", false},
                                           RandomCase{7, "double", true}, RandomCase{8, "rest", false}),
                         [](const auto& info) {
                           return std::string(info.param.phase) + "_seed" + std::to_string(info.param.seed) +
                                  (info.param.vary_height ? "_com_z" : "_height");
                         });

TEST(RestPlan, StartsAndEndsAtRest) {
  for (unsigned seed : {11u, 12u, 13u}) {
    const auto f = test::footsteps(test::random_plan_json(seed, "rest", seed % 2));
    const auto p = plan::plan_analytic(f);
    const auto segs = plan::layout(f);
    const auto s0 = p.at(0), s1 = p.terminal();
    for (int a = 0; a < 2; ++a) {
      EXPECT_LE(std::abs(s0.axis[a].v), 1e-12);
      EXPECT_LE(std::abs(s1.axis[a].v), 1e-12);
      EXPECT_NEAR(s0.axis[a].x, segs.front().zmp_start(a), 1e-12);
      EXPECT_NEAR(s1.axis[a].x, segs.back().zmp_end(a), 1e-12);
      // the rest segments hold the ZMP: same value and zero velocity at both ends
      for (const auto* s : {&p.segments().front(), &p.segments().back()}) {
        const auto& z = s->axis[a].zmp();
        EXPECT_NEAR(z(0), z(s->spec.duration), 1e-12);
        EXPECT_NEAR(z.d1(0), 0.0, 1e-12);
        EXPECT_NEAR(z.d1(s->spec.duration), 0.0, 1e-11);
      }
    }
  }
}

// ERRATA E6: single start m = 2n+1 (SS, DS, ..., SS), double start m = 2n+2, with n the
// number of free feet (single: all after foot 0; double: all after feet 0 and 1).
TEST(LayoutE6, SegmentCountsAndBoundaryMapping) {
  const auto single = plan::layout(test::footsteps(test::walk_json(5, "single")));
  ASSERT_EQ(single.size(), 2u * 4 + 1);
  EXPECT_EQ(single.front().phase, plan::Phase::SS);
  EXPECT_EQ(single.back().phase, plan::Phase::SS);
  for (std::size_t j = 0; j < single.size(); ++j) EXPECT_EQ(single[j].step, int((j + 1) / 2));
  const auto dbl = plan::layout(test::footsteps(test::walk_json(5, "double")));
  ASSERT_EQ(dbl.size(), 2u * 3 + 2);
  EXPECT_EQ(dbl.front().phase, plan::Phase::DS);
  EXPECT_NEAR(dbl.front().zmp_start.x(), 0.0, 0);  // T1 -> foot 0 + R x_end
  EXPECT_NEAR(dbl.front().zmp_end.x(), 0.2, 1e-15);
  const auto rest = plan::layout(test::footsteps(test::walk_json(8, "rest")));
  EXPECT_EQ(rest.size(), 15u);  // the ShortWalk count for 8 steps
}

TEST(SinglePlan, PropagatesFromStartCom) {
  auto j = test::walk_json(4, "single");
  j["start"]["com"] = {{"x", {0.01, 0.3}}, {"y", {-0.02, 0.1}}};
  const auto p = plan::plan_analytic(test::footsteps(j));
  EXPECT_DOUBLE_EQ(p.at(0).axis[0].x, 0.01);
  EXPECT_NEAR(p.at(0).axis[0].v, 0.3, 1e-15);
  EXPECT_NEAR(p.at(0).axis[1].v, 0.1, 1e-15);
  EXPECT_LE(max_ode_error(p), 1e-9);
}

TEST(Sampler, GridTimesCountAndAgreementWithClosedForm) {
  const auto f = test::footsteps(test::random_plan_json(21, "rest", true));
  const auto p = plan::plan_analytic(f);
  const double dt = 0.003;  // does not divide the segment durations
  plan::Sampler s(p, dt);
  const double T = p.t_end();
  const std::size_t grid = std::size_t(std::floor(T / dt));
  const bool off = std::abs(grid * dt - T) > 1e-9;
  EXPECT_EQ(s.size(), grid + 1 + (off ? 1 : 0));
  plan::PlanState st;
  std::size_t k = 0;
  double max_rel = 0;
  while (s.next(st)) {
    const double t_expect = (k <= grid) ? k * dt : T;
    EXPECT_EQ(st.t, t_expect);  // k*dt, not accumulated
    const auto ref = p.at(st.t);
    EXPECT_EQ(st.segment, ref.segment);
    for (int a = 0; a < 2; ++a) {
      const double scale = 1 + std::abs(ref.axis[a].x);
      max_rel = std::max(max_rel, std::abs(st.axis[a].x - ref.axis[a].x) / scale);
      max_rel = std::max(max_rel, std::abs(st.axis[a].v - ref.axis[a].v) / (1 + std::abs(ref.axis[a].v)));
      EXPECT_EQ(st.axis[a].p, ref.axis[a].p);
    }
    ++k;
  }
  EXPECT_EQ(k, s.size());
  EXPECT_LE(max_rel, 1e-12);
}

TEST(Sampler, BoundarySampleBelongsToTheSegmentStartingThere) {
  const auto p = plan::plan_analytic(test::footsteps(test::walk_json(5, "rest")));
  plan::Sampler s(p, 0.1);  // every boundary (1.0, 0.1, 0.7 multiples) is on this grid
  plan::PlanState st;
  int checked = 0;
  while (s.next(st)) {
    for (std::size_t j = 1; j < p.segments().size(); ++j)
      if (std::abs(st.t - p.segments()[j].t_start) < 1e-9) {
        EXPECT_EQ(st.segment, j) << "t = " << st.t;
        ++checked;
      }
  }
  EXPECT_EQ(checked, int(p.segments().size()) - 1);
}

TEST(PlanJson, RoundTripGivesTheSameTrajectory) {
  const auto f = test::footsteps(test::random_plan_json(31, "rest", true));
  const auto p = plan::plan_analytic(f);
  const io::Json j = plan::plan_to_json(p, &f);
  const auto q = plan::plan_from_document(io::parse_document(j.dump(), "plan.json", "plan"));
  ASSERT_EQ(q.segments().size(), p.segments().size());
  for (double t = 0; t < p.t_end(); t += 0.0137) {
    const auto a = p.at(t), b = q.at(t);
    for (int k = 0; k < 2; ++k) {
      EXPECT_NEAR(a.axis[k].x, b.axis[k].x, 1e-12);
      EXPECT_NEAR(a.axis[k].v, b.axis[k].v, 1e-12);
      EXPECT_EQ(a.axis[k].p, b.axis[k].p);
    }
  }
}
