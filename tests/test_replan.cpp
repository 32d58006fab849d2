// Immediate modification (Sec. II, Fig. 2) and the push pipeline (Sec. V).
#include <gtest/gtest.h>

#include "gaitkit/io/error.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/react/push_reaction.h"
#include "gaitkit/react/replan.h"
#include "support/ode.h"
#include "support/plans.h"

using namespace gaitkit;

namespace {
plan::ComState state_at(const plan::Plan& p, double t) {
  const auto s = p.at(t);
  return {Eigen::Vector2d(s.axis[0].x, s.axis[0].v), Eigen::Vector2d(s.axis[1].x, s.axis[1].v)};
}
}  // namespace

class Modification : public ::testing::TestWithParam<double> {};

TEST_P(Modification, ContinuousAtTheSpliceImposedStepHonouredEndsAtRest) {
  const double t = GetParam();
  const auto walk = test::footsteps(test::walk_json(8, "rest"));
  const auto current = plan::plan_analytic(walk);
  react::StepChange ch = react::parse_step_change("4:x=0.65,y=0.15");
  const auto changed = react::apply_change(walk, ch);
  const auto re = react::replan_from(changed, walk, current, t, state_at(current, t));
  const auto spliced = react::splice(current, t, re);
  const auto before = current.at(t - 1e-12), after = spliced.at(t);
  for (int a = 0; a < 2; ++a) {
    EXPECT_NEAR(after.axis[a].x, before.axis[a].x, 1e-10);
    EXPECT_NEAR(after.axis[a].v, before.axis[a].v, 1e-9);
    // A change just before landing puts the free quartic on a short remainder (0.08 s at
    // t = 3.42): its large coefficient costs a few digits, ~1e-11 here.
    EXPECT_NEAR(re.at(t).axis[a].x, current.at(t).axis[a].x, 1e-10);
    EXPECT_NEAR(re.at(t).axis[a].v, current.at(t).axis[a].v, 1e-10);
    EXPECT_NEAR(re.at(t).axis[a].p, current.at(t).axis[a].p, 1e-12);  // the ZMP is continuous too
    EXPECT_NEAR(re.terminal().axis[a].v, 0.0, 1e-12);
  }
  // the SS on step 4 holds the ZMP on the new position
  bool found = false;
  for (const auto& s : spliced.segments())
    if (s.spec.phase == plan::Phase::SS && s.spec.step == 4) {
      found = true;
      EXPECT_NEAR(s.axis[0].at(0.3).p, 0.65, 1e-12);
      EXPECT_NEAR(s.axis[1].at(0.3).p, 0.15, 1e-12);
    }
  EXPECT_TRUE(found);
  // before t nothing changed
  for (double tt = 0; tt < t; tt += 0.05) EXPECT_NEAR(spliced.at(tt).axis[0].x, current.at(tt).axis[0].x, 1e-13);
  // the re-planned segments satisfy the LIPM (closed form vs RK4)
  for (const auto& s : re.segments()) {
    const auto& ax = s.axis[0];
    const auto s0 = ax.at(0);
    const auto ref = test::integrate_lipm(ax.omega(), [&](double x) { return ax.zmp()(x); }, {s0.x, s0.v}, s.spec.duration, 4000);
    EXPECT_NEAR(ax.at(s.spec.duration).x, ref.x, 1e-9);
  }
}

// Step 4 is landed on by the DS that starts at 1.0 + 3 * 0.8 = 3.4 s.
INSTANTIATE_TEST_SUITE_P(Times, Modification, ::testing::Values(0.5, 1.7, 2.62, 3.05, 3.42));

TEST(Modification, CloserChangesGiveLargerZmpExcursions) {
  const auto walk = test::footsteps(test::walk_json(8, "rest"));
  const auto current = plan::plan_analytic(walk);
  const auto changed = react::apply_change(walk, react::parse_step_change("4:x=0.7"));
  auto excursion = [&](double t) {
    const auto re = react::replan_from(changed, walk, current, t, state_at(current, t));
    const auto ideal = plan::plan_analytic(changed);
    double m = 0;
    for (double tt = t; tt < re.t_end(); tt += 0.01) m = std::max(m, std::abs(re.at(tt).axis[0].p - ideal.at(tt).axis[0].p));
    return m;
  };
  EXPECT_LT(excursion(0.5), 1e-3);
  EXPECT_GT(excursion(3.0), 10 * excursion(0.5));
}

TEST(Modification, PastStepsCannotChange) {
  const auto walk = test::footsteps(test::walk_json(8, "rest"));
  const auto current = plan::plan_analytic(walk);
  const auto changed = react::apply_change(walk, react::parse_step_change("2:x=0.3"));
  EXPECT_THROW(react::replan_from(changed, walk, current, 3.0, state_at(current, 3.0)), InputError);
  EXPECT_THROW(react::apply_change(walk, react::parse_step_change("8:x=0.3")), InputError);
  EXPECT_THROW(react::parse_step_change("3:q=1"), InputError);
  EXPECT_THROW(react::parse_step_change("x=1"), InputError);
  EXPECT_THROW(react::replan_from(changed, walk, current, 99.0, state_at(current, 1.0)), InputError);
}

TEST(PushReaction, SmallPushGoesToFeedbackLargeOneMovesSteps) {
  const auto walk = test::footsteps(test::walk_json(10, "rest"));
  const auto current = plan::plan_analytic(walk);
  react::EstimatedPush push;
  push.point = {0, 0, 0.8};
  push.force = {10, 0, 0};
  push.disturbance[0] = {0.005, 0.02};
  react::PushReactionOptions opt;
  opt.mass = 58;
  opt.support = {{{-0.08, 0.12}, {-0.05, 0.05}}};
  const double t = 2.3;  // early in the SS on step 2
  const auto small = react::react_to_push(walk, current, t, push, opt);
  EXPECT_FALSE(small.stepped);
  for (const auto& d : small.deltas) EXPECT_EQ(d.norm(), 0.0);
  push.force = {60, 0, 0};
  push.disturbance[0] = {0.03, 0.25};
  const auto big = react::react_to_push(walk, current, t, push, opt);
  ASSERT_TRUE(big.stepped);
  EXPECT_NEAR(big.selection[0].feedback_share(), 0.12, 1e-15);  // the feedback keeps the bound (E12)
  EXPECT_EQ(big.selection[1].alpha, 0.0);
  EXPECT_GT(big.deltas[3].x(), 0.05);      // the swing foot steps forward
  EXPECT_EQ(big.deltas[3].y(), 0.0);       // y stays with the feedback
  EXPECT_EQ(big.deltas[1].norm(), 0.0);    // past and stance feet do not move
  EXPECT_EQ(big.deltas[2].norm(), 0.0);
  EXPECT_EQ(big.deltas[9], big.deltas[5]);  // steps after the window move with its last step
  // the new trajectory starts from the disturbed state at t
  const auto s = big.trajectory.at(t);
  EXPECT_NEAR(s.axis[0].x, current.at(t).axis[0].x + big.selection[0].alpha * 0.03, 1e-12);
  EXPECT_NEAR(s.axis[0].v, current.at(t).axis[0].v + big.selection[0].alpha * 0.25, 1e-12);
  EXPECT_NEAR(big.trajectory.terminal().axis[0].v, 0.0, 1e-12);
}
