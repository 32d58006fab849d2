// gait-react as users run it: the three modes and one test per class of bad input.
#include <gtest/gtest.h>

#include "gaitkit/plan/plan_io.h"
#include "support/plans.h"
#include "support/test_support.h"

using namespace gaitkit;

namespace {
std::string react_tool() { return test::tool("gait-react").string(); }

io::Json single_doc() {
  io::Json j = test::walk_json(5, "single");
  j["start"]["com"] = {{"x", {0.0, 0.35}}, {"y", {0.02, 0.05}}};
  return j;
}

struct Outcome {
  int code;
  std::string err;
  bool left_output;
};

Outcome run_in(const std::string& doc, const std::string& args) {
  test::TempDir tmp;
  test::write_file(tmp / "walk.json", doc);
  const auto r = test::run("cd " + tmp.path().string() + " && " + react_tool() + " walk.json " + args +
                           " -o out.json --trajectory traj.csv");
  return {r.exit_code, r.err, std::filesystem::exists(tmp / "out.json") || std::filesystem::exists(tmp / "traj.csv")};
}
}  // namespace

TEST(GaitReactCli, QpModeWritesMovedStepsReactionAndTrajectory) {
  test::TempDir tmp;
  test::write_file(tmp / "s.json", single_doc().dump());
  const auto r = test::run(react_tool() + " " + (tmp / "s.json").string() + " --weights 1,2,3,4 -o " +
                           (tmp / "o.json").string() + " --trajectory " + (tmp / "t.csv").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto doc = io::load_document((tmp / "o.json").string(), "footsteps");
  const auto& rx = doc.root["reaction"]["axes"]["x"];
  EXPECT_EQ(rx["position"].size(), 4u);
  EXPECT_LE(std::abs(rx["terminal_residual"][0].get<double>()), 1e-9);
  EXPECT_EQ(doc.root["steps"][1]["position"][0].get<double>(), rx["position"][0].get<double>());
  const std::string csv = test::read_file(tmp / "t.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), plan::kTrajectoryHeader);
}

TEST(GaitReactCli, ImmediateModificationBothMethods) {
  for (const char* method : {"analytic", "preview"}) {
    const auto o = run_in(test::walk_json(8, "rest").dump(), std::string("--at 2.5 --change 4:x=0.65,y=0.12 --method ") + method);
    EXPECT_EQ(o.code, 0) << method << ": " << o.err;
  }
}

TEST(GaitReactCli, BadInputExitCodesAndMessages) {
  const std::string rest = test::walk_json(8, "rest").dump();
  struct Case {
    std::string doc, args;
    int code;
    std::string message;
  };
  const std::vector<Case> cases = {
      {R"({"schema":"gaitkit.plan/1"})", "", 2, "walk.json: /schema: expected \"gaitkit.footsteps/1\", got \"gaitkit.plan/1\""},
      {rest, "--at 2.5 --change 12:x=0.5", 2, "--change: step 12 does not exist (the walk has 8 steps, 0..7)"},
      {rest, "--at 2.5 --change 4:q=0.5", 2, "--change '4:q=0.5': unknown key 'q'"},
      {rest, "--at 99 --change 4:x=0.5", 2, "--at 99: outside the walk [0, 6.9)"},
      {rest, "--at 4.0 --change 2:x=0.5", 2, "--at 4: the change moves a ZMP point of segment"},
      {rest, "", 2, "walk.json: /start/phase: foot placement needs a \"single\" or \"double\" start"},
      {test::walk_json(2, "single").dump(), "", 3, "gait-react: numerical failure: foot-placement QP needs at least two free steps, got 1"},
      {single_doc().dump(), "--weights 1,-2,1,1", 2, "--weights: weights must be positive"},
      {single_doc().dump(), "--weights 1,2", 2, "--weights: expected 4 weights (one per free step), got 2"},
      {single_doc().dump(), "--max-deviation 0.00001", 3, "gait-react: numerical failure: infeasible bounds"},
      {rest, "--at 2.5 --push missing.json", 2, "missing.json: cannot open file"},
  };
  for (const auto& c : cases) {
    const auto o = run_in(c.doc, c.args);
    EXPECT_EQ(o.code, c.code) << c.args << ": " << o.err;
    EXPECT_EQ(o.err.rfind(c.message, 0), 0u) << c.args << ": got '" << o.err << "'";
    EXPECT_FALSE(o.left_output) << c.args;
  }
}
