// Preview control (Kajita et al. 2003; Katayama et al. 1985), plan/preview.h.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "gaitkit/io/error.h"
#include "gaitkit/io/json.h"
#include "gaitkit/io/output.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/layout.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/plan/plan_io.h"
#include "gaitkit/plan/preview.h"
#include "gaitkit/plan/sampler.h"
#include "support/test_support.h"

namespace gp = gaitkit::plan;

namespace {

double rel_err(double got, double want) { return std::abs(got - want) / std::abs(want); }

/// The jrl-walkgen test case (TestRiccatiEquation, T = 0.005, z_c = 0.814, g = 9.8).
gp::PreviewParams jrl_params() {
  gp::PreviewParams p;
  p.dt = 0.005;
  p.com_height = 0.814;
  p.gravity = 9.8;
  p.q = 1.0;
  p.r = 1e-6;
  p.horizon = 1.6;
  return p;
}

/// The augmented (servo) system [p; dX], built here independently of the library.
struct Servo {
  Eigen::Matrix4d A = Eigen::Matrix4d::Zero();
  Eigen::Vector4d B = Eigen::Vector4d::Zero();
};
Servo servo(const gp::PreviewParams& p) {
  const double T = p.dt;
  Eigen::Matrix3d A;
  A << 1, T, T * T / 2, 0, 1, T, 0, 0, 1;
  const Eigen::Vector3d B(T * T * T / 6, T * T / 2, T);
  const Eigen::RowVector3d C(1, 0, -p.com_height / p.gravity);
  Servo s;
  s.A(0, 0) = 1;
  s.A.block<1, 3>(0, 1) = C * A;
  s.A.block<3, 3>(1, 1) = A;
  s.B(0) = C * B;
  s.B.tail<3>() = B;
  return s;
}

const char* kRestPlan = R"({"schema":"gaitkit.footsteps/1","gravity":9.81,"com_height":0.8,
  "timing":{"single_support":0.7,"double_support":0.1,"rest_start":1.5,"rest_end":1.5},
  "start":{"phase":"rest"},
  "steps":[{"side":"left","position":[0,0.09,0]},{"side":"right","position":[0,-0.09,0]},
           {"side":"left","position":[0.2,0.09,0]},{"side":"right","position":[0.4,-0.09,0]},
           {"side":"left","position":[0.4,0.09,0]}]})";

gp::Footsteps footsteps(const std::string& text) {
  return gp::footsteps_from_document(gaitkit::io::parse_document(text, "test.json", "footsteps"));
}

/// The rest plan with every foot moved by (dx, dy).
std::string shifted_rest_plan(double dx, double dy) {
  gaitkit::io::Json j = gaitkit::io::Json::parse(kRestPlan);
  for (auto& s : j["steps"]) {
    s["position"][0] = s["position"][0].get<double>() + dx;
    s["position"][1] = s["position"][1].get<double>() + dy;
  }
  return j.dump();
}

/// Rows of a trajectory CSV (header skipped); column 1 (phase) kept as text.
struct Row {
  double t;
  std::string phase;
  std::vector<double> v;  // com_x, com_y, com_z, vx, vy, ax, ay, zmp_x, zmp_y
};
std::vector<Row> read_csv(const std::filesystem::path& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, gp::kTrajectoryHeader);
  std::vector<Row> rows;
  while (std::getline(in, line)) {
    std::stringstream ss(line);
    std::string cell;
    Row r;
    std::getline(ss, cell, ',');
    r.t = std::stod(cell);
    std::getline(ss, r.phase, ',');
    while (std::getline(ss, cell, ',')) r.v.push_back(std::stod(cell));
    EXPECT_EQ(r.v.size(), 9u) << line;
    rows.push_back(std::move(r));
  }
  return rows;
}

std::vector<Row> preview_csv(const gp::Footsteps& f, double dt, const gaitkit::test::TempDir& dir,
                             const std::string& name) {
  const gp::Plan plan = gp::plan_analytic(f);
  {
    gaitkit::io::OutputFile out((dir / name).string());
    gp::write_preview_trajectory_csv(f, plan, dt, out);
    out.commit();
  }
  return read_csv(dir / name);
}

}  // namespace

// --- gains -------------------------------------------------------------------------

