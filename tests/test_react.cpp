// Reactive foot placement: chain (14), QP (19)-(21) with ERRATA E6-E9, bounded QP.
#include <gtest/gtest.h>
#include <quadmath.h>

#include <Eigen/LU>
#include <Eigen/SVD>
#include <cmath>
#include <optional>
#include <random>

#include "gaitkit/io/error.h"
#include "gaitkit/lipm/chain.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/react/placement.h"
#include "gaitkit/react/push_reaction.h"
#include "gaitkit/react/qp.h"
#include "support/plans.h"
#include "support/test_support.h"

using namespace gaitkit;

namespace {

io::Json single_walk(int n, double vx = 0.35, double vy = 0.05) {
  io::Json j = test::walk_json(n, "single");
  j["start"]["com"] = {{"x", {0.0, vx}}, {"y", {0.02, vy}}};
  return j;
}

std::vector<lipm::SegmentTiming> timings(const std::vector<plan::SegmentSpec>& segs) {
  std::vector<lipm::SegmentTiming> t;
  for (const auto& s : segs) t.push_back({s.omega, s.duration});
  return t;
}

// Dense KKT solve of the same (unscaled) equality QP, independent of (21).
Eigen::VectorXd dense_kkt(const react::QpProblem& p) {
  const int n = int(p.x_ref.size()), k = int(p.N.size());
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(n + k, n + k);
  K.topLeftCorner(n, n) = p.q.asDiagonal();
  K.topRightCorner(n, k) = p.M.transpose();
  K.bottomLeftCorner(k, n) = p.M;
  Eigen::VectorXd rhs(n + k);
  rhs << p.q.cwiseProduct(p.x_ref), p.N;
  return Eigen::FullPivLU<Eigen::MatrixXd>(K).solve(rhs).head(n);
}

}  // namespace

TEST(Chain, MatchesPropagationOfTheClosedForm) {
  const auto f = test::footsteps(test::random_plan_json(5, "single", true));
  const auto segs = plan::layout(f);
  const auto ch = lipm::chain(timings(segs));
  const auto x0 = plan::initial_com(f, segs);
  const auto p = plan::propagate(segs, 0, x0, f.gravity, f.phase);
  for (int a = 0; a < 2; ++a) {
    Eigen::VectorXd P = Eigen::VectorXd::Zero(2 * (segs.size() + 1));
    for (std::size_t b = 0; b < segs.size(); ++b) P(2 * b) = segs[b].zmp_start(a);
    P(2 * segs.size()) = segs.back().zmp_end(a);
    const Eigen::Vector2d XT = ch.A_hat * x0[a] + ch.B_hat * P;
    const auto term = p.terminal().axis[a];
    EXPECT_NEAR(XT(0), term.x, 1e-9 * std::max(1.0, std::abs(term.x)));
    EXPECT_NEAR(XT(1), term.v, 1e-9 * std::max(1.0, std::abs(term.v)));
  }
}

class PlacementCase : public ::testing::TestWithParam<std::tuple<const char*, react::Terminal>> {};

TEST_P(PlacementCase, KktDenseSolveAndForwardSimulation) {
  // Windows of 3.1 s (single: SS + 3 steps) and 2.5 s (double). The terminal state is
  // e^{sum omega T} (~5e4 here) times more sensitive to the first free foot than to the
  // last, so a forward simulation checks 1e-9 m only where double precision allows it.
  const auto [phase, terminal] = GetParam();
  io::Json j = single_walk(std::string(phase) == "single" ? 4 : 5);
  j["start"]["phase"] = phase;
  j["zmp_offset"] = {{"ini", {0.01, 0.005, 0.0}}, {"end", {0.03, -0.004, 0.0}}};
  const auto f = test::footsteps(j);
  react::PlacementOptions opt;
  opt.terminal = terminal;
  opt.weights = std::string(phase) == "single" ? std::vector<double>{1, 2, 5} : std::vector<double>{1, 3, 2};
  const auto pl = react::place_footsteps(f, opt);
  for (int a = 0; a < 2; ++a) {
    ASSERT_TRUE(pl.axis[a]);
    const auto& ap = *pl.axis[a];
    EXPECT_LE(react::kkt_violation(ap.problem, ap.solution), 1e-9);
    const Eigen::VectorXd xd = dense_kkt(ap.problem);
    EXPECT_LE((xd - ap.solution.x).cwiseAbs().maxCoeff(), 1e-9);
    EXPECT_LE(ap.terminal_residual.cwiseAbs().maxCoeff(), 1e-9);
  }
  // Forward simulation of the new plan (closed form, independent of the chain).
  const auto p = plan::plan_analytic(pl.result);
  const auto& last = pl.result.steps.back();
  const Eigen::Vector3d target =
      last.position + (terminal == react::Terminal::Zmp ? Eigen::Vector3d(plan::yaw_rotation(last.yaw) * f.zmp_end) : Eigen::Vector3d::Zero());
  for (int a = 0; a < 2; ++a) {
    EXPECT_NEAR(p.terminal().axis[a].x, target(a), 1e-9);
    EXPECT_NEAR(p.terminal().axis[a].v, 0.0, 1e-9);
  }
}

INSTANTIATE_TEST_SUITE_P(All, PlacementCase,
                         ::testing::Combine(::testing::Values("single", "double"),
                                            ::testing::Values(react::Terminal::Foot, react::Terminal::Zmp)),
                         [](const auto& info) {
                           return std::string(std::get<0>(info.param)) + "_" + react::to_string(std::get<1>(info.param));
                         });

