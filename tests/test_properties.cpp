// Property tests (issue #7): random plans, placement problems, pushes and logs drawn
// from fixed seeds, checked against the invariants of gait-plan, gait-react, gait-sim and
// the log reader of gait-fit: continuity, terminal condition, KKT, determinism, support
// polygon, exact CSV round trip and located errors.
#include <gtest/gtest.h>

#include "gaitkit/io/time_grid.h"

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <limits>
#include <optional>
#include <random>
#include <sstream>

#include "gaitkit/fit/log.h"
#include "gaitkit/io/csv.h"
#include "gaitkit/io/error.h"
#include "gaitkit/io/output.h"
#include "gaitkit/lipm/chain.h"
#include "gaitkit/plan/layout.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/plan/sampler.h"
#include "gaitkit/react/placement.h"
#include "gaitkit/react/qp.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/feasibility.h"
#include "gaitkit/sim/plant_choice.h"
#include "gaitkit/sim/sweep.h"
#include "support/plans.h"
#include "support/test_support.h"

using namespace gaitkit;

namespace {

constexpr double kPi = 3.14159265358979323846;

// |a - b| relative to max(1, |b|).
double rel_err(double a, double b) { return std::abs(a - b) / std::max(1.0, std::abs(b)); }

bool same_bits(double a, double b) { return std::bit_cast<std::uint64_t>(a) == std::bit_cast<std::uint64_t>(b); }

// Same shape and the same bits in every coefficient (Eigen vectors and matrices).
template <class A, class B>
bool same_bits(const Eigen::DenseBase<A>& a, const Eigen::DenseBase<B>& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  for (Eigen::Index j = 0; j < a.cols(); ++j)
    for (Eigen::Index i = 0; i < a.rows(); ++i)
      if (!same_bits(double(a(i, j)), double(b(i, j)))) return false;
  return true;
}

bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  using V = Eigen::Map<const Eigen::VectorXd>;
  return same_bits(V(a.data(), Eigen::Index(a.size())), V(b.data(), Eigen::Index(b.size())));
}

// ---------------------------------------------------------------- gait-plan

struct PlanCase {
  std::string name;
  plan::Footsteps f;
  plan::Plan p;
};

// 3 start phases x constant / varying COG height x 6 seeds.
const std::vector<PlanCase>& plan_cases() {
  static const std::vector<PlanCase> cases = [] {
    std::vector<PlanCase> out;
    unsigned seed = 7001;
    for (const char* phase : {"rest", "single", "double"})
      for (bool vary : {false, true})
        for (int i = 0; i < 6; ++i, ++seed) {
          auto f = test::footsteps(test::random_plan_json(seed, phase, vary));
          auto p = plan::plan_analytic(f);
          out.push_back({std::string(phase) + (vary ? "/com_z" : "/height") + "/seed " + std::to_string(seed),
                         std::move(f), std::move(p)});
        }
    return out;
  }();
  return cases;
}

TEST(PlanProperties, CogPositionVelocityAndZmpContinuousAtEveryBoundary) {
  for (const auto& c : plan_cases()) {
    SCOPED_TRACE(c.name);
    const auto& segs = c.p.segments();
    ASSERT_GE(segs.size(), 2u);
    EXPECT_EQ(c.p.t_begin(), 0.0);
    for (std::size_t j = 0; j + 1 < segs.size(); ++j) {
      const double tb = segs[j + 1].t_start;
      EXPECT_LE(std::abs(segs[j].t_end() - tb), 1e-12) << "boundary " << j;
      EXPECT_EQ(c.p.segment_at(tb), j + 1) << "a boundary belongs to the segment starting there";
      const plan::PlanState via_at = c.p.at(tb);
      for (int a = 0; a < 2; ++a) {
        const lipm::AxisState e = segs[j].axis[a].at(segs[j].spec.duration), b = segs[j + 1].axis[a].at(0);
        EXPECT_LE(rel_err(e.x, b.x), 1e-9) << "x, boundary " << j << " axis " << a;
        EXPECT_LE(rel_err(e.v, b.v), 1e-9) << "xdot, boundary " << j << " axis " << a;
        EXPECT_LE(rel_err(e.p, b.p), 1e-12) << "zmp, boundary " << j << " axis " << a;
        EXPECT_LE(std::abs(segs[j].axis[a].zmp().d1(segs[j].spec.duration)), 1e-10) << "zmp velocity (17)";
        EXPECT_LE(std::abs(segs[j + 1].axis[a].zmp().d1(0)), 1e-12) << "zmp velocity (17)";
        EXPECT_EQ(via_at.axis[a].x, b.x);
        EXPECT_EQ(via_at.axis[a].p, b.p);
      }
      EXPECT_NEAR(segs[j].spec.com_z_end, segs[j + 1].spec.com_z_start, 1e-15) << "COG height, boundary " << j;
    }
  }
}

TEST(PlanProperties, SegmentsFollowTheLayoutAndSupportZmpIsTheFootPoint) {
  for (const auto& c : plan_cases()) {
    SCOPED_TRACE(c.name);
    const auto layout = plan::layout(c.f);
    const auto& segs = c.p.segments();
    ASSERT_EQ(segs.size(), layout.size());
    ASSERT_FALSE(c.f.start_zmp) << "the generator sets no start.zmp (it would move the first point)";
    int ss = 0;
    for (std::size_t j = 0; j < segs.size(); ++j) {
      const auto& s = segs[j].spec;
      EXPECT_EQ(s.phase, layout[j].phase);
      EXPECT_EQ(s.step, layout[j].step);
      EXPECT_EQ(s.duration, layout[j].duration);
      for (int a = 0; a < 2; ++a) {
        EXPECT_LE(rel_err(segs[j].axis[a].at(0).p, layout[j].zmp_start(a)), 1e-12) << "segment " << j;
        EXPECT_LE(rel_err(segs[j].axis[a].at(s.duration).p, layout[j].zmp_end(a)), 1e-12) << "segment " << j;
      }
      if (s.phase == plan::Phase::SS) {  // (15)-(16): the ini and end points of the stance foot
        ++ss;
        for (int a = 0; a < 2; ++a) {
          EXPECT_LE(rel_err(segs[j].axis[a].at(0).p, plan::foot_zmp(c.f, std::size_t(s.step), true)(a)), 1e-12);
          EXPECT_LE(rel_err(segs[j].axis[a].at(s.duration).p, plan::foot_zmp(c.f, std::size_t(s.step), false)(a)),
                    1e-12);
        }
      }
      const bool final_ds = c.f.phase == plan::StartPhase::Rest && j + 2 == segs.size();
      if (s.phase == plan::Phase::DS && !final_ds)  // a DS ends on the ini point of the foot it lands on
        for (int a = 0; a < 2; ++a)
          EXPECT_LE(rel_err(segs[j].axis[a].at(s.duration).p, plan::foot_zmp(c.f, std::size_t(s.step), true)(a)),
                    1e-12);
    }
    EXPECT_GT(ss, 0);
  }
}