// jrl-walkgen, tests/TestRiccatiEquationWeightsWithoutInitialPose.datref.cmake (Ks, Kx and
// F(1..4) re-derived at 40 digits; F(6), F(100), F(320) as printed there, 6 digits):
// F(j) on p_ref(k+j) in the "plus" convention
// u = -Ks sum e - Kx X + sum F(j) p_ref(k+j), so F(j) = -gp(j-1); the differences
// F(j) - F(j+1) = -gd(j-1) are the gains of the incremental law (see preview.cpp).
TEST(PreviewGains, ReproducePublishedFigures) {
  const gp::PreviewGains g = gp::preview_gains(jrl_params());
  ASSERT_EQ(g.gp.size(), 320);
  ASSERT_EQ(g.gd.size(), 320);
  EXPECT_LT(rel_err(g.gi, 618.556), 1e-3) << g.gi;
  EXPECT_LT(rel_err(g.gx(0), 72738.07), 1e-3) << g.gx;
  EXPECT_LT(rel_err(g.gx(1), 21565.61), 1e-3) << g.gx;
  EXPECT_LT(rel_err(g.gx(2), 177.089), 1e-3) << g.gx;

  const double F[] = {618.556, 777.45, 952.24, 1082.22};  // F(1..4), on p_ref(k+1..k+4)
  for (int j = 0; j < 4; ++j) EXPECT_LT(rel_err(-g.gp(j), F[j]), 1e-3) << "j = " << j + 1 << ": " << g.gp(j);
  const double D[] = {-158.893, -174.790, -129.983};  // F(j) - F(j+1), j = 1..3
  for (int j = 0; j < 3; ++j) EXPECT_LT(rel_err(-g.gd(j), D[j]), 1e-3) << "j = " << j + 1 << ": " << g.gd(j);
  // Further along the same published table: the peak F(6) and F(100).
  EXPECT_LT(rel_err(-g.gp(5), 1181.2), 1e-3) << g.gp(5);
  EXPECT_LT(rel_err(-g.gp(99), 229.159), 1e-3) << g.gp(99);
}

// Truncated at N like Kajita's and jrl-walkgen's: gp(j-1) = G_p(j) = -Bt'(Ac')^{j-1} P I1 / s
// recomputed here term by term up to j = N, where -G_p(320) = F(320) = 5.04108 of the
// published table. Summed to infinity, G_x(1) + sum G_p(j) = 0 (the level of the
// cumulative law vanishes at rest); the truncation leaves the tail, 288 here.
TEST(PreviewGains, TruncatedAtTheHorizon) {
  const gp::PreviewParams prm = jrl_params();
  const gp::PreviewGains g = gp::preview_gains(prm);
  const Servo s = servo(prm);
  const Eigen::Matrix4d& P = g.riccati;
  const double den = prm.r + s.B.dot(P * s.B);
  Eigen::RowVector4d K;
  K << g.gi, g.gx;
  const Eigen::Matrix4d AcT = (s.A - s.B * K).transpose();
  Eigen::Vector4d v = P.col(0);
  double all = 0, tail = 0;
  for (int j = 1; j <= 200000; ++j) {
    const double gj = -s.B.dot(v) / den;
    if (j <= 320) ASSERT_NEAR(g.gp(j - 1), gj, 1e-9 * std::abs(gj)) << j;
    if (j > 320) tail += gj;
    all += gj;
    v = AcT * v;
  }
  EXPECT_LT(rel_err(-g.gp(319), 5.04108), 1e-3) << g.gp(319);
  EXPECT_NEAR(g.gx(0) + all, 0.0, 1e-9 * g.gx(0));
  EXPECT_NEAR(g.gx(0) + g.gp.sum(), -tail, 1e-9 * g.gx(0));
  EXPECT_LT(rel_err(-tail, 288.05), 1e-3) << tail;
}