// ERRATA E7: the terminal condition must be folded into the constraint; freezing
// x(T_{m+1}) at the reference last foot misses it by about a centimetre.
TEST(PlacementE7, FrozenTerminalMissesTheCondition) {
  const auto f = test::footsteps(single_walk(5));
  const auto segs = plan::layout(f);
  const auto ch = lipm::chain(timings(segs));
  const auto x0 = plan::initial_com(f, segs);
  const auto free = react::free_steps(f);
  const int n = int(free.size());
  // printed form: M = Bhat K, N with x(T) = reference last foot (a constant)
  Eigen::MatrixXd K = Eigen::MatrixXd::Zero(2 * (segs.size() + 1), n);
  Eigen::VectorXd P0 = Eigen::VectorXd::Zero(2 * (segs.size() + 1));
  for (std::size_t b = 0; b <= segs.size(); ++b) {
    const int owner = b < segs.size() ? segs[b].step : segs.back().step;  // SS/DS owner (no offsets here)
    const double value = b < segs.size() ? segs[b].zmp_start(0) : segs.back().zmp_end(0);
    if (owner >= 1 && b >= 2) K(2 * b, owner - 1) = 1.0; else P0(2 * b) = value;
  }
  react::QpProblem pr;
  pr.M = ch.B_hat * K;
  pr.N = Eigen::Vector2d(f.steps.back().position.x(), 0) - ch.A_hat * x0[0] - ch.B_hat * P0;
  pr.q = Eigen::VectorXd::Ones(n);
  pr.x_ref.resize(n);
  for (int i = 0; i < n; ++i) pr.x_ref(i) = f.steps[free[i]].position.x();
  const auto frozen = react::solve_equality_qp(pr);
  const double miss = std::abs(frozen.x(n - 1) - f.steps.back().position.x());
  EXPECT_GT(miss, 1e-3) << "the COG ends over the reference foot, not the moved one";
  react::PlacementOptions opt;
  opt.axes = {true, false};
  const auto good = react::place_footsteps(f, opt);
  EXPECT_LE(good.axis[0]->terminal_residual.cwiseAbs().maxCoeff(), 1e-9);
}

TEST(PlacementE7, FewerThanTwoFreeStepsIsAnError) {
  const auto f = test::footsteps(single_walk(2));  // one free step
  EXPECT_THROW(react::place_footsteps(f, {}), NumericalError);
  try {
    react::place_footsteps(f, {});
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("at least two free steps"), std::string::npos);
  }
}