TEST(PlanProperties, RestPlansStartAndEndAtRestOverTheirZmpOthersStartAtStartCom) {
  int rest = 0;
  for (const auto& c : plan_cases()) {
    SCOPED_TRACE(c.name);
    const auto& segs = c.p.segments();
    const plan::PlanState s0 = c.p.at(c.p.t_begin()), s1 = c.p.terminal();
    for (int a = 0; a < 2; ++a) {
      if (c.f.phase != plan::StartPhase::Rest) {
        ASSERT_TRUE(c.f.start_com);
        EXPECT_LE(rel_err(s0.axis[a].x, (*c.f.start_com)[a](0)), 1e-12);
        EXPECT_LE(rel_err(s0.axis[a].v, (*c.f.start_com)[a](1)), 1e-12);
        continue;
      }
      EXPECT_LE(std::abs(s0.axis[a].v), 1e-9) << "axis " << a;
      EXPECT_LE(std::abs(s1.axis[a].v), 1e-9) << "axis " << a;
      EXPECT_LE(rel_err(s0.axis[a].x, segs.front().spec.zmp_start(a)), 1e-9) << "COG over the first ZMP";
      EXPECT_LE(rel_err(s1.axis[a].x, segs.back().spec.zmp_end(a)), 1e-9) << "COG over the final ZMP";
      EXPECT_LE(rel_err(s1.axis[a].x, s1.axis[a].p), 1e-9) << "COG over the final ZMP";
    }
    rest += c.f.phase == plan::StartPhase::Rest;
  }
  EXPECT_GT(rest, 0);
}

TEST(PlanProperties, SamplerAgreesWithTheClosedFormOnRandomGrids) {
  std::mt19937 rng(7101);
  std::uniform_real_distribution<double> dt_dist(0.002, 0.02);
  for (const auto& c : plan_cases()) {
    const double dt = dt_dist(rng);
    SCOPED_TRACE(c.name + ", dt " + std::to_string(dt));
    plan::Sampler s(c.p, dt);
    plan::PlanState st;
    std::size_t k = 0;
    double last_t = -INFINITY, worst = 0;
    while (s.next(st)) {
      EXPECT_GT(st.t, last_t);
      if (k == 0) EXPECT_EQ(st.t, c.p.t_begin());
      last_t = st.t;
      const plan::PlanState ref = c.p.at(st.t);
      EXPECT_EQ(st.segment, ref.segment) << "t " << st.t;
      EXPECT_EQ(st.phase, ref.phase) << "t " << st.t;
      for (int a = 0; a < 2; ++a)
        worst = std::max({worst, rel_err(st.axis[a].x, ref.axis[a].x), rel_err(st.axis[a].v, ref.axis[a].v),
                          rel_err(st.axis[a].p, ref.axis[a].p)});
      ++k;
    }
    EXPECT_EQ(k, s.size());
    EXPECT_LE(std::abs(last_t - c.p.t_end()), 1e-9) << "the last sample is the final time";
    EXPECT_LE(worst, 1e-12);
  }
}

TEST(PlanProperties, PlanningIsDeterministicAndSurvivesTheDocumentRoundTrip) {
  for (const auto& c : plan_cases()) {
    SCOPED_TRACE(c.name);
    const plan::Footsteps again =
        plan::footsteps_from_document(io::parse_document(plan::footsteps_to_json(c.f).dump(), "again.json", "footsteps"));
    for (const plan::Plan& q : {plan::plan_analytic(c.f), plan::plan_analytic(again)}) {
      ASSERT_EQ(q.segments().size(), c.p.segments().size());
      for (std::size_t j = 0; j < q.segments().size(); ++j)
        for (int a = 0; a < 2; ++a) {
          const auto &x = q.segments()[j].axis[a], &y = c.p.segments()[j].axis[a];
          EXPECT_TRUE(same_bits(x.alpha(), y.alpha()) && same_bits(x.beta(), y.beta()) &&
                      same_bits(x.omega(), y.omega()) && same_bits(q.segments()[j].t_start, c.p.segments()[j].t_start))
              << "segment " << j << " axis " << a;
          for (int i = 0; i < lipm::Poly::kSize; ++i) EXPECT_TRUE(same_bits(x.zmp().c[i], y.zmp().c[i]));
        }
    }
  }
}

// ---------------------------------------------------------------- gait-react

struct ReactCase {
  std::string name;
  plan::Footsteps unbounded, bounded;  ///< the same document without / with per-step bounds
  react::PlacementOptions opt;         ///< weights, terminal, axes (no max_deviation)
  std::optional<double> max_deviation;
  bool loose = false;                  ///< bounds chosen so that none can be active
};

