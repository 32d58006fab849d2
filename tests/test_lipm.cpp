// Closed-form LIPM segment (13), transition matrices (ERRATA E5) and height (ERRATA E3).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "gaitkit/lipm/polynomial.h"
#include "gaitkit/lipm/segment.h"
#include "gaitkit/lipm/transition.h"
#include "gaitkit/plan/layout.h"
#include "support/ode.h"

using namespace gaitkit;
using lipm::Poly;

TEST(Polynomial, CubicMeetsBoundaryValues) {
  const Poly p = lipm::zmp_cubic(0.1, -0.3, 0.25, 0.7, 0.8);
  EXPECT_NEAR(p(0), 0.1, 1e-15);
  EXPECT_NEAR(p.d1(0), -0.3, 1e-15);
  EXPECT_NEAR(p(0.8), 0.25, 1e-14);
  EXPECT_NEAR(p.d1(0.8), 0.7, 1e-14);
}

TEST(Polynomial, QuarticBumpKeepsBoundaryValuesAndSlopes) {
  const Poly b = lipm::quartic_bump(1.7);
  EXPECT_EQ(b(0), 0.0);
  EXPECT_EQ(b.d1(0), 0.0);
  EXPECT_NEAR(b(1.7), 0.0, 1e-13);
  EXPECT_NEAR(b.d1(1.7), 0.0, 1e-13);
  EXPECT_GT(b(0.85), 0.5);  // (0.85^2)^2 = 0.52
}

TEST(Polynomial, ParticularSolutionSatisfiesOde) {
  // q'' = w^2 (q - p) for every tau: check at a few points with the exact derivatives.
  Poly p;
  p.c = {0.3, -0.2, 0.7, -0.4, 0.9};
  const double w = 3.3;
  const Poly q = lipm::lipm_particular(p, w);
  for (double tau : {0.0, 0.2, 0.5, 1.1}) EXPECT_NEAR(q.d2(tau), w * w * (q(tau) - p(tau)), 1e-12);
}

class SegmentVsOde : public ::testing::TestWithParam<int> {};

TEST_P(SegmentVsOde, ClosedFormMatchesRk4) {
  std::mt19937 rng(GetParam());
  std::uniform_real_distribution<double> u(-1, 1);
  const double w = 2.5 + 2 * std::abs(u(rng)), T = 0.1 + 1.5 * std::abs(u(rng));
  Poly p = lipm::zmp_cubic(u(rng) * 0.2, u(rng), u(rng) * 0.2, u(rng), T);
  if (GetParam() % 2) p = p + lipm::quartic_bump(T) * (u(rng) * 0.5);
  const double x0 = u(rng) * 0.2, v0 = u(rng);
  const auto seg = lipm::AxisSegment::from_initial_state(p, w, T, x0, v0);
  EXPECT_NEAR(seg.at(0).x, x0, 1e-14);
  EXPECT_NEAR(seg.at(0).v, v0, 1e-13);
  for (double frac : {0.25, 0.5, 1.0}) {
    const auto ref = test::integrate_lipm(w, [&](double t) { return p(t); }, {x0, v0}, frac * T, 4000);
    const auto s = seg.at(frac * T);
    // relative: a random initial state diverges to tens of metres within a segment
    EXPECT_NEAR(s.x, ref.x, 1e-12 * std::max(1.0, std::abs(ref.x))) << "frac " << frac;
    EXPECT_NEAR(s.v, ref.v, 1e-12 * std::max(1.0, std::abs(ref.v))) << "frac " << frac;
    EXPECT_NEAR(s.a, w * w * (s.x - p(frac * T)), 1e-12);
  }
  // V and W of (13) describe the same trajectory: x = V cosh + W sinh + q.
  const double tau = 0.37 * T;
  EXPECT_NEAR(seg.V() * std::cosh(w * tau) + seg.W() * std::sinh(w * tau) + seg.particular()(tau), seg.at(tau).x, 1e-12);
}

