// Golden data: jrl-walkgen's ShortWalk reference output (Morisawa 2007 analytic solver,
// reference [9]) read from ../shared/reference/jrl-walkgen-shortwalk/ (never copied here).
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "gaitkit/plan/plan.h"
#include "support/plans.h"
#include "support/test_support.h"

using namespace gaitkit;

namespace {

// The scenario established in the reference's README: g = 9.86, z_c = 0.7116911,
// Tss = 0.78, Tds = 0.02, rests of 3 Tss, P0 = (0.03160551, 0).
io::Json shortwalk_json() {
  const double feet[8][2] = {{0, 0.09}, {0, -0.09}, {0.2, 0.1}, {0.4, -0.09},
                             {0.6, 0.1}, {0.8, -0.09}, {1.0, 0.1}, {1.0, -0.09}};
  io::Json steps = io::Json::array();
  for (int i = 0; i < 8; ++i)
    steps.push_back({{"side", i % 2 ? "right" : "left"}, {"position", {feet[i][0], feet[i][1], 0.0}}});
  return {{"schema", "gaitkit.footsteps/1"},
          {"gravity", 9.86},
          {"com_height", 0.7116911},
          {"timing", {{"single_support", 0.78}, {"double_support", 0.02}, {"rest_start", 2.34}, {"rest_end", 2.34}}},
          {"start", {{"phase", "rest"}, {"zmp", {0.03160551, 0.0}}}},
          {"steps", steps}};
}

void check_against_golden(const plan::Plan& p) {
  const auto path = test::shared_dir() / "reference" / "jrl-walkgen-shortwalk" / "shortwalk.dat";
  std::ifstream in(path);
  ASSERT_TRUE(in) << "cannot open " << path;
  std::string line;
  int rows = 0;
  double worst = 0;
  int worst_row = -1, worst_col = -1;
  const double tss = 0.78;
  while (std::getline(in, line)) {
    std::istringstream ls(line);
    std::vector<double> c;
    double v;
    while (ls >> v) c.push_back(v);
    if (c.empty()) continue;
    ASSERT_EQ(c.size(), 38u) << "row " << rows + 1;
    ++rows;
    // Row k (1-based) is at analytic time 2 Tss + (k-1) 0.005 from the start of interval 0.
    const double t = 2 * tss + (rows - 1) * 0.005;
    const auto s = p.at(t);
    const double got[6] = {s.axis[0].x, s.axis[1].x, s.axis[0].v, s.axis[1].v, s.axis[0].p, s.axis[1].p};
    const int col[6] = {2, 3, 6, 7, 9, 10};  // COG x y, COG velocity x y, ZMP x y
    for (int k = 0; k < 6; ++k) {
      const double e = std::abs(got[k] - c[col[k] - 1]);
      if (e > worst) {
        worst = e;
        worst_row = rows;
        worst_col = col[k];
      }
    }
    EXPECT_NEAR(s.com_z, c[3], 1e-7);
  }
  EXPECT_EQ(rows, 1588);
  std::printf("ShortWalk max abs error %.3g (row %d, column %d)\n", worst, worst_row, worst_col);
  EXPECT_LE(worst, 2e-7) << "worst at row " << worst_row << ", column " << worst_col;
  ::testing::Test::RecordProperty("max_abs_error", std::to_string(worst));
}

}  // namespace

TEST(ShortWalkGolden, AnalyticPlanReproducesJrlWalkgen) {
  GAITKIT_REQUIRE_SHARED();
  const auto f = test::footsteps(shortwalk_json());
  EXPECT_EQ(plan::layout(f).size(), 15u);
  check_against_golden(plan::plan_analytic(f));
}

TEST(ShortWalkGolden, DataPlanIsTheSameScenario) {
  GAITKIT_REQUIRE_SHARED();
  const auto path = test::source_dir() / "data" / "plans" / "shortwalk.json";
  if (!std::filesystem::exists(path)) GTEST_FAIL() << path << " missing";
  check_against_golden(plan::plan_analytic(plan::load_footsteps(path.string())));
}