// A random single/double document (random start COG state; `vary_height`: com_z per
// boundary, else a constant height) with random positive weights, terminal condition and
// bounds drawn around the unbounded solution, so that some are active, some not, and some
// sets are infeasible. Only `unbounded` and `name` are set when the unbounded QP throws.
ReactCase react_case(unsigned seed, bool vary_height) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  const char* phase = rng() % 2 ? "single" : "double";
  io::Json j = test::random_plan_json(seed, phase, vary_height);
  for (const char* ax : {"x", "y"}) {
    j["start"]["com"][ax][0] = j["start"]["com"][ax][0].get<double>() + 0.04 * (u(rng) - 0.5);
    j["start"]["com"][ax][1] = 0.8 * (u(rng) - 0.5);
  }
  ReactCase c;
  c.unbounded = c.bounded = test::footsteps(j);
  const std::vector<int> free = react::free_steps(c.unbounded);
  for (std::size_t i = 0; i < free.size(); ++i) c.opt.weights.push_back(std::pow(10.0, 2 * u(rng) - 1));
  c.opt.terminal = rng() % 2 ? react::Terminal::Foot : react::Terminal::Zmp;
  const int mode = int(rng() % 5);  // 0 per-step bounds, 1 max deviation, 2 both, 3 loose, 4 one tight step
  c.loose = mode == 3;
  std::ostringstream name;
  name << phase << (vary_height ? "/com_z" : "/height") << "/seed " << seed << "/" << j["steps"].size()
       << " steps/mode " << mode << "/terminal " << react::to_string(c.opt.terminal);
  c.name = name.str();
  std::optional<react::Placement> ref;
  try {
    ref = react::place_footsteps(c.unbounded, c.opt);
  } catch (const NumericalError&) {
    return c;
  }
  double max_delta = 0;
  for (int a = 0; a < 2; ++a)
    max_delta = std::max(max_delta, (ref->axis[a]->solution.x - ref->axis[a]->problem.x_ref).cwiseAbs().maxCoeff());
  if (mode == 1 || mode == 2) c.max_deviation = max_delta * (0.15 + 1.1 * u(rng));
  if (mode == 3) c.max_deviation = 2 * max_delta + 0.01;
  const int tight = int(rng() % free.size());
  for (std::size_t i = 0; i < free.size(); ++i) {
    io::Json bounds = io::Json::object();
    for (int a = 0; a < 2; ++a) {
      const auto& ap = *ref->axis[a];
      const double r = ap.problem.x_ref(Eigen::Index(i)), d = ap.solution.x(Eigen::Index(i)) - r;
      double lo = 0, hi = 0;
      if (mode == 0 || mode == 2) {
        if (rng() % 3 == 0) continue;  // this step/axis unbounded
        const double centre = r + d * (1.3 * u(rng) - 0.3), half = std::abs(d) * 0.8 * u(rng) + 1e-4;
        lo = centre - half, hi = centre + half;
      } else if (mode == 3) {
        lo = r - 2 * std::abs(d) - 0.01, hi = r + 2 * std::abs(d) + 0.01;
      } else if (mode == 4 && int(i) == tight) {
        lo = std::min(r, r + 0.5 * d), hi = std::max(r, r + 0.5 * d);  // half of the free motion
      } else {
        continue;
      }
      bounds[a == 0 ? "x" : "y"] = {lo, hi};
    }
    if (!bounds.empty()) j["steps"][std::size_t(free[i])]["bounds"] = bounds;
  }
  c.bounded = test::footsteps(j);
  return c;
}

double objective(const react::AxisPlacement& ap) {
  const Eigen::VectorXd d = ap.solution.x - ap.problem.x_ref;
  return 0.5 * d.dot(ap.problem.q.cwiseProduct(d));
}

// The terminal residual X(T_{m+1}) = Ahat X(T_1) + Bhat P - target is evaluated in double
// as a sum of terms as large as e^{sum omega T} (3e8 on a 5.5 s window): it cannot be
// smaller than their rounding. The floor: 16 eps times the largest sum of their magnitudes.
double residual_floor(const react::Placement& pl, int a) {
  const auto segs = plan::layout(pl.result);
  std::vector<lipm::SegmentTiming> timing;
  for (const auto& s : segs) timing.push_back({s.omega, s.duration});
  const lipm::Chain ch = lipm::chain(timing);
  const plan::ComState x0 = plan::initial_com(pl.result, segs);
  Eigen::Vector2d sum = ch.A_hat.cwiseAbs() * x0[a].cwiseAbs();
  for (std::size_t b = 0; b <= segs.size(); ++b)
    sum += ch.B_hat.col(Eigen::Index(2 * b)).cwiseAbs() *
           std::abs(b < segs.size() ? segs[b].zmp_start(a) : segs.back().zmp_end(a));
  return 16 * std::numeric_limits<double>::epsilon() * (sum.maxCoeff() + std::abs(pl.result.steps.back().position(a)));
}

// The properties of a solved placement: finite, KKT, terminal condition (1e-9 m, or the
// rounding floor of its evaluation on long windows), the free steps moved to the solution.
// Returns the violations as text ("" when none).
std::string placement_violations(const react::Placement& pl) {
  std::ostringstream o;
  for (int a = 0; a < 2; ++a) {
    if (!pl.axis[a]) {
      o << "axis " << a << " not solved; ";
      continue;
    }
    const auto& ap = *pl.axis[a];
    if (!(ap.solution.x.allFinite() && ap.solution.lambda.allFinite() && ap.terminal_residual.allFinite() &&
          (ap.solution.mu.size() == 0 || ap.solution.mu.allFinite())))
      o << "axis " << a << ": not finite; ";
    if (const double kkt = react::kkt_violation(ap.problem, ap.solution); !(kkt <= 1e-9))
      o << "axis " << a << ": KKT violation " << kkt << "; ";
    const double res = ap.terminal_residual.cwiseAbs().maxCoeff(), tol = std::max(1e-9, residual_floor(pl, a));
    if (!(res <= tol)) o << "axis " << a << ": terminal residual " << res << " m > " << tol << " m; ";
    for (std::size_t i = 0; i < pl.free_steps.size(); ++i)
      if (pl.result.steps[std::size_t(pl.free_steps[i])].position(a) != ap.solution.x(Eigen::Index(i)))
        o << "axis " << a << ": step " << pl.free_steps[i] << " not at the solution; ";
  }
  return o.str();
}

constexpr int kReactCases = 40;