TEST(PreviewGains, FormsAreConsistent) {
  const gp::PreviewGains g = gp::preview_gains(jrl_params());
  // G_p(1) = -G_i: the gain on p_ref(k+1) equals the integral gain.
  EXPECT_NEAR(g.gp(0), -g.gi, 1e-9 * g.gi);
  // G_d(j) = G_p(j) - G_p(j+1), computed by two independent recursions.
  const double scale = g.gp.cwiseAbs().maxCoeff();
  for (int j = 0; j + 1 < g.gp.size(); ++j) ASSERT_NEAR(g.gd(j), g.gp(j) - g.gp(j + 1), 1e-9 * scale) << j;
  // The preview gains decay over the horizon (1.6 s is long enough).
  EXPECT_LT(std::abs(g.gp(g.gp.size() - 1)), 0.01 * scale);
}

TEST(PreviewGains, RiccatiResidualIsZero) {
  for (double dt : {0.005, 0.001, 0.01}) {
    gp::PreviewParams prm = jrl_params();
    prm.dt = dt;
    const gp::PreviewGains g = gp::preview_gains(prm);
    const Servo s = servo(prm);
    const Eigen::Matrix4d& P = g.riccati;
    Eigen::Matrix4d Q = Eigen::Matrix4d::Zero();
    Q(0, 0) = prm.q;
    const double den = prm.r + s.B.dot(P * s.B);
    const Eigen::RowVector4d BPA = s.B.transpose() * P * s.A;
    const Eigen::Matrix4d res = s.A.transpose() * P * s.A - BPA.transpose() * BPA / den + Q - P;
    EXPECT_LT(res.norm(), 1e-11 * P.norm()) << "dt = " << dt << "\n" << res;
    EXPECT_LT((P - P.transpose()).norm(), 1e-14 * P.norm());
    // Positive semidefinite (the value function of the LQ problem).
    const Eigen::Vector4d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d>(P).eigenvalues();
    EXPECT_GT(ev.minCoeff(), -1e-12 * P.norm()) << ev.transpose();
    // The gains are those of P: K = Bt' P At / (R + Bt' P Bt).
    const Eigen::RowVector4d K = BPA / den;
    EXPECT_NEAR(g.gi, K(0), 1e-12 * std::abs(K(0)));
    for (int i = 0; i < 3; ++i) EXPECT_NEAR(g.gx(i), K(i + 1), 1e-12 * std::abs(K(i + 1)));
    EXPECT_EQ(g.gp.size(), std::lround(prm.horizon / dt));
  }
}

TEST(PreviewGains, ClosedLoopIsStable) {
  for (double dt : {0.005, 0.001}) {
    gp::PreviewParams prm = jrl_params();
    prm.dt = dt;
    const gp::PreviewGains g = gp::preview_gains(prm);
    const Servo s = servo(prm);
    Eigen::RowVector4d K;
    K << g.gi, g.gx;
    const Eigen::Matrix4d Ac = s.A - s.B * K;
    const Eigen::Vector4cd ev = Ac.eigenvalues();
    for (int i = 0; i < 4; ++i) EXPECT_LT(std::abs(ev(i)), 1.0) << "dt = " << dt << ": " << ev.transpose();
    // ... while the open loop is not asymptotically stable (eigenvalues at 1).
    EXPECT_NEAR(s.A.eigenvalues().cwiseAbs().maxCoeff(), 1.0, 1e-6);
  }
}

TEST(PreviewGains, RejectsBadParameters) {
  gp::PreviewParams p = jrl_params();
  p.r = 0;
  EXPECT_THROW(gp::preview_gains(p), gaitkit::InputError);
  p = jrl_params();
  p.dt = -1;
  EXPECT_THROW(gp::preview_gains(p), gaitkit::InputError);
}

// --- reference ---------------------------------------------------------------------