// ERRATA E8: (21) needs Q^-1; the printed Q M^T violates M x = N unless Q = I.
TEST(PlacementE8, PrintedQInsteadOfQInverseViolatesTheConstraint) {
  const auto f = test::footsteps(single_walk(5));
  react::PlacementOptions opt;
  opt.weights = {1, 2, 5, 10};
  const auto pl = react::place_footsteps(f, opt);
  const auto& pr = pl.axis[0]->problem;
  const Eigen::VectorXd qinv = pr.q.cwiseInverse();
  const Eigen::Matrix2d S = pr.M * qinv.asDiagonal() * pr.M.transpose();
  const Eigen::VectorXd printed = pr.x_ref - pr.q.asDiagonal() * pr.M.transpose() * S.inverse() * (pr.M * pr.x_ref - pr.N);
  const Eigen::Vector2d viol_printed = (pl.axis[0]->scaling.inverse() * (pr.M * printed - pr.N));
  EXPECT_GT(viol_printed.cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LE(pl.axis[0]->terminal_residual.cwiseAbs().maxCoeff(), 1e-9);
}

namespace {

using quad = __float128;

// An independent quad-precision (~33 digits) evaluation of (14), (19) and (21) for the
// x axis, from the same inputs: omega, durations, ZMP points, start state, weights.
std::vector<double> quad_reference(const plan::Footsteps& f, const std::vector<double>& w) {
  const auto segs = plan::layout(f);
  const int m = int(segs.size());
  const auto free = react::free_steps(f);
  const int n = int(free.size());
  // 2x(2(m+1)) Bhat and Ahat by the same recursion, in quad
  std::vector<quad> B(2 * 2 * (m + 1), 0);
  auto Bq = [&](int r, int c) -> quad& { return B[r * 2 * (m + 1) + c]; };
  quad S[2][2] = {{1, 0}, {0, 1}};
  for (int j = m - 1; j >= 0; --j) {
    const quad wq = segs[j].omega, T = segs[j].duration, wT = wq * T, wT2 = wT * wT, wT3 = wT2 * wT;
    const quad c = coshq(wT), s = sinhq(wT);
    const quad A[2][2] = {{c, s / wq}, {wq * s, c}};
    const quad B1[2][2] = {{((6 - wT2) * c + 6) / wT2 - 12 * s / wT3, 2 * (2 * c + 1) / (wq * wT) - (6 + wT2) * s / (wq * wT2)},
                           {wq * (6 - wT2) * s / wT2 - 12 * wq * (c - 1) / wT3, 4 * s / wT - ((6 + wT2) * c - 6) / wT2}};
    const quad B2[2][2] = {{(wT2 - 6 * c - 6) / wT2 + 12 * s / wT3, (2 * c + 4) / (wq * wT) - 6 * s / (wq * wT2)},
                           {-6 * wq * s / wT2 + 12 * wq * (c - 1) / wT3, 1 + 2 * s / wT - 6 * (c - 1) / wT2}};
    for (int r = 0; r < 2; ++r)
      for (int k = 0; k < 2; ++k) {
        Bq(r, 2 * (j + 1) + k) += S[r][0] * B2[0][k] + S[r][1] * B2[1][k];
        Bq(r, 2 * j + k) += S[r][0] * B1[0][k] + S[r][1] * B1[1][k];
      }
    quad S2[2][2];
    for (int r = 0; r < 2; ++r)
      for (int k = 0; k < 2; ++k) S2[r][k] = S[r][0] * A[0][k] + S[r][1] * A[1][k];
    for (int r = 0; r < 2; ++r)
      for (int k = 0; k < 2; ++k) S[r][k] = S2[r][k];
  }
  const auto X1 = plan::initial_com(f, segs);
  // boundary b of a single start: 0,1 fixed (foot 0); 2i+2, 2i+3 owned by free foot i
  std::vector<std::vector<quad>> Mq(2, std::vector<quad>(n, 0));
  quad Nq[2] = {0, 0};
  for (int r = 0; r < 2; ++r) Nq[r] = -(S[r][0] * quad(X1[0](0)) + S[r][1] * quad(X1[0](1)));
  for (int b = 0; b <= m; ++b) {
    const double value = b < m ? segs[b].zmp_start(0) : segs.back().zmp_end(0);
    const int owner = b < 2 ? -1 : (b - 2) / 2;
    for (int r = 0; r < 2; ++r) {
      if (owner >= 0) {
        Mq[r][owner] += Bq(r, 2 * b);
        Nq[r] -= Bq(r, 2 * b) * (quad(value) - quad(f.steps[free[owner]].position.x()));
      } else {
        Nq[r] -= Bq(r, 2 * b) * quad(value);
      }
    }
  }
  Mq[0][n - 1] -= 1;  // E7
  // (21) with Q^-1: S = M Q^-1 M^T (2x2), lambda = S^-1 (M x_ref - N)
  quad Sm[2][2] = {{0, 0}, {0, 0}}, rhs[2] = {0, 0};
  for (int r = 0; r < 2; ++r) {
    for (int k = 0; k < 2; ++k)
      for (int i = 0; i < n; ++i) Sm[r][k] += Mq[r][i] * Mq[k][i] / quad(w[i]);
    for (int i = 0; i < n; ++i) rhs[r] += Mq[r][i] * quad(f.steps[free[i]].position.x());
    rhs[r] -= Nq[r];
  }
  const quad det = Sm[0][0] * Sm[1][1] - Sm[0][1] * Sm[1][0];
  const quad l0 = (Sm[1][1] * rhs[0] - Sm[0][1] * rhs[1]) / det, l1 = (Sm[0][0] * rhs[1] - Sm[1][0] * rhs[0]) / det;
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i)
    x[i] = double(quad(f.steps[free[i]].position.x()) - (Mq[0][i] * l0 + Mq[1][i] * l1) / quad(w[i]));
  return x;
}

}  // namespace

// ERRATA E9: in double precision (21) must be evaluated in a well-conditioned way; the
// answer agrees with a quad-precision reference to <= 1e-9 m on 3-4 s windows.
TEST(PlacementE9, AgreesWithQuadPrecisionReference) {
  for (int n : {5, 6}) {  // windows of 0.7 + 4 * 0.8 = 3.9 s and 4.7 s
    const auto f = test::footsteps(single_walk(n, 0.4, 0.0));
    std::vector<double> w(n - 1);
    for (int i = 0; i < n - 1; ++i) w[i] = 1.0 + i;
    react::PlacementOptions opt;
    opt.weights = w;
    opt.axes = {true, false};
    const auto pl = react::place_footsteps(f, opt);
    const auto ref = quad_reference(f, w);
    for (int i = 0; i < n - 1; ++i) EXPECT_NEAR(pl.axis[0]->solution.x(i), ref[i], 1e-9) << "n " << n << " i " << i;
  }
}

// ERRATA E9 with a COG height that changes along the window (omega differs between the
// last segments): the printed L = [[e^-S, e^-S/w], [1, -1/w]] with the last omega leaves
// the growing mode in its second row; the split along the singular directions of Ahat
// keeps cond(L M) ~ 1 and the answer at the quad-precision one.
TEST(PlacementE9, VaryingComHeightAgreesWithQuadPrecisionReference) {
  for (int n : {5, 6}) {
    io::Json j = single_walk(n, 0.3, 0.05);
    const int boundaries = 1 + 2 * (n - 1) + 1;
    std::vector<double> z(std::size_t(boundaries), 0.8);
    z.back() = 0.82;  // the last segment a little higher: omega changes at its start
    j.erase("com_height");
    j["com_z"] = z;
    const auto f = test::footsteps(j);
    const std::vector<double> w(std::size_t(n - 1), 1.0);
    react::PlacementOptions opt;
    opt.axes = {true, false};
    const auto pl = react::place_footsteps(f, opt);
    const auto& ax = *pl.axis[0];
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(ax.problem.M);
    EXPECT_LT(svd.singularValues()(0) / svd.singularValues()(1), 10.0) << "cond(L M), n " << n;
    // the printed L (last omega) on the same unscaled rows
    const auto segs = plan::layout(f);
    double S = 0;
    for (const auto& sg : segs) S += sg.omega * sg.duration;
    const double wl = segs.back().omega;
    Eigen::Matrix2d printed;
    printed << std::exp(-S), std::exp(-S) / wl, 1.0, -1.0 / wl;
    const Eigen::MatrixXd M_printed = printed * ax.scaling.inverse() * ax.problem.M;
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd_p(M_printed);
    EXPECT_GT(svd_p.singularValues()(0) / svd_p.singularValues()(1), 100.0) << "printed L, n " << n;
    const auto ref = quad_reference(f, w);
    for (int i = 0; i < n - 1; ++i) EXPECT_NEAR(ax.solution.x(i), ref[std::size_t(i)], 1e-9) << "n " << n << " i " << i;
    EXPECT_LE(ax.terminal_residual.cwiseAbs().maxCoeff(), 1e-9);
  }
}