TEST(ReactProperties, KktAndTerminalConditionOrInfeasibleBounds) {
  // Constant COG height (for com_z see VaryingComHeight... below).
  int infeasible = 0, active = 0, inactive = 0, below_1e9 = 0;
  for (int k = 0; k < kReactCases; ++k) {
    const ReactCase c = react_case(7200u + unsigned(k), false);
    SCOPED_TRACE(c.name);
    const react::Placement free_pl = react::place_footsteps(c.unbounded, c.opt);
    EXPECT_EQ(placement_violations(free_pl), "") << "unbounded";
    for (int a = 0; a < 2; ++a) EXPECT_FALSE(free_pl.axis[a]->bounded);
    below_1e9 += residual_floor(free_pl, 0) < 1e-9 && residual_floor(free_pl, 1) < 1e-9;
    // the document's bounds switched off: the unbounded problem, bit for bit
    react::PlacementOptions off = c.opt;
    off.use_document_bounds = false;
    const react::Placement ignored = react::place_footsteps(c.bounded, off);
    for (int a = 0; a < 2; ++a) EXPECT_TRUE(same_bits(ignored.axis[a]->solution.x, free_pl.axis[a]->solution.x));

    react::PlacementOptions opt = c.opt;
    opt.max_deviation = c.max_deviation;
    std::optional<react::Placement> pl;
    try {
      pl = react::place_footsteps(c.bounded, opt);
    } catch (const NumericalError& e) {
      EXPECT_FALSE(c.loose) << "loose bounds reported as " << e.what();
      EXPECT_NE(std::string(e.what()).find("infeasible"), std::string::npos) << e.what();
      ++infeasible;
      continue;
    }
    EXPECT_EQ(placement_violations(*pl), "") << "bounded";
    for (int a = 0; a < 2; ++a) {
      const auto &b = *pl->axis[a], &f = *free_pl.axis[a];
      const bool any_active =
          std::any_of(b.solution.active.begin(), b.solution.active.end(), [](auto s) { return s != react::Active::None; });
      EXPECT_GE(objective(b), objective(f) * (1 - 1e-12) - 1e-15) << "axis " << a;
      if (b.problem.lo.size())
        EXPECT_TRUE((b.solution.x.array() >= b.problem.lo.array()).all() &&
                    (b.solution.x.array() <= b.problem.hi.array()).all())
            << "axis " << a;
      if (c.loose) EXPECT_FALSE(any_active) << "axis " << a;
      if (any_active) {
        ++active;
        continue;
      }
      ++inactive;
      for (Eigen::Index i = 0; i < b.solution.x.size(); ++i)
        EXPECT_LE(rel_err(b.solution.x(i), f.solution.x(i)), 1e-12) << "axis " << a << " free step " << i;
    }
  }
  // the generator reaches every branch, and many windows are held to 1e-9 m itself
  EXPECT_GT(infeasible, 0);
  EXPECT_GT(active, 0);
  EXPECT_GT(inactive, 0);
  EXPECT_GE(below_1e9, kReactCases / 4);
}

TEST(ReactProperties, VaryingComHeightKeepsTheTerminalCondition) {
  // The same properties with com_z per boundary (stairs-like: omega changes between
  // segments). Regression: the printed scaling L of ERRATA E9 splits the terminal state
  // with the last segment's omega only; when it differs from the previous segment's, the
  // "stable" row kept the unstable mode (x (1 - w_{m-1}/w_m) e^{sum w T}), cond(L M)
  // reached 1e6..1e8 and the 2 x 2 normal equations lost the terminal condition (mm) or
  // reported "M Q^-1 M^T is singular" (e.g. test::walk_json(7, "single"), start.com
  // x [0, 0.3], y [0.02, 0.05], com_z 0.8 at every boundary but the last, 0.82).
  for (int k = 0; k < 20; ++k) {
    const ReactCase c = react_case(7300u + unsigned(k), true);
    SCOPED_TRACE(c.name);
    try {
      EXPECT_EQ(placement_violations(react::place_footsteps(c.unbounded, c.opt)), "");
    } catch (const NumericalError& e) {
      ADD_FAILURE() << e.what();
    }
  }
}

void expect_identical(const react::Placement& a, const react::Placement& b) {
  EXPECT_EQ(a.free_steps, b.free_steps);
  EXPECT_EQ(a.terminal, b.terminal);
  for (int k = 0; k < 2; ++k) {
    ASSERT_EQ(bool(a.axis[k]), bool(b.axis[k])) << "axis " << k;
    if (!a.axis[k]) continue;
    const auto &x = *a.axis[k], &y = *b.axis[k];
    EXPECT_TRUE(same_bits(x.problem.x_ref, y.problem.x_ref) && same_bits(x.problem.q, y.problem.q) &&
                same_bits(x.problem.M, y.problem.M) && same_bits(x.problem.N, y.problem.N) &&
                same_bits(x.problem.lo, y.problem.lo) && same_bits(x.problem.hi, y.problem.hi))
        << "problem, axis " << k;
    EXPECT_TRUE(same_bits(x.scaling, y.scaling)) << "axis " << k;
    EXPECT_TRUE(same_bits(x.solution.x, y.solution.x) && same_bits(x.solution.lambda, y.solution.lambda) &&
                same_bits(x.solution.mu, y.solution.mu))
        << "solution, axis " << k;
    EXPECT_EQ(x.solution.active, y.solution.active) << "axis " << k;
    EXPECT_EQ(x.solution.iterations, y.solution.iterations) << "axis " << k;
    EXPECT_TRUE(same_bits(x.solution.equality_residual, y.solution.equality_residual)) << "axis " << k;
    EXPECT_TRUE(same_bits(x.terminal_residual, y.terminal_residual)) << "axis " << k;
    EXPECT_EQ(x.bounded, y.bounded) << "axis " << k;
  }
  ASSERT_EQ(a.result.steps.size(), b.result.steps.size());
  for (std::size_t i = 0; i < a.result.steps.size(); ++i)
    EXPECT_TRUE(same_bits(a.result.steps[i].position, b.result.steps[i].position)) << "step " << i;
  EXPECT_EQ(a.result.qp_weights, b.result.qp_weights);
}

TEST(ReactProperties, ReusedReplannerGivesTheResultsOfPlaceFootsteps) {
  // One Replanner and one output reused over problems of changing shape, heights, axes,
  // bounds and failures (an infeasible case throws half-way through): every result as a
  // fresh call, bit for bit.
  react::Replanner r;
  react::Placement out;
  std::mt19937 rng(7400);
  int compared = 0, failed = 0;
  for (int k = 0; k < kReactCases; ++k) {
    const ReactCase c = react_case(7200u + unsigned(k), k % 4 == 3);
    SCOPED_TRACE(c.name);
    react::PlacementOptions opt = c.opt;
    const int variant = int(rng() % 4);
    if (variant == 1) opt.axes = {true, false};
    if (variant == 2) opt.axes = {false, true};
    const bool bounded = rng() % 2 == 0;
    if (bounded) opt.max_deviation = c.max_deviation;
    const plan::Footsteps& f = bounded ? c.bounded : c.unbounded;
    std::optional<react::Placement> fresh;
    std::string fresh_error, reused_error;
    try {
      fresh = react::place_footsteps(f, opt);
    } catch (const NumericalError& e) {
      fresh_error = e.what();
    }
    try {
      r.place(f, opt, out);
    } catch (const NumericalError& e) {
      reused_error = e.what();
    }
    EXPECT_EQ(reused_error, fresh_error);
    if (!fresh) {
      ++failed;
      continue;
    }
    if (!reused_error.empty()) continue;
    expect_identical(out, *fresh);
    ++compared;
  }
  EXPECT_GT(compared, kReactCases / 2);
  EXPECT_GT(failed, 0) << "no failing case between the reused ones";
}