TEST(PreviewReference, SingleSupportHoldsTheFootZmp) {
  const gp::Footsteps f = footsteps(kRestPlan);
  const double dt = 0.005;
  const std::size_t extra = 7;
  const auto ref = gp::reference_zmp_samples(f, dt, extra);
  const std::vector<gp::SegmentSpec> specs = gp::layout(f);
  double total = 0;
  for (const auto& s : specs) total += s.duration;
  const std::size_t grid = std::size_t(std::lround(total / dt)) + 1;  // total on the grid here
  ASSERT_EQ(ref[0].size(), grid + extra);
  ASSERT_EQ(ref[1].size(), grid + extra);

  double t0 = 0;
  int ss_samples = 0;
  for (const auto& s : specs) {
    for (std::size_t k = 0; k < grid; ++k) {
      const double t = double(k) * dt;
      if (t < t0 || t > t0 + s.duration) continue;
      const double tau = t - t0;
      for (int a = 0; a < 2; ++a) ASSERT_NEAR(ref[a][k], s.zmp[a](tau), 1e-12) << k;
      if (s.phase == gp::Phase::SS) {
        const Eigen::Vector3d foot = gp::foot_zmp(f, std::size_t(s.step), true);  // zmp_ini = zmp_end = 0
        for (int a = 0; a < 2; ++a) ASSERT_NEAR(ref[a][k], foot(a), 1e-12) << "t = " << t;
        ++ss_samples;
      }
    }
    t0 += s.duration;
  }
  EXPECT_GT(ss_samples, 300);  // three SS phases of 0.7 s
  // The rest phases: the midpoints of the first and of the last two feet, then held.
  EXPECT_NEAR(ref[0][0], 0.0, 1e-15);
  EXPECT_NEAR(ref[1][0], 0.0, 1e-15);
  for (std::size_t k = grid - 1; k < grid + extra; ++k) {
    EXPECT_NEAR(ref[0][k], 0.4, 1e-12);
    EXPECT_NEAR(ref[1][k], 0.0, 1e-12);
  }
}

// --- controller --------------------------------------------------------------------

TEST(PreviewController, TracksTheReferenceOfARestPlan) {
  const gp::Footsteps f = footsteps(kRestPlan);
  gp::PreviewParams prm;
  prm.dt = 0.005;
  prm.com_height = 0.8;
  prm.gravity = 9.81;
  const gp::PreviewController proto(prm, gp::preview_gains(prm));
  gp::PreviewController ctl = proto;
  const std::size_t n = std::size_t(ctl.horizon_samples());
  const auto ref = gp::reference_zmp_samples(f, prm.dt, n + 1);
  const std::size_t count = ref[0].size() - n - 1;
  for (int a = 0; a < 2; ++a) ctl.set_state(a, Eigen::Vector3d(ref[a][0], 0, 0));
  double err = 0;
  for (std::size_t k = 0; k < count; ++k) {
    const auto p = ctl.step([&](int a, int j) { return ref[a][k + std::size_t(j)]; });
    for (int a = 0; a < 2; ++a) err = std::max(err, std::abs(p[a] - ref[a][k]));
  }
  EXPECT_LE(err, 0.01);
  EXPECT_GT(err, 1e-5);  // it is a tracking controller, not an exact inverse
  // At the end: at rest over the final ZMP (0.4, 0).
  const Eigen::Vector3d x = ctl.state(0), y = ctl.state(1);
  EXPECT_NEAR(x(0), 0.4, 2e-3);
  EXPECT_NEAR(y(0), 0.0, 2e-3);
  EXPECT_NEAR(x(1), 0.0, 5e-3);
  EXPECT_NEAR(y(1), 0.0, 5e-3);
}

TEST(PreviewController, StepAppliesTheKajitaLaw) {
  // One step by hand: u = -G_i (p - p_ref(k)) - G_x X - sum G_p(j) p_ref(k+j).
  gp::PreviewParams prm = jrl_params();
  const gp::PreviewGains g = gp::preview_gains(prm);
  gp::PreviewController ctl(prm, g);
  const Eigen::Vector3d X0(0.01, 0.2, -0.3);
  ctl.set_state(0, X0);
  ctl.set_state(1, Eigen::Vector3d::Zero());
  auto ref = [](int a, int j) { return a == 0 ? 0.05 + 0.001 * j : 0.0; };
  const auto zmp = ctl.step(ref);
  const double T = prm.dt, p = X0(0) - prm.com_height / prm.gravity * X0(2);
  EXPECT_NEAR(zmp[0], p, 1e-15);
  double u = -g.gi * (p - ref(0, 0)) - g.gx * X0;
  for (int j = 1; j <= ctl.horizon_samples(); ++j) u -= g.gp(j - 1) * ref(0, j);
  Eigen::Matrix3d A;
  A << 1, T, T * T / 2, 0, 1, T, 0, 0, 1;
  const Eigen::Vector3d want = A * X0 + Eigen::Vector3d(T * T * T / 6, T * T / 2, T) * u;
  EXPECT_LT((ctl.state(0) - want).norm(), 1e-12 * want.norm());
  EXPECT_EQ(ctl.state(1).norm(), 0.0);
}