TEST(BoundedQp, EqualsUnboundedWhenNoBoundIsActive) {
  const auto f = test::footsteps(single_walk(5));
  react::PlacementOptions opt;
  const auto free_sol = react::place_footsteps(f, opt);
  opt.max_deviation = 10.0;
  const auto bounded = react::place_footsteps(f, opt);
  for (int a = 0; a < 2; ++a) {
    EXPECT_TRUE(bounded.axis[a]->bounded);
    EXPECT_LE((bounded.axis[a]->solution.x - free_sol.axis[a]->solution.x).cwiseAbs().maxCoeff(), 1e-12);
    for (auto act : bounded.axis[a]->solution.active) EXPECT_EQ(act, react::Active::None);
  }
}

TEST(BoundedQp, ActiveBoundsSatisfyKktWithMultiplierSigns) {
  for (int which : {1, 2, 3}) {  // bound one free step to half its free motion, per document
    io::Json j = single_walk(5, 0.6, 0.0);
    auto f = test::footsteps(j);
    react::PlacementOptions opt;
    opt.axes = {true, false};
    const auto free_sol = react::place_footsteps(f, opt);
    const double ref = f.steps[which].position.x();
    const double delta = free_sol.axis[0]->solution.x(which - 1) - ref;
    const double lo = delta > 0 ? ref - 1.0 : ref + 0.5 * delta, hi = delta > 0 ? ref + 0.5 * delta : ref + 1.0;
    j["steps"][which]["bounds"] = {{"x", {lo, hi}}};
    f = test::footsteps(j);
    const auto b = react::place_footsteps(f, opt);
    const auto& ap = *b.axis[0];
    ASSERT_TRUE(ap.bounded);
    EXPECT_NE(ap.solution.active[which - 1], react::Active::None) << "step " << which;
    EXPECT_GT(ap.solution.mu(which - 1), 0.0);
    for (std::size_t i = 0; i < ap.solution.active.size(); ++i) {
      EXPECT_GE(ap.solution.mu(i), 0.0);
      if (ap.solution.active[i] == react::Active::None) EXPECT_EQ(ap.solution.mu(i), 0.0);
    }
    EXPECT_LE(std::abs(ap.solution.x(which - 1) - (ref + 0.5 * delta)), 1e-12);
    EXPECT_LE(react::kkt_violation(ap.problem, ap.solution), 1e-9);
    EXPECT_LE(ap.terminal_residual.cwiseAbs().maxCoeff(), 1e-9);
    // the bounded optimum costs more than the free one
    auto cost = [&](const Eigen::VectorXd& x) { return (x - ap.problem.x_ref).squaredNorm(); };
    EXPECT_GT(cost(ap.solution.x), cost(free_sol.axis[0]->solution.x));
  }
}

TEST(BoundedQp, InfeasibleBoundsAreReported) {
  const auto f = test::footsteps(single_walk(5, 1.5, 0.0));
  react::PlacementOptions opt;
  opt.axes = {true, false};
  opt.max_deviation = 1e-4;
  try {
    react::place_footsteps(f, opt);
    FAIL() << "expected infeasible bounds";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("infeasible bounds"), std::string::npos) << e.what();
  }
}

TEST(BoundedQp, RandomProblemsMatchBruteForceActiveSets) {
  // Small random problems: the solution equals the best feasible KKT point over every
  // active-set combination (enumeration, 3^n for n = 4).
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1, 1);
  for (int trial = 0; trial < 30; ++trial) {
    const int n = 4;
    react::QpProblem p;
    p.M = Eigen::MatrixXd(2, n);
    for (int i = 0; i < 2 * n; ++i) p.M.data()[i] = u(rng);
    p.N = Eigen::Vector2d(u(rng), u(rng));
    p.x_ref = Eigen::VectorXd::Zero(n);
    p.q = Eigen::VectorXd(n);
    for (int i = 0; i < n; ++i) p.q(i) = 0.5 + std::abs(u(rng));
    p.lo = Eigen::VectorXd::Constant(n, -0.6);
    p.hi = Eigen::VectorXd::Constant(n, 0.6);
    double best = INFINITY;
    Eigen::VectorXd best_x;
    for (int code = 0; code < 81; ++code) {
      int c = code;
      std::vector<int> st(n);
      for (int i = 0; i < n; ++i) st[i] = c % 3, c /= 3;  // 0 free, 1 lower, 2 upper
      std::vector<int> fr;
      Eigen::VectorXd x = Eigen::VectorXd::Zero(n);
      for (int i = 0; i < n; ++i) {
        if (st[i] == 0) fr.push_back(i);
        else x(i) = st[i] == 1 ? -0.6 : 0.6;
      }
      if (fr.size() < 2) {
        if ((p.M * x - p.N).norm() > 1e-12) continue;
      } else {
        react::QpProblem sub;
        sub.M = Eigen::MatrixXd(2, fr.size());
        sub.q = Eigen::VectorXd(fr.size());
        sub.x_ref = Eigen::VectorXd::Zero(fr.size());
        for (std::size_t k = 0; k < fr.size(); ++k) sub.M.col(k) = p.M.col(fr[k]), sub.q(k) = p.q(fr[k]);
        sub.N = p.N - p.M * x;
        const auto s = react::solve_equality_qp(sub);
        for (std::size_t k = 0; k < fr.size(); ++k) x(fr[k]) = s.x(k);
      }
      if ((x.array() < -0.6 - 1e-12).any() || (x.array() > 0.6 + 1e-12).any()) continue;
      const double cost = x.dot(p.q.cwiseProduct(x));
      if (cost < best) best = cost, best_x = x;
    }
    if (!std::isfinite(best)) {
      EXPECT_THROW(react::solve_bounded_qp(p), NumericalError) << "trial " << trial;
      continue;
    }
    const auto s = react::solve_bounded_qp(p);
    EXPECT_LE((s.x - best_x).cwiseAbs().maxCoeff(), 1e-9) << "trial " << trial;
    EXPECT_LE(react::kkt_violation(p, s), 1e-9) << "trial " << trial;
  }
}