// ---------------------------------------------------------------- gait-sim

const robot::Robot& test_robot() {
  static const robot::Robot r = robot::load_robot((test::source_dir() / "data/robots/robot.json").string());
  return r;
}

// A short rest walk (5.3 s, single supports on steps 1..4) as in test_sim.cpp.
const plan::Footsteps& short_walk() {
  static const plan::Footsteps f = [] {
    io::Json j = test::walk_json(6, "rest");
    j["com_height"] = 0.81;
    return test::footsteps(j);
  }();
  return f;
}

struct SimRun {
  std::string name;
  std::optional<sim::SimPush> push;
  sim::SimConfig cfg;
  sim::SimResult res;
  std::vector<sim::Tick> ticks;
};

SimRun run_sim(std::string name, const std::optional<sim::SimPush>& push, const sim::SimConfig& cfg) {
  SimRun r{std::move(name), push, cfg, {}, {}};
  r.res = sim::simulate(short_walk(), test_robot(), push, cfg, [&](const sim::Tick& t) { r.ticks.push_back(t); });
  return r;
}

constexpr sim::Strategy kStrategies[] = {sim::Strategy::Combined, sim::Strategy::Step, sim::Strategy::Feedback,
                                         sim::Strategy::None};

// Random pushes (impulse, onset, direction, duration, profile) with sensor noise, every
// strategy, a few without reach limit: 10 runs on the short walk, pushed between the first
// landing and the end of the last single support that still has two steps after it.
const std::vector<SimRun>& sim_runs() {
  static const std::vector<SimRun> runs = [] {
    std::vector<SimRun> out;
    std::mt19937 rng(7500);
    std::uniform_real_distribution<double> u(0, 1);
    for (int k = 0; k < 10; ++k) {
      sim::SimConfig cfg;
      cfg.strategy = kStrategies[k % 4];
      cfg.sensors.force = {2.0 * u(rng), 0.2 * u(rng), 0};
      cfg.sensors.imu = {0.05 * u(rng), 0.01 * u(rng), 0};
      cfg.sensors.seed = rng();
      if (k % 3 == 2) cfg.max_deviation.reset();
      const double impulse = 4 + 36 * u(rng), onset = 1.0 + 2.3 * u(rng), dir = 2 * kPi * u(rng),
                   duration = 0.05 + 0.25 * u(rng);
      const sim::Profile profile = rng() % 2 ? sim::Profile::Rectangle : sim::Profile::HalfSine;
      std::ostringstream name;
      name << "run " << k << " (" << sim::to_string(cfg.strategy) << ", " << impulse << " N s at " << onset << " s, "
           << dir * 180 / kPi << " deg, " << duration << " s, seed " << cfg.sensors.seed << ")";
      out.push_back(run_sim(name.str(), sim::SimPush::with_impulse(impulse, onset, duration, dir, profile), cfg));
    }
    return out;
  }();
  return runs;
}

// Every numeric cell of a log row, in log_header() order (the phase text left out).
std::vector<double> tick_row(const sim::Tick& t) {
  std::vector<double> v{t.t, double(t.step)};
  for (const auto* p : {&t.ideal_x, &t.ideal_v, &t.ideal_p, &t.x, &t.v, &t.a, &t.p, &t.p_cmd, &t.p_meas})
    v.insert(v.end(), p->begin(), p->end());
  for (const Eigen::Vector3d* p :
       {&t.right.force, &t.right.torque, &t.left.force, &t.left.torque, &t.imu, &t.push, &t.fext_raw, &t.fext})
    v.insert(v.end(), p->data(), p->data() + 3);
  for (const auto* p : {&t.p_dis, &t.x_dis, &t.xdot_dis, &t.z_dis, &t.selector, &t.alpha})
    v.insert(v.end(), p->begin(), p->end());
  v.push_back(double(t.target_step));
  v.insert(v.end(), t.target.begin(), t.target.end());
  return v;
}

// The numeric column names of log_header(), in order.
std::vector<std::string> numeric_columns() {
  std::vector<std::string> cols;
  std::stringstream ss(sim::log_header());
  for (std::string c; std::getline(ss, c, ',');)
    if (c != "phase") cols.push_back(c);
  return cols;
}

TEST(SimProperties, SameSeedGivesBitIdenticalLogsAndSummaries) {
  for (const SimRun& a : sim_runs()) {
    SCOPED_TRACE(a.name);
    const SimRun b = run_sim(a.name, a.push, a.cfg);
    ASSERT_EQ(a.ticks.size(), b.ticks.size());
    for (std::size_t k = 0; k < a.ticks.size(); ++k) {
      ASSERT_TRUE(same_bits(tick_row(a.ticks[k]), tick_row(b.ticks[k]))) << "tick " << k;
      ASSERT_EQ(a.ticks[k].phase, b.ticks[k].phase) << "tick " << k;
    }
    EXPECT_EQ(sim::summary_to_json(a.res, a.cfg, test_robot(), a.push).dump(),
              sim::summary_to_json(b.res, b.cfg, test_robot(), b.push).dump());
    EXPECT_EQ(sim::log_meta_json(short_walk(), test_robot(), a.push, a.cfg, a.res).dump(),
              sim::log_meta_json(short_walk(), test_robot(), b.push, b.cfg, b.res).dump());
  }
}

TEST(SimProperties, EveryLoggedValueIsFiniteAndTicksAreOnTheGrid) {
  for (const SimRun& r : sim_runs()) {
    SCOPED_TRACE(r.name);
    ASSERT_EQ(r.ticks.size(), r.res.ticks);
    const io::TimeGrid grid(r.cfg.dt);
    for (std::size_t k = 0; k < r.ticks.size(); ++k) {
      const auto row = tick_row(r.ticks[k]);
      for (std::size_t i = 0; i < row.size(); ++i) ASSERT_TRUE(std::isfinite(row[i])) << "tick " << k << " cell " << i;
      ASSERT_EQ(r.ticks[k].t, grid.at(std::int64_t(k))) << "tick " << k;  // k dt at dt's precision
      ASSERT_NEAR(r.ticks[k].t, double(k) * r.cfg.dt, 1e-12) << "tick " << k;
    }
    EXPECT_TRUE(std::isfinite(r.res.peak_zmp_deviation) && std::isfinite(r.res.peak_cog_deviation));
  }
}

