// Feedback (6)-(10) with ERRATA E1/E2, estimator (24)-(25) with E10, ZMP disturbance
// (26)-(27) with E11 and the selector (28) with E12.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "gaitkit/control/disturbance.h"
#include "gaitkit/control/estimator.h"
#include "gaitkit/control/feedback.h"
#include "gaitkit/io/error.h"

using namespace gaitkit::control;

TEST(FeedbackE1, ClosedLoopEigenvaluesAreTheRequestedPoles) {
  const double w = 3.5018;
  for (auto poles : {std::array<double, 3>{-1, -w, -10}, std::array<double, 3>{-0.5, -w, -20},
                     std::array<double, 3>{-2, -3, -4}}) {
    const auto k = gains_for_poles(poles[0], poles[1], poles[2], w);
    const auto got = poles_for_gains(k, w);
    std::array<double, 3> sorted = poles;
    std::sort(sorted.begin(), sorted.end());
    for (int i = 0; i < 3; ++i) {
      EXPECT_NEAR(got[i].real(), sorted[i], 1e-9 * std::abs(sorted[i]));
      EXPECT_NEAR(got[i].imag(), 0.0, 1e-6);
    }
  }
}

TEST(FeedbackE1, LiteralSevenIsUnstable) {
  const double w = 3.5018;
  const auto k = gains_for_poles(-1, -w, -10, w);
  FeedbackGains neg{-k.k1, -k.k2, -k.k3};  // u = -(k1 x + k2 xdot + k3 p) as printed
  double max_re = -1e9;
  for (auto p : poles_for_gains(neg, w)) max_re = std::max(max_re, p.real());
  EXPECT_NEAR(max_re, 18.54, 0.01);
}

TEST(FeedbackE1, ComplexPairGivesRealGains) {
  const double w = 3.2;
  const Poles p{std::complex<double>(-3, 1.5), std::complex<double>(-3, -1.5), std::complex<double>(-w, 0)};
  const auto k = gains_for_poles(p, w);
  const auto got = poles_for_gains(k, w);
  EXPECT_NEAR(got[0].real(), -w, 1e-9);
  EXPECT_NEAR(got[1].real(), -3, 1e-9);
  EXPECT_NEAR(std::abs(got[1].imag()), 1.5, 1e-9);
  // bad poles are bad input (exit 2 from a tool), not an internal error
  EXPECT_THROW(gains_for_poles(Poles{std::complex<double>(-3, 1), -1.0, -2.0}, w), gaitkit::InputError);
  EXPECT_THROW(gains_for_poles(0.5, -1, -2, w), gaitkit::InputError);
}

// ERRATA E2: poles {-1e-8, -w, -1e8} make the ZMP the constant x0 + v0/w (10).
TEST(FeedbackE2, LimitPolesHoldTheZmpAtTheCapturePoint) {
  const double w = 3.5, x0 = 0.03, v0 = 0.2;
  const auto k = gains_for_poles(-1e-8, -w, -1e8, w);
  const Eigen::Matrix3d A = closed_loop_matrix(k, w);
  // the fast pole sets p to the slow manifold at once: start on it, p0 = x0 + v0/w
  Eigen::EigenSolver<Eigen::Matrix3d> es(A);
  Eigen::Vector3d z0(x0, v0, 0.0);
  // exact solution via the eigen-decomposition (exp(A t) with |A| ~ 1e8 is stiff)
  const Eigen::Matrix3cd V = es.eigenvectors();
  const Eigen::Vector3cd c = V.partialPivLu().solve(z0.cast<std::complex<double>>());
  for (double t : {0.01, 0.1, 0.5, 1.0}) {
    Eigen::Vector3cd zt = Eigen::Vector3cd::Zero();
    for (int i = 0; i < 3; ++i) zt += c(i) * std::exp(es.eigenvalues()(i) * t) * V.col(i);
    EXPECT_NEAR(zt(2).real(), limit_zmp(x0, v0, w), 1e-6) << "t " << t;
  }
}

TEST(FeedbackE2, DiscreteTransitionDecaysWithRequestedPoles) {
  const double w = 3.5, dt = 0.001;
  const auto k = gains_for_poles(-0.5, -w, -20, w);
  const Eigen::Matrix3d Phi = closed_loop_transition(k, w, dt);
  Eigen::EigenSolver<Eigen::Matrix3d> es(Phi);
  std::vector<double> mags;
  for (int i = 0; i < 3; ++i) mags.push_back(std::log(std::abs(es.eigenvalues()(i))) / dt);
  std::sort(mags.begin(), mags.end());
  EXPECT_NEAR(mags[0], -20, 1e-6);
  EXPECT_NEAR(mags[1], -w, 1e-6);
  EXPECT_NEAR(mags[2], -0.5, 1e-6);
}