// --- The general QP (dual active set) and the kinematic step limits (step_limits.h)

namespace {

react::QpProblem random_row_problem(std::mt19937& rng, int n, int me, int mg) {
  std::uniform_real_distribution<double> u(-1, 1);
  react::QpProblem p;
  p.M = Eigen::MatrixXd(me, n);
  for (int i = 0; i < me * n; ++i) p.M.data()[i] = u(rng);
  p.N = Eigen::VectorXd(me);
  for (int i = 0; i < me; ++i) p.N(i) = u(rng);
  p.x_ref = Eigen::VectorXd(n);
  p.q = Eigen::VectorXd(n);
  for (int i = 0; i < n; ++i) p.x_ref(i) = u(rng), p.q(i) = 0.5 + std::abs(u(rng));
  p.lo = Eigen::VectorXd::Constant(n, -1.5);
  p.hi = Eigen::VectorXd::Constant(n, 1.5);
  p.G = Eigen::MatrixXd(mg, n);
  p.g_lo = Eigen::VectorXd(mg);
  p.g_hi = Eigen::VectorXd(mg);
  for (int j = 0; j < mg; ++j) {
    for (int i = 0; i < n; ++i) p.G(j, i) = u(rng);
    p.g_lo(j) = j % 3 == 0 ? -INFINITY : -0.3 * std::abs(u(rng));
    p.g_hi(j) = j % 3 == 1 ? INFINITY : 0.3 * std::abs(u(rng));
  }
  return p;
}

bool meets(const react::QpProblem& p, const Eigen::VectorXd& x, double tol) {
  if ((p.M * x - p.N).cwiseAbs().maxCoeff() > tol) return false;
  if ((x - p.hi).maxCoeff() > tol || (p.lo - x).maxCoeff() > tol) return false;
  const Eigen::VectorXd g = p.G * x;
  return (g - p.g_hi).maxCoeff() <= tol && (p.g_lo - g).maxCoeff() <= tol;
}

double qp_cost(const react::QpProblem& p, const Eigen::VectorXd& x) {
  return 0.5 * (x - p.x_ref).dot(p.q.cwiseProduct(x - p.x_ref));
}

}  // namespace

TEST(GeneralQp, EqualsTheBoundedSolverWithoutRows) {
  std::mt19937 rng(11);
  int compared = 0;
  for (int trial = 0; trial < 40; ++trial) {
    react::QpProblem p = random_row_problem(rng, 5, 2, 0);
    p.lo.setConstant(-0.5);
    p.hi.setConstant(0.5);
    std::optional<react::QpSolution> b;
    try {
      b = react::solve_bounded_qp(p);
    } catch (const NumericalError&) {
      EXPECT_THROW(react::solve_qp(p), NumericalError) << "trial " << trial;
      continue;
    }
    const react::QpSolution g = react::solve_qp(p);
    EXPECT_LE((g.x - b->x).cwiseAbs().maxCoeff(), 1e-10) << "trial " << trial;
    EXPECT_LE((g.lambda - b->lambda).cwiseAbs().maxCoeff(), 1e-8) << "trial " << trial;
    EXPECT_LE(react::kkt_violation(p, g), 1e-10) << "trial " << trial;
    ++compared;
  }
  EXPECT_GT(compared, 10);
}