// By how much p lies outside the convex hull of `pts` (<= 0 inside): the largest signed
// distance to a supporting line through two of the points (independent of sim::Polygon).
double outside_hull(const std::vector<Eigen::Vector2d>& pts, const Eigen::Vector2d& p) {
  double worst = -INFINITY;
  for (std::size_t i = 0; i < pts.size(); ++i)
    for (std::size_t j = 0; j < pts.size(); ++j) {
      const Eigen::Vector2d d = pts[j] - pts[i];
      if (d.norm() < 1e-12) continue;
      const Eigen::Vector2d n = Eigen::Vector2d(d.y(), -d.x()) / d.norm();  // right-hand normal
      bool supporting = true;
      for (const auto& q : pts) supporting = supporting && n.dot(q - pts[i]) <= 1e-12;
      if (supporting) worst = std::max(worst, n.dot(p - pts[i]));
    }
  return worst;
}

// The sole corners of the feet on the ground at a tick: SS the stance foot, DS the
// previous and the landing foot, rest the two initial (before the first DS) or final feet.
std::vector<Eigen::Vector2d> support_corners(const sim::Tick& t, bool walked, const plan::Footsteps& walk) {
  std::vector<int> feet;
  const int n = int(walk.steps.size());
  if (t.phase == plan::Phase::SS) feet = {t.step};
  else if (t.phase == plan::Phase::DS) feet = {t.step - 1, t.step};
  else feet = walked ? std::vector<int>{n - 2, n - 1} : std::vector<int>{0, 1};
  std::vector<Eigen::Vector2d> pts;
  for (int k : feet) {
    const plan::Step& s = walk.steps[std::size_t(k)];
    const robot::Foot& foot = test_robot().foot(s.side == plan::Side::Left ? robot::Side::Left : robot::Side::Right);
    const Eigen::Matrix2d R = plan::yaw_rotation(s.yaw).topLeftCorner<2, 2>();
    for (double bx : {foot.bounds_x[0], foot.bounds_x[1]})
      for (double by : {foot.bounds_y[0], foot.bounds_y[1]})
        pts.push_back(s.position.head<2>() + R * Eigen::Vector2d(bx, by));
  }
  return pts;
}

TEST(SimProperties, RealisedZmpStaysInTheSupportPolygon) {
  // The feet on the ground never move (a landed step is locked), so the final walk gives
  // their positions at every tick.
  for (const SimRun& r : sim_runs()) {
    SCOPED_TRACE(r.name);
    bool walked = false;
    double worst = -INFINITY;
    std::size_t worst_tick = 0;
    for (std::size_t k = 0; k < r.ticks.size(); ++k) {
      const sim::Tick& t = r.ticks[k];
      walked = walked || t.phase == plan::Phase::DS;
      const auto corners = support_corners(t, walked, r.res.final_walk);
      const double d = outside_hull(corners, {t.p[0], t.p[1]});
      if (d > worst) worst = d, worst_tick = k;
      ASSERT_GT(outside_hull(corners, {t.p[0] + 1.0, t.p[1]}), 0.5) << "the check itself, t = " << t.t;
    }
    EXPECT_LE(worst, 1e-9) << "at t = " << r.ticks[worst_tick].t << " s";
  }
}

TEST(SimProperties, OutcomeIsConsistentWithTheLog) {
  const double t_final = plan::plan_analytic(short_walk()).t_end() + sim::SimConfig{}.settle;
  int fallen = 0, recovered = 0;
  for (const SimRun& r : sim_runs()) {
    SCOPED_TRACE(r.name);
    if (r.res.recovered) {
      ++recovered;
      EXPECT_FALSE(r.res.fall_time);
      EXPECT_EQ(r.res.fall_reason, "");
      EXPECT_NEAR(r.ticks.back().t, t_final, 1e-9) << "a recovered run goes to the end";
      continue;
    }
    EXPECT_NE(r.res.fall_reason, "") << "a run that does not recover says why";
    if (r.res.fall_time) {
      ++fallen;
      EXPECT_TRUE(r.res.fall_reason == "cog-deviation" || r.res.fall_reason == "capture-point-outside-final-support")
          << r.res.fall_reason;
      EXPECT_EQ(r.ticks.back().t, *r.res.fall_time) << "the log stops at the fall";
      EXPECT_GE(*r.res.fall_time, r.push->onset) << "no fall before the push";
    } else {  // no fall, but not at rest over the final support at the end
      EXPECT_EQ(r.res.fall_reason, "not-at-rest-at-end");
      EXPECT_NEAR(r.ticks.back().t, t_final, 1e-9);
    }
  }
  EXPECT_GT(fallen, 0);
  EXPECT_GT(recovered, 0);
}

TEST(SimProperties, WithoutSteppingNoStepIsModified) {
  int checked = 0;
  for (const SimRun& r : sim_runs()) {
    if (r.cfg.strategy != sim::Strategy::None && r.cfg.strategy != sim::Strategy::Feedback) continue;
    SCOPED_TRACE(r.name);
    ++checked;
    EXPECT_TRUE(r.res.modified_steps.empty());
    EXPECT_EQ(r.res.replans, 0);
    for (std::size_t s = 0; s < short_walk().steps.size(); ++s)
      EXPECT_EQ(r.res.final_walk.steps[s].position, short_walk().steps[s].position) << "step " << s;
    if (r.cfg.strategy == sim::Strategy::None)
      for (const auto& t : r.ticks) ASSERT_EQ(t.p_cmd, t.ideal_p) << "open loop at t = " << t.t;
  }
  EXPECT_GE(checked, 4);
}