INSTANTIATE_TEST_SUITE_P(Random, SegmentVsOde, ::testing::Range(1, 13));

namespace {
Eigen::Vector2d step_with(const lipm::Transition& t, const Eigen::Vector2d& X, const Eigen::Vector2d& p0,
                          const Eigen::Vector2d& p1) {
  return t.A * X + t.B1 * p0 + t.B2 * p1;
}
}  // namespace

// ERRATA E5 test (i): a COG riding a ZMP ramp (x = p, xdot = pdot = v) stays on it.
TEST(TransitionE5, RampStaysOnRampCorrectedOnly) {
  const double w = 3.5018, T = 0.7, v = 0.3, x0 = 0.05;
  const Eigen::Vector2d X(x0, v), p0(x0, v), p1(x0 + v * T, v);
  const Eigen::Vector2d good = step_with(lipm::transition(w, T), X, p0, p1);
  EXPECT_NEAR(good(0), x0 + v * T, 1e-12);
  EXPECT_NEAR(good(1), v, 1e-12);
  const Eigen::Vector2d bad = step_with(lipm::transition_as_printed(w, T), X, p0, p1);
  EXPECT_GT((bad - Eigen::Vector2d(x0 + v * T, v)).norm(), 1e-2);
}

// ERRATA E5 test (ii): A X + B1 p0 + B2 p1 equals (13) evaluated at T, general p, pdot.
TEST(TransitionE5, EqualsClosedFormAtSegmentEnd) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int i = 0; i < 20; ++i) {
    const double w = 2 + 3 * std::abs(u(rng)), T = 0.05 + 1.2 * std::abs(u(rng));
    const Eigen::Vector2d X(u(rng), u(rng)), p0(u(rng), u(rng)), p1(u(rng), u(rng));
    const Poly p = lipm::zmp_cubic(p0(0), p0(1), p1(0), p1(1), T);
    const auto s = lipm::AxisSegment::from_initial_state(p, w, T, X(0), X(1)).at(T);
    const Eigen::Vector2d Y = step_with(lipm::transition(w, T), X, p0, p1);
    const double scale = 1 + std::cosh(w * T);
    EXPECT_NEAR(Y(0), s.x, 1e-12 * scale);
    EXPECT_NEAR(Y(1), s.v, 1e-12 * scale * w);
  }
}

// ERRATA E5: even with zero ZMP velocities (17), the printed B1(2,1), B2(2,1) break a DS
// segment: a 0.1 s DS moving the ZMP by 0.2 m gives a COG velocity of ~196 m/s.
TEST(TransitionE5, PrintedMatricesBreakDoubleSupport) {
  const double w = std::sqrt(9.81 / 0.8), T = 0.1;
  const Eigen::Vector2d X(0, 0), p0(0, 0), p1(0.2, 0);
  const Eigen::Vector2d bad = step_with(lipm::transition_as_printed(w, T), X, p0, p1);
  EXPECT_GT(std::abs(bad(1)), 100.0);
  const Eigen::Vector2d good = step_with(lipm::transition(w, T), X, p0, p1);
  EXPECT_LT(std::abs(good(1)), 1.0);  // 0.12 m/s
}

// ERRATA E3: the averaged height is a sum; the printed difference gives 0 on flat ground.
TEST(HeightE3, AveragedHeightIsASum) {
  plan::SegmentSpec s;
  s.zmp_start.z() = 0.0;
  s.zmp_end.z() = 0.1;
  s.com_z_start = 0.8;
  s.com_z_end = 0.9;
  plan::set_height(s, 9.81);
  EXPECT_DOUBLE_EQ(s.height, 0.8);
  EXPECT_DOUBLE_EQ(s.omega, std::sqrt(9.81 / 0.8));
  // printed: 1/2 ((0.9 - 0.1) - (0.8 - 0)) = 0 -> omega infinite
  const double printed = 0.5 * ((s.com_z_end - s.zmp_end.z()) - (s.com_z_start - s.zmp_start.z()));
  EXPECT_EQ(printed, 0.0);
}