TEST(GeneralQp, KktWithActiveRowsAndBruteForceOverTheNullSpace) {
  // n = 4 variables, 2 equality rows: x = x0 + Z t over a 2-D null space. The QP's optimum
  // satisfies KKT (active rows with multipliers of the right sign) and no feasible point of
  // a fine grid over t costs less.
  std::mt19937 rng(5);
  int with_active_rows = 0, infeasible = 0;
  for (int trial = 0; trial < 25; ++trial) {
    const react::QpProblem p = random_row_problem(rng, 4, 2, 5);
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(p.M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    const Eigen::MatrixXd Z = svd.matrixV().rightCols(2);
    const Eigen::VectorXd x0 = svd.solve(p.N);
    double best = INFINITY;
    constexpr int kGrid = 400;
    for (int i = 0; i <= kGrid; ++i)
      for (int j = 0; j <= kGrid; ++j) {
        const Eigen::VectorXd x = x0 + Z * Eigen::Vector2d(-4.0 + 8.0 * i / kGrid, -4.0 + 8.0 * j / kGrid);
        if (meets(p, x, 1e-12)) best = std::min(best, qp_cost(p, x));
      }
    std::optional<react::QpSolution> s;
    try {
      s = react::solve_qp(p);
    } catch (const NumericalError& e) {
      EXPECT_NE(std::string(e.what()).find("infeasible step constraints"), std::string::npos) << e.what();
      EXPECT_FALSE(std::isfinite(best)) << "trial " << trial << ": the grid found a feasible point";
      ++infeasible;
      continue;
    }
    EXPECT_TRUE(meets(p, s->x, 1e-10)) << "trial " << trial;
    EXPECT_LE(react::kkt_violation(p, *s), 1e-9) << "trial " << trial;
    EXPECT_LE(qp_cost(p, s->x), best + 1e-12) << "trial " << trial;
    if (std::isfinite(best)) EXPECT_LE(best - qp_cost(p, s->x), 0.05 * (1 + best)) << "trial " << trial << " (grid resolution)";
    for (auto a : s->row_active) with_active_rows += a != react::Active::None;
  }
  EXPECT_GT(with_active_rows, 10);
  EXPECT_LT(infeasible, 20);
}

namespace {

// A single-start walk on the default sole whose free steps the QP pulls inwards: the COG
// starts moving right (vy < 0) while the stance foot is the right one, so the next (left)
// foot is asked to land across the right foot.
plan::Footsteps inward_walk(double vy, double yaw = 0.0) {
  io::Json j = test::walk_json(4, "single");
  j["start"]["com"] = {{"x", {0.0, 0.3}}, {"y", {-0.02, vy}}};
  for (auto& s : j["steps"]) s["side"] = s["side"] == "left" ? "right" : "left", s["position"][1] = -s["position"][1].get<double>();
  for (std::size_t k = 0; k < j["steps"].size(); ++k) j["steps"][k]["yaw"] = yaw * double(k);
  return test::footsteps(j);
}

react::StepLimits default_limits() {
  robot::Robot r;
  for (robot::Side s : robot::kSides) r.foot(s).bounds_x = {-0.12, 0.12}, r.foot(s).bounds_y = {-0.07, 0.07};
  react::StepLimits l = react::step_limits(r);
  l.max_length = 0.4;
  l.max_width = 0.4;
  return l;
}

}  // namespace

TEST(StepLimits, DefaultMinimumWidthFromTheSoles) {
  const react::StepLimits l = default_limits();
  EXPECT_DOUBLE_EQ(l.min_width, 0.07 + 0.07 + react::kDefaultSoleGap);
  // the width row of a left foot after a right one: lateral of at least min_width
  const plan::Footsteps f = inward_walk(0.0);
  std::vector<react::StepRow> rows;
  react::append_step_rows(l, f, 1, rows);
  ASSERT_EQ(rows.size(), 2u);  // width, length
  EXPECT_EQ(rows[0].kind, react::StepRowKind::Width);
  EXPECT_DOUBLE_EQ(rows[0].lo, l.min_width);
  EXPECT_DOUBLE_EQ(rows[0].hi, 0.4);
  EXPECT_LT(react::row_violation(rows[0], f.steps[0].position.head<2>(), f.steps[1].position.head<2>()), 0);
  // turned by 0.4 rad, the soles need more room than min_width to clear each other
  const plan::Footsteps turned = inward_walk(0.0, 0.4);
  rows.clear();
  react::append_step_rows(l, turned, 1, rows);
  EXPECT_NEAR(rows[0].lo, 0.07 + 0.12 * std::sin(0.4) + 0.07 * std::cos(0.4), 1e-12);
}

namespace {

// The reactive step of test::walk_json(8, "rest") at 0.15 s into the single support on step 3
// (a right stance foot, left swing foot 4) for a COG velocity shift (vx, vy).
struct Reaction {
  plan::Footsteps walk;
  plan::Plan plan;
  react::PushReaction r;
};
Reaction react_at(const plan::Footsteps& walk, double vx, double vy, std::optional<react::StepLimits> limits,
                  int window = 3) {
  Reaction out{walk, {}, {}};
  out.plan = plan::plan_analytic(out.walk);
  double t = 0;
  for (const auto& seg : out.plan.segments())
    if (seg.spec.phase == plan::Phase::SS && seg.spec.step == 3) t = seg.t_start + 0.15;
  react::PushReactionOptions opt;
  opt.window = window;
  opt.placement.limits = limits;
  out.r = react::reactive_walk(out.walk, out.plan, t, {Eigen::Vector2d(0, vx), Eigen::Vector2d(0, vy)}, opt);
  return out;
}
Reaction react_at(double vx, double vy, std::optional<react::StepLimits> limits, int window = 3) {
  return react_at(test::footsteps(test::walk_json(10, "rest")), vx, vy, limits, window);
}

double worst_walk_row(const plan::Footsteps& w, const react::StepLimits& l) {
  std::vector<react::StepRow> rows;
  for (int k = 1; k < int(w.steps.size()); ++k) react::append_step_rows(l, w, k, rows);
  double worst = -INFINITY;
  for (const auto& r : rows)
    worst = std::max(worst, react::row_violation(r, w.steps[r.step - 1].position.head<2>(), w.steps[r.step].position.head<2>()));
  return worst;
}

}  // namespace

TEST(StepLimits, InactiveLimitsLeaveTheSolutionBitForBit) {
  const Reaction free_r = react_at(0.02, 0.01, std::nullopt), limited = react_at(0.02, 0.01, default_limits());
  ASSERT_LT(worst_walk_row(free_r.r.walk, default_limits()), 0) << "the test needs a reaction that meets the limits";
  ASSERT_TRUE(limited.r.placement);
  EXPECT_FALSE(limited.r.placement->constraints.coupled);
  EXPECT_FALSE(limited.r.placement->constraints.rows.empty());
  for (std::size_t k = 0; k < free_r.r.walk.steps.size(); ++k)
    EXPECT_EQ(limited.r.walk.steps[k].position, free_r.r.walk.steps[k].position) << "step " << k;
}

// The free reaction breaks a step limit; the limited one meets every row, holds on at least
// one with a multiplier of the right sign, keeps the terminal condition, satisfies the KKT
// conditions of the two-axis problem (which certify the optimum of this convex QP; GeneralQp
// brute-forces the solver itself) and costs more than the free one.
void expect_crossing_held(const Reaction& free_r, const Reaction& lr, const react::StepLimits& limits) {
  {
    ASSERT_GT(worst_walk_row(free_r.r.walk, limits), 0.002) << "the free reaction must break a limit";
    ASSERT_TRUE(lr.r.placement);
    const react::Placement& pl = *lr.r.placement;
    EXPECT_TRUE(pl.constraints.coupled);
    EXPECT_LE(worst_walk_row(lr.r.walk, limits), 1e-9);
    int active = 0;
    for (std::size_t r = 0; r < pl.constraints.rows.size(); ++r)
      if (pl.constraints.active[r] != react::Active::None) {
        ++active;
        EXPECT_GE(pl.constraints.multiplier[r], 0.0);
      }
    EXPECT_GE(active, 1);
    for (int a = 0; a < 2; ++a) EXPECT_LE(pl.axis[a]->terminal_residual.cwiseAbs().maxCoeff(), 1e-9);
    // KKT of the two-axis problem, rebuilt from the per-axis problems, the rows and the
    // offsets of the window onto the walk (window step i ends at walk + (moved - base))
    const int n = int(pl.free_steps.size());
    const int first = pl.free_steps.front();
    std::vector<Eigen::Vector2d> offset;
    for (std::size_t i = 0; i < lr.r.window_steps.size(); ++i)
      offset.push_back(lr.walk.steps[std::size_t(lr.r.window_steps[i])].position.head<2>() - lr.r.window.steps[i].position.head<2>());
    react::QpProblem J;
    J.x_ref.resize(2 * n);
    J.q.resize(2 * n);
    J.M = Eigen::MatrixXd::Zero(4, 2 * n);
    J.N.resize(4);
    react::QpSolution s;
    s.x.resize(2 * n);
    s.lambda.resize(4);
    s.mu = Eigen::VectorXd::Zero(2 * n);
    s.active.assign(2 * n, react::Active::None);
    for (int a = 0; a < 2; ++a) {
      const auto& ap = *pl.axis[a];
      J.x_ref.segment(a * n, n) = ap.problem.x_ref;
      J.q.segment(a * n, n) = ap.problem.q;
      J.M.block(2 * a, a * n, 2, n) = ap.problem.M;
      J.N.segment(2 * a, 2) = ap.problem.N;
      s.x.segment(a * n, n) = ap.solution.x;
      s.lambda.segment(2 * a, 2) = ap.solution.lambda;
    }
    const std::size_t nr = pl.constraints.rows.size();
    J.G = Eigen::MatrixXd::Zero(Eigen::Index(nr), 2 * n);
    J.g_lo.resize(Eigen::Index(nr));
    J.g_hi.resize(Eigen::Index(nr));
    s.row_mu.resize(Eigen::Index(nr));
    s.row_active = pl.constraints.active;
    for (std::size_t r = 0; r < nr; ++r) {
      const auto& row = pl.constraints.rows[r];
      double c = 0;
      for (auto [k, sign] : {std::pair{row.step, 1.0}, std::pair{row.step - 1, -1.0}}) {
        if (k >= first) J.G(Eigen::Index(r), k - first) += sign * row.n.x(), J.G(Eigen::Index(r), n + k - first) += sign * row.n.y();
        else c += sign * row.n.dot(lr.r.window.steps[std::size_t(k)].position.head<2>());
        c += sign * row.n.dot(offset[std::size_t(k)]);
      }
      J.g_lo(Eigen::Index(r)) = row.lo - c;
      J.g_hi(Eigen::Index(r)) = row.hi - c;
      s.row_mu(Eigen::Index(r)) = pl.constraints.multiplier[r];
    }
    EXPECT_LE(react::kkt_violation(J, s), 1e-9);
    // KKT of this convex QP certifies the optimum (GeneralQp brute-forces the solver itself);
    // and the constrained optimum costs more than the free one
    const react::Placement& fp = *free_r.r.placement;
    Eigen::VectorXd xf(2 * n);
    xf << fp.axis[0]->solution.x, fp.axis[1]->solution.x;
    EXPECT_GT(qp_cost(J, s.x), qp_cost(J, xf));
  }
}

TEST(StepLimits, CrossingStepIsHeldOnItsSideWithKkt) {
  // straight walk: the left swing foot pushed across the right stance foot (y only)
  const react::StepLimits limits = default_limits();
  expect_crossing_held(react_at(0.02, -0.01, std::nullopt, 5), react_at(0.02, -0.01, limits, 5), limits);
}

TEST(StepLimits, YawedFeetCoupleTheAxes) {
  // turning.json: the stance foot (step 3) yawed 0.39 rad, a shift towards its right: the
  // width row mixes x and y, so both axes move to keep it
  const plan::Footsteps turning = plan::load_footsteps((test::source_dir() / "data/plans/turning.json").string());
  const double yaw = turning.steps[3].yaw, v = 0.012;
  const react::StepLimits limits = default_limits();
  const Reaction free_r = react_at(turning, v * std::sin(yaw), -v * std::cos(yaw), std::nullopt, 5);
  const Reaction lr = react_at(turning, v * std::sin(yaw), -v * std::cos(yaw), limits, 5);
  expect_crossing_held(free_r, lr, limits);
  // the active width row has both components: its multiplier moves x and y together
  bool mixed = false;
  for (std::size_t r = 0; r < lr.r.placement->constraints.rows.size(); ++r) {
    const auto& row = lr.r.placement->constraints.rows[r];
    if (lr.r.placement->constraints.active[r] != react::Active::None && std::abs(row.n.x()) > 0.1 && std::abs(row.n.y()) > 0.1)
      mixed = true;
  }
  EXPECT_TRUE(mixed);
}

TEST(StepLimits, NoPlacementWithinTheLimitsIsANumericalError) {
  const plan::Footsteps f = inward_walk(-0.45);
  react::PlacementOptions opt;
  EXPECT_NO_THROW(react::place_footsteps(f, opt));
  // the width pinned to [min, min + 1 mm]: the feet cannot walk sideways to where the COG goes
  opt.limits = default_limits();
  opt.limits->max_width = opt.limits->min_width + 0.001;
  try {
    react::place_footsteps(f, opt);
    FAIL() << "expected an infeasible placement";
  } catch (const NumericalError& e) {
    EXPECT_NE(std::string(e.what()).find("infeasible step constraints"), std::string::npos) << e.what();
  }
}

TEST(StepLimits, WindowOfThreeMatchesBruteForceOverPlacements) {
  // Three free steps and two terminal rows per axis: one free direction per axis. Over a grid
  // of both, the placements whose walk meets every step-limit row cost no less than the QP's.
  const react::StepLimits limits = default_limits();
  const Reaction free_r = react_at(0.02, -0.01, std::nullopt), lr = react_at(0.02, -0.01, limits);
  ASSERT_GT(worst_walk_row(free_r.r.walk, limits), 0.002) << "the free reaction must break a limit";
  ASSERT_TRUE(lr.r.placement && lr.r.placement->constraints.coupled);
  const react::Placement& pl = *lr.r.placement;
  const int n = int(pl.free_steps.size());
  ASSERT_EQ(n, 3);
  std::array<Eigen::VectorXd, 2> x0, z;
  for (int a = 0; a < 2; ++a) {
    const Eigen::JacobiSVD<Eigen::MatrixXd> svd(pl.axis[a]->problem.M, Eigen::ComputeFullU | Eigen::ComputeFullV);
    z[a] = svd.matrixV().col(n - 1);
    x0[a] = svd.solve(pl.axis[a]->problem.N);
  }
  auto cost = [&](const std::array<Eigen::VectorXd, 2>& x) {
    double c = 0;
    for (int a = 0; a < 2; ++a)
      c += 0.5 * (x[a] - pl.axis[a]->problem.x_ref).dot(pl.axis[a]->problem.q.cwiseProduct(x[a] - pl.axis[a]->problem.x_ref));
    return c;
  };
  // the walk's steps of a window placement x: window step i ends at walk + (x - base), the
  // steps after the window move with the last one (react::reactive_walk)
  auto worst = [&](const std::array<Eigen::VectorXd, 2>& x) {
    plan::Footsteps w = lr.walk;
    Eigen::Vector2d last = Eigen::Vector2d::Zero();
    for (int i = 0; i < n; ++i) {
      const int k = pl.free_steps[std::size_t(i)];
      const int ws = lr.r.window_steps[std::size_t(k)];
      for (int a = 0; a < 2; ++a) last(a) = x[a](i) - lr.r.window.steps[std::size_t(k)].position(a);
      w.steps[std::size_t(ws)].position.head<2>() += last;
    }
    for (std::size_t s = std::size_t(lr.r.window_steps.back()) + 1; s < w.steps.size(); ++s) w.steps[s].position.head<2>() += last;
    return worst_walk_row(w, limits);
  };
  const std::array<Eigen::VectorXd, 2> qp{pl.axis[0]->solution.x, pl.axis[1]->solution.x};
  EXPECT_LE(worst(qp), 1e-9);
  const double t0x = z[0].dot(qp[0] - x0[0]), t0y = z[1].dot(qp[1] - x0[1]);
  double best = INFINITY;
  for (int i = 0; i <= 400; ++i)
    for (int j = 0; j <= 400; ++j) {
      const std::array<Eigen::VectorXd, 2> x{x0[0] + z[0] * (t0x - 0.2 + 0.4 * i / 400), x0[1] + z[1] * (t0y - 0.2 + 0.4 * j / 400)};
      if (worst(x) <= 0) best = std::min(best, cost(x));
    }
  ASSERT_TRUE(std::isfinite(best));
  EXPECT_LE(cost(qp), best + 1e-12);
  EXPECT_LE(best - cost(qp), 1e-3 * (1 + best)) << "(grid resolution)";
}