// (an onset between ticks too: the common start of a sweep's cells must stop before the
// period holding the onset, which carries its share of the push)
TEST(SimProperties, SweepCellsAreTheSingleSimulations) {
  sim::SweepAxes axes;  // noise-free: the per-cell seed does not matter
  axes.impulse = {9, 27};
  axes.onset = {0.15, 0.1504};
  axes.direction_deg = {-60};
  axes.duration = {0.12};
  axes.reference_step = 2;
  axes.strategy = {sim::Strategy::Combined};
  axes.profile = sim::Profile::HalfSine;
  const auto cells = sim::run_sweep(short_walk(), test_robot(), axes, sim::SimConfig{}, 1);
  ASSERT_EQ(cells.size(), 4u);
  double t_ref = -1;
  const plan::Plan reference = plan::plan_analytic(short_walk());
  for (const auto& s : reference.segments())
    if (s.spec.phase == plan::Phase::SS && s.spec.step == 2) t_ref = s.t_start;
  for (const auto& c : cells) {
    const auto push =
        sim::SimPush::with_impulse(c.impulse, t_ref + c.onset, 0.12, -60 * kPi / 180, sim::Profile::HalfSine);
    const auto res = sim::simulate(short_walk(), test_robot(), push, sim::SimConfig{});
    EXPECT_EQ(c.recovered, res.recovered) << c.impulse << " at " << c.onset;
    EXPECT_EQ(c.fall_time, res.fall_time) << c.impulse << " at " << c.onset;
    EXPECT_EQ(c.peak_zmp_deviation, res.peak_zmp_deviation) << c.impulse << " at " << c.onset;
    EXPECT_EQ(c.modified_steps, int(res.modified_steps.size())) << c.impulse << " at " << c.onset;
    EXPECT_EQ(c.replans, res.replans) << c.impulse << " at " << c.onset;
  }
}

// ---------------------------------------------------------------- logs

// gait-sim's CSV of a run, written as the tool writes it.
std::string sim_csv(const SimRun& r, const std::filesystem::path& path) {
  {
    io::OutputFile out(path.string());
    io::CsvWriter w(out, sim::log_header());
    for (const auto& t : r.ticks) sim::write_log_row(w, t);
    w.flush();
    out.commit();
  }
  return test::read_file(path);
}

// The first run with a push that stepped and has sensor noise: a log with every column busy.
const SimRun& busy_run() {
  for (const SimRun& r : sim_runs())
    if (r.res.replans > 0) return r;
  return sim_runs().front();
}

TEST(LogProperties, SimulatedCsvRoundTripsEveryNumericCellExactly) {
  const SimRun& r = busy_run();
  test::TempDir dir;
  const std::string csv = sim_csv(r, dir / "log.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), sim::log_header());
  const std::vector<std::string> cols = numeric_columns();
  ASSERT_EQ(cols.size(), tick_row(r.ticks.front()).size()) << "tick_row out of step with log_header()";
  // Every numeric column through the reader: mapped onto the non-time signals, 38 at a time.
  const int per_map = fit::kSignalCount - 1;
  for (std::size_t first = 1; first < cols.size(); first += std::size_t(per_map)) {
    fit::LogMap map;
    map.columns[0] = fit::ColumnSpec{"t_s", 1.0};
    std::vector<std::size_t> which;
    for (std::size_t c = first; c < cols.size() && which.size() < std::size_t(per_map); ++c) {
      map.columns[1 + which.size()] = fit::ColumnSpec{cols[c], 1.0};
      which.push_back(c);
    }
    const fit::Log log = fit::parse_log(csv, "log.csv", map);
    ASSERT_EQ(log.rows, r.ticks.size());
    for (std::size_t k = 0; k < r.ticks.size(); ++k) {
      const auto row = tick_row(r.ticks[k]);
      ASSERT_TRUE(same_bits(log.t(k), row[0])) << "row " << k;
      for (std::size_t i = 0; i < which.size(); ++i)
        ASSERT_TRUE(same_bits(log.data[1 + i][k], row[which[i]]))
            << "row " << k << " column " << cols[which[i]] << ": " << log.data[1 + i][k] << " vs " << row[which[i]];
    }
  }
  // The canonical signals, read from the file with the gait-sim map, equal the in-memory log.
  fit::ReadOptions ro;
  ro.sidecar = false;
  const fit::Log from_file = fit::read_log((dir / "log.csv").string(), ro);
  const fit::Log in_memory = fit::log_from_ticks(r.ticks, test_robot(), short_walk());
  const fit::Log again = fit::parse_log(fit::log_to_csv(in_memory), "again.csv", fit::gait_sim_map());
  for (int s = 0; s < fit::kSignalCount; ++s) {
    const auto sig = static_cast<fit::Sig>(s);
    EXPECT_TRUE(from_file.usable(sig)) << fit::signal_info(sig).name;
    EXPECT_TRUE(same_bits(from_file[sig], in_memory[sig])) << fit::signal_info(sig).name;
    EXPECT_TRUE(same_bits(again[sig], in_memory[sig])) << fit::signal_info(sig).name;
  }
}

std::vector<std::string> split(const std::string& s, char sep) {
  std::vector<std::string> out;
  std::size_t a = 0;
  for (std::size_t b; (b = s.find(sep, a)) != std::string::npos; a = b + 1) out.push_back(s.substr(a, b - a));
  out.push_back(s.substr(a));
  return out;
}

std::string join(const std::vector<std::string>& v, char sep) {
  std::string s;
  for (std::size_t i = 0; i < v.size(); ++i) s += (i ? std::string(1, sep) : "") + v[i];
  return s;
}

bool contains(const std::string& s, const std::string& part) { return s.find(part) != std::string::npos; }

TEST(LogProperties, CorruptCellIsAnInputErrorNamingRowAndColumn) {
  const SimRun& r = busy_run();
  test::TempDir dir;
  std::vector<std::string> lines = split(sim_csv(r, dir / "log.csv"), '\n');
  lines.resize(1 + 300);  // header + 300 data rows
  const std::vector<std::string> header = split(lines[0], ',');
  const fit::LogMap map = fit::gait_sim_map();
  const std::vector<std::string> bad = {"abc", "1.2.3", "--1", "0x1p3", "", "nan", "NaN", "-nan",
                                        "inf", "-inf", "infinity", "1e999"};
  std::mt19937 rng(7600);
  for (int trial = 0; trial < 36; ++trial) {
    const int sig = trial % 6 == 0 ? 0 : 1 + int(rng() % (fit::kSignalCount - 1));  // time now and then
    const std::string col = map.columns[std::size_t(sig)]->column;
    const std::size_t ci = std::size_t(std::find(header.begin(), header.end(), col) - header.begin());
    ASSERT_LT(ci, header.size()) << col;
    const std::size_t row = rng() % 300, line = row + 2;
    const int kind = int(rng() % (bad.size() + 2));  // a bad text, a missing or an extra cell
    std::vector<std::string> cells = split(lines[row + 1], ',');
    std::string what;
    if (kind < int(bad.size())) cells[ci] = what = bad[std::size_t(kind)];
    else if (kind == int(bad.size())) cells.erase(cells.begin() + std::ptrdiff_t(ci)), what = "missing cell";
    else cells.insert(cells.begin() + std::ptrdiff_t(ci), "0.5"), what = "extra cell";
    std::vector<std::string> text = lines;
    text[row + 1] = join(cells, ',');
    SCOPED_TRACE("column " + col + ", data row " + std::to_string(row + 1) + ": " + what);
    const std::string where = "line " + std::to_string(line) + " (data row " + std::to_string(row + 1) + ")";
    std::string message;
    try {
      const fit::Log log = fit::parse_log(join(text, '\n'), "log.csv", map);
      ASSERT_LT(kind, int(bad.size())) << "a row with the wrong number of fields was accepted";
      ASSERT_NE(sig, 0) << "a bad time was accepted";
      EXPECT_FALSE(log.usable(static_cast<fit::Sig>(sig)));
      for (int s = 0; s < fit::kSignalCount; ++s)
        if (s != sig) EXPECT_TRUE(log.usable(static_cast<fit::Sig>(s))) << "the error spread to signal " << s;
      log.require(static_cast<fit::Sig>(sig), "the test");
      ADD_FAILURE() << "require() accepted a corrupt column";
      continue;
    } catch (const InputError& e) {
      message = e.what();
    }
    EXPECT_TRUE(contains(message, "log.csv: " + where)) << message;
    if (kind < int(bad.size())) {
      EXPECT_TRUE(contains(message, "column '" + col + "'")) << message;
      EXPECT_TRUE(contains(message, "not a finite number: '" + what + "'")) << message;
    } else {
      EXPECT_TRUE(contains(message, "fields as in the header")) << message;
    }
  }
  // A column missing from the header: named when a problem needs it.
  for (int trial = 0; trial < 4; ++trial) {
    const int sig = 1 + int(rng() % (fit::kSignalCount - 1));
    const std::string col = map.columns[std::size_t(sig)]->column;
    std::vector<std::string> renamed = header, text = lines;
    *std::find(renamed.begin(), renamed.end(), col) += "_renamed";
    text[0] = join(renamed, ',');
    const fit::Log log = fit::parse_log(join(text, '\n'), "log.csv", map);
    EXPECT_FALSE(log.has(static_cast<fit::Sig>(sig))) << col;
    try {
      log.require(static_cast<fit::Sig>(sig), "the test");
      ADD_FAILURE() << "missing column " << col << " accepted";
    } catch (const InputError& e) {
      EXPECT_TRUE(contains(e.what(), "column '" + col + "'") && contains(e.what(), "missing")) << e.what();
    }
  }
}

}  // namespace