// --- gait-plan --method preview ----------------------------------------------------

TEST(PreviewTrajectory, AgreesWithTheAnalyticPlan) {
  const gp::Footsteps f = footsteps(kRestPlan);
  const gp::Plan plan = gp::plan_analytic(f);
  gaitkit::test::TempDir dir;
  for (double dt : {0.005, 0.003}) {  // 0.003: the final time is off the grid
    const std::vector<Row> rows = preview_csv(f, dt, dir, "preview.csv");
    gp::Sampler sampler(plan, dt);
    ASSERT_EQ(rows.size(), sampler.size()) << "dt = " << dt;
    gp::PlanState s;
    double zmp_err = 0, com_err = 0;
    for (const Row& r : rows) {
      ASSERT_TRUE(sampler.next(s));
      ASSERT_NEAR(r.t, s.t, 1e-12);
      ASSERT_EQ(r.phase, gp::to_string(s.phase)) << r.t;
      ASSERT_NEAR(r.v[2], s.com_z, 1e-12);
      for (int a = 0; a < 2; ++a) {
        zmp_err = std::max(zmp_err, std::abs(r.v[7 + a] - s.axis[a].p));
        com_err = std::max(com_err, std::abs(r.v[a] - s.axis[a].x));
      }
      // The cart table: p = x - z_c / g xddot.
      for (int a = 0; a < 2; ++a) ASSERT_NEAR(r.v[7 + a], r.v[a] - 0.8 / 9.81 * r.v[5 + a], 1e-12);
    }
    EXPECT_LE(zmp_err, 0.01) << "dt = " << dt;
    EXPECT_LE(com_err, 0.01) << "dt = " << dt;
    // Ends at rest over the final point (0.4, 0).
    const Row& last = rows.back();
    EXPECT_NEAR(last.t, plan.t_end(), 1e-12);
    EXPECT_NEAR(last.v[0], 0.4, 2e-3);
    EXPECT_NEAR(last.v[1], 0.0, 2e-3);
    EXPECT_NEAR(last.v[3], 0.0, 5e-3);
    EXPECT_NEAR(last.v[4], 0.0, 5e-3);
  }
}

TEST(PreviewTrajectory, IsTranslationInvariant) {
  // Moving every foot moves the trajectory by the same amount: the cart starts in the
  // controller's equilibrium wherever the first ZMP is.
  gaitkit::test::TempDir dir;
  const std::vector<Row> a = preview_csv(footsteps(kRestPlan), 0.005, dir, "a.csv");
  const std::vector<Row> b = preview_csv(footsteps(shifted_rest_plan(3.0, -1.5)), 0.005, dir, "b.csv");
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t k = 0; k < a.size(); ++k) {
    ASSERT_NEAR(b[k].v[0] - a[k].v[0], 3.0, 1e-9) << k;
    ASSERT_NEAR(b[k].v[1] - a[k].v[1], -1.5, 1e-9) << k;
    ASSERT_NEAR(b[k].v[7] - a[k].v[7], 3.0, 1e-9) << k;
    ASSERT_NEAR(b[k].v[8] - a[k].v[8], -1.5, 1e-9) << k;
    for (int c : {3, 4, 5, 6}) ASSERT_NEAR(b[k].v[c], a[k].v[c], 1e-7) << k;
  }
}

TEST(PreviewTrajectory, NeedsARestPlan) {
  gaitkit::io::Json j = gaitkit::io::Json::parse(kRestPlan);
  j["start"]["phase"] = "double";
  const gp::Footsteps f = footsteps(j.dump());
  const gp::Plan plan = gp::plan_analytic(f);
  gaitkit::test::TempDir dir;
  gaitkit::io::OutputFile out((dir / "x.csv").string());
  try {
    gp::write_preview_trajectory_csv(f, plan, 0.005, out);
    FAIL() << "expected InputError";
  } catch (const gaitkit::InputError& e) {
    EXPECT_EQ(std::string(e.what()), "test.json: /start/phase: preview control needs a \"rest\" plan");
  }
}