// ERRATA E10: standing still F_R + F_L = M g gives F_ext = 0 with g = +9.81 e_z.
TEST(EstimatorE10, StandingStillGivesZeroForce) {
  const double M = 58, g = 9.81;
  const Eigen::Vector3d fr(0, 0, 0.4 * M * g), fl(0, 0, 0.6 * M * g);
  EXPECT_LE(external_force(M, Eigen::Vector3d::Zero(), g, fr, fl).norm(), 1e-12);
  // the printed sign (x_dd + g with g = -9.81 e_z) reports twice the weight
  EXPECT_NEAR(external_force(M, Eigen::Vector3d::Zero(), -g, fr, fl).z(), -2 * M * g, 1e-9);
  // a 40 N push accelerating the robot is recovered
  const Eigen::Vector3d acc(40.0 / M, 0, 0);
  EXPECT_NEAR(external_force(M, acc, g, fr, fl).x(), 40.0, 1e-12);
}

TEST(EstimatorE10, LowPassIsTheExactDiscreteFirstOrderFilter) {
  const double cutoff = 12.0, dt = 0.001;
  LowPass lp(cutoff, dt);
  const Eigen::Vector3d u(1, -2, 0.5);
  for (int k = 1; k <= 500; ++k) {
    lp.update(u);
    const double expected = 1 - std::exp(-cutoff * k * dt);  // step response of g/(s+g)
    EXPECT_NEAR(lp.value().x(), expected, 1e-12);
    EXPECT_NEAR(lp.value().y(), -2 * expected, 1e-12);
  }
}

// ERRATA E11: 40 N at 0.8 m on 58 kg is p_dis_x = -0.0562 m; the printed F_z,ext
// denominator divides by the ~0 vertical component of the push.
TEST(DisturbanceE11, HorizontalPushShiftsTheZmp) {
  const Eigen::Vector3d base(0, 0, 0.8), zmp(0, 0, 0), F(40, 0, 0);
  const auto p = zmp_disturbance(base, zmp, F, 58, 9.81);
  EXPECT_NEAR(p.x(), -0.8 * 40 / (58 * 9.81), 1e-15);
  EXPECT_NEAR(p.x(), -0.0562, 1e-4);
  EXPECT_NEAR(p.y(), 0.0, 1e-15);
  const auto py = zmp_disturbance(base, zmp, Eigen::Vector3d(0, 30, 0), 58, 9.81);
  EXPECT_NEAR(py.y(), -0.8 * 30 / (58 * 9.81), 1e-15);
  const auto printed = zmp_disturbance_as_printed(base, zmp, Eigen::Vector3d(40, 0, 1.0));
  EXPECT_GT(std::abs(printed.x()), 10.0);  // metres of ZMP shift for 1 N of vertical force
}

// ERRATA E12: alpha at the lower bound is (e - X_lower)/e, and the feedback share
// (1 - alpha) e lies exactly at the bound for all four bounds.
TEST(SelectorE12, AlphaPutsTheFeedbackShareAtTheBound) {
  const double w = 3.5, lo = -0.05, hi = 0.1;
  for (double e_target : {0.3, 0.12, -0.2, -0.06}) {
    // x_dis - p_dis + xdot/w = e_target
    const auto s = select(e_target / 2, w * e_target / 2, 0.0, w, lo, hi);
    EXPECT_NEAR(s.e, e_target, 1e-15);
    EXPECT_NEAR(s.feedback_share(), e_target > 0 ? hi : lo, 1e-15);
    EXPECT_GT(s.alpha, 0);
    EXPECT_LT(s.alpha, 1);
  }
  const auto below = select(-0.2, 0, 0, w, lo, hi);
  EXPECT_NEAR(below.alpha, (-0.2 - lo) / -0.2, 1e-15);
  EXPECT_GT(std::abs(below.alpha - (-0.2 + lo) / -0.2), 0.1);  // the printed (e + X_lower)/e
  const auto inside = select(0.01, 0.02, 0.005, w, lo, hi);
  EXPECT_EQ(inside.alpha, 0);
  EXPECT_EQ(inside.side, 0);
}

TEST(FeedbackSampled, PlacesTheDiscreteEigenvaluesExactlyAndTendsToNine) {
  const double w = 3.48;
  const Poles p{-0.5, -w, -20.0};
  for (double dt : {0.001, 0.005}) {
    const auto k = sampled_gains_for_poles(p, w, dt);
    const auto got = poles_for_sampled_gains(k, w, dt);
    EXPECT_NEAR(got[0].real(), -20, 1e-8);
    EXPECT_NEAR(got[1].real(), -w, 1e-8);
    EXPECT_NEAR(got[2].real(), -0.5, 1e-8);
  }
  const auto kc = gains_for_poles(p, w), kd = sampled_gains_for_poles(p, w, 1e-6);
  EXPECT_NEAR(kd.k1, kc.k1, 1e-4 * std::abs(kc.k1));
  EXPECT_NEAR(kd.k2, kc.k2, 1e-4 * std::abs(kc.k2));
  EXPECT_NEAR(kd.k3, kc.k3, 1e-4 * std::abs(kc.k3));
}