// Honest outcomes (issue 25): with the step limits, the reactive steps never produce an
// infeasible walk on either plant, and a recovered run's executed walk passes an
// independent feasibility check; without them (the paper's QP) lateral pushes make the
// reactive step cross the stance foot, and those runs are infeasible, never recovered.
TEST(SimProperties, RecoveredRunsHaveFeasibleWalks) {
  std::mt19937 rng(2501);
  std::uniform_real_distribution<double> u(0, 1);
  const plan::Footsteps walk = plan::load_footsteps((test::source_dir() / "data/plans/straight.json").string());
  const double t_ref = sim::reference_onset(plan::plan_analytic(walk), 3);
  const sim::FeasibilityOptions check = sim::feasibility_options(&test_robot(), "robot.json", std::nullopt);
  int recovered = 0, infeasible_without = 0, mujoco_runs = 0;
  for (int k = 0; k < 24; ++k) {
    sim::SimConfig cfg;
    cfg.strategy = std::array{sim::Strategy::Combined, sim::Strategy::Step, sim::Strategy::Timing}[k % 3];
    const double impulse = 3 + 50 * u(rng), onset = t_ref + 0.05 + 0.7 * u(rng);
    const double dir = (u(rng) < 0.7 ? (u(rng) < 0.5 ? 90.0 : 270.0) + 40 * (u(rng) - 0.5) : 360 * u(rng)) * kPi / 180;
    const auto push = sim::SimPush::with_impulse(impulse, onset, 0.1, dir, sim::Profile::Rectangle);
    std::ostringstream name;
    name << sim::to_string(cfg.strategy) << ", " << impulse << " N s at " << onset << " s, " << dir * 180 / kPi << " deg";
    SCOPED_TRACE(name.str());
    const bool on_mujoco = k % 8 == 0;  // a few on the multibody plant (a second each)
    sim::PlantChoice plant;
    if (on_mujoco) plant.name = "mujoco", plant.model = (test::source_dir() / "data/robots/hrp2class.xml").string(), ++mujoco_runs;
    const auto run = [&](const sim::SimConfig& c) {
      sim::ClosedLoop loop(walk, test_robot(), c);
      const auto body = sim::make_plant(plant, test_robot(), walk, c.dt, c.sensors, 0.0);
      return loop.run(*body, push);
    };
    const sim::SimResult res = run(cfg);
    EXPECT_NE(res.outcome, sim::Outcome::Infeasible) << res.step_violations.front().message;
    const sim::Feasibility f = sim::check_feasibility(res.final_walk, nullptr, check);
    if (res.recovered) {
      ++recovered;
      EXPECT_TRUE(f.feasible()) << f.violations.front().message;
    }
    if (on_mujoco) continue;
    sim::SimConfig paper = cfg;
    paper.step_limits = false;
    const sim::SimResult loose = run(paper);
    const bool feasible = sim::check_feasibility(loose.final_walk, nullptr, check).feasible();
    EXPECT_EQ(loose.outcome == sim::Outcome::Infeasible, !feasible);
    if (!feasible) {
      ++infeasible_without;
      EXPECT_FALSE(loose.recovered);
    }
  }
  EXPECT_GT(recovered, 3);
  EXPECT_GT(infeasible_without, 2) << "the paper's QP should cross the stance foot on some of these pushes";
  EXPECT_EQ(mujoco_runs, 3);
}
