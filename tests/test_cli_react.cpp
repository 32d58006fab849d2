// gait-react as users run it: the three modes and one test per class of bad input.
#include <gtest/gtest.h>

#include "gaitkit/io/text.h"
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

io::Json qp_doc(const std::vector<double>& weights) {
  io::Json j = single_doc();
  j["qp"] = {{"weights", weights}};
  return j;
}

std::string push_file() { return (test::source_dir() / "data/pushes/estimated.json").string(); }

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

// Blocks gaitkit does not interpret round-trip through every mode: a user's block, a
// step's own key, "qp" as written (integers stay integers); the weights are those of "qp".
TEST(GaitReactCli, UnknownBlocksAndQpWeightsRoundTrip) {
  io::Json j = qp_doc({1, 2, 3, 4});
  j["qp"]["weights"] = io::Json::parse("[1, 2, 3.5, 4]");
  j["qp"]["x-note"] = "tuned";
  j["x-user"] = {{"id", 7}};
  j["steps"][2]["x-label"] = "left #1";
  const auto o = [&](const std::string& args) {
    test::TempDir tmp;
    test::write_file(tmp / "w.json", j.dump());
    const auto r = test::run(react_tool() + " " + (tmp / "w.json").string() + " " + args + " -o " + (tmp / "o.json").string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return io::Json::parse(test::read_file(tmp / "o.json"));
  };
  const io::Json qp = o(""), cli = o("--weights 1,2,3.5,4"), other = o("--weights 1,1,1,1");
  EXPECT_EQ(qp["qp"].dump(), R"({"weights":[1,2,3.5,4],"x-note":"tuned"})");
  EXPECT_EQ(qp["x-user"], j["x-user"]);
  EXPECT_EQ(qp["steps"][2]["x-label"], "left #1");
  EXPECT_EQ(qp["steps"], cli["steps"]);  // the document's weights are those of --weights
  EXPECT_NE(qp["steps"], other["steps"]);
  // written without the source's blocks (gait-sim's log sidecar): the weights still
  const plan::Footsteps f = test::footsteps(j);
  ASSERT_TRUE(f.qp_weights);
  EXPECT_EQ(*f.qp_weights, (std::vector<double>{1, 2, 3.5, 4}));
  const io::Json bare = plan::footsteps_to_json(f);
  EXPECT_EQ(bare["qp"], (io::Json{{"weights", {1.0, 2.0, 3.5, 4.0}}}));
  EXPECT_FALSE(bare.contains("x-user"));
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
      {rest, "--at 2.5 --change 4:q=0.5", 2,
       "--change: step change '4:q=0.5': unknown key 'q' (expected K:x=..,y=..[,z=..][,yaw=..])"},
      {rest, "--at 99 --change 4:x=0.5", 2, "--at: t = 99 s is outside the walk [0, 6.9)"},
      {rest, "--at 4.0 --change 2:x=0.5", 2,
       "--at: t = 4 s: the change moves a ZMP point of segment 3, which was already used before t (its step has landed)"},
      {rest, "--at 6.5 --change 6:x=0.5", 2, "--at: t = 6.5 s is in the final rest segment, nothing is left to re-plan"},
      {rest, "--at 99 --push " + push_file(), 2, "--at: t = 99 s is outside the walk [0, 6.9)"},
      {rest, "--at 2.5 --change 4:x=0.5 --dt 0.007", 2,  // (no silently shorter last interval)
       "--dt: the sampling period 0.007 s does not divide the duration of the walk, 6.9 s (the last interval would be shorter)"},
      {rest, "--at 0.5 --push " + push_file(), 2, "--at: t = 0.5 s is in a rest segment; a reactive step needs a walking phase"},
      {rest, "--at 2.3 --push " + push_file() + " --weights 1,2", 2, "--weights: expected 3 weights (one per free step), got 2"},
      {rest, "", 2,
       "walk.json: /start/phase: foot placement needs a \"single\" or \"double\" start (the current state), got \"rest\""},
      {test::walk_json(2, "single").dump(), "", 3,
       "gait-react: numerical failure: foot-placement QP needs at least two free steps, got 1 (with one, M Q^-1 M^T is "
       "singular: ERRATA E7)"},
      {single_doc().dump(), "--weights 1,-2,1,1", 2, "--weights: weights must be positive, got -2"},
      {single_doc().dump(), "--weights 1,2", 2, "--weights: expected 4 weights (one per free step), got 2"},
      {single_doc().dump(), "--weights 1,x,1,1", 2, "--weights: 'x' is not a number"},
      {qp_doc({1, 2}).dump(), "", 2, "walk.json: /qp/weights: expected 4 weights (one per free step), got 2"},
      {single_doc().dump(), "--max-deviation 0", 3,  // zero means no movement, as in gait-sim
       "gait-react: numerical failure: infeasible bounds: no foot placement within the bounds meets the terminal condition"},
      {single_doc().dump(), "--max-deviation 0.00001", 3,
       "gait-react: numerical failure: infeasible bounds: no foot placement within the bounds meets the terminal condition"},
      {rest, "--at 2.5 --push missing.json", 2, "missing.json: cannot open file"},
      {rest, "--at 2.5 --change 4:x=0.5 --timing", 2, "--timing needs --push"},
      {rest, "--at 2.3 --push " + push_file() + " --timing --min-swing-time 0.8 --max-step-time 0.6", 2,
       "--min-swing-time: longer than --max-step-time"},
  };
  for (const auto& c : cases) {
    const auto o = run_in(c.doc, c.args);
    EXPECT_EQ(o.code, c.code) << c.args << ": " << o.err;
    EXPECT_EQ(o.err, (c.message.rfind("gait-react: ", 0) == 0 ? c.message : "gait-react: " + c.message) + "\n") << c.args;
    EXPECT_FALSE(o.left_output) << c.args;
  }
}

namespace {
// gait-react --push on the shipped walk and push at t (straight.json: single support of
// step 3 over [2.7, 3.4) s), with extra flags; the output document.
io::Json react_to_shipped_push(double t, const std::string& flags) {
  test::TempDir tmp;
  const std::string walk = (test::source_dir() / "data/plans/straight.json").string();
  const auto r = test::run(react_tool() + " " + walk + " --at " + io::format_number(t) + " --push " + push_file() + " " +
                           flags + " -o " + (tmp / "o.json").string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return io::load_document((tmp / "o.json").string(), "footsteps").root;
}
}  // namespace

// --timing with the bounds collapsed to the walk's single support (0.7 s) is the reaction
// without it: same steps, a "timing" block saying nothing changed.
TEST(GaitReactCli, TimingWithCollapsedBoundsIsThePlainReaction) {
  const io::Json plain = react_to_shipped_push(3.1, "");
  const io::Json timed = react_to_shipped_push(3.1, "--timing --min-swing-time 0.7 --max-step-time 0.7");
  EXPECT_EQ(plain["steps"], timed["steps"]);
  EXPECT_FALSE(plain["reaction"].contains("timing"));
  ASSERT_TRUE(timed["reaction"].contains("timing"));
  EXPECT_FALSE(timed["reaction"]["timing"]["changed"].get<bool>());
  EXPECT_EQ(timed["reaction"]["timing"]["step"].get<int>(), 3);
}

// A forward push 0.4 s into the single support: landing sooner shrinks the step change
// (react/step_timing.h); the walk's stance step carries the new single support, a whole
// number of --dt within the bounds, and the remaining time is what the block says.
TEST(GaitReactCli, TimingLandsSoonerAndShrinksTheStepChange) {
  const io::Json plain = react_to_shipped_push(3.1, "");
  const io::Json timed = react_to_shipped_push(3.1, "--timing --dt 0.005");
  const io::Json& tb = timed["reaction"]["timing"];
  ASSERT_TRUE(tb["changed"].get<bool>()) << tb.dump();
  const double before = tb["remaining_single_support_before_s"], after = tb["remaining_single_support_s"];
  const double ss = tb["single_support_s"];
  EXPECT_NEAR(before, 0.3, 1e-12);
  EXPECT_LT(after, before);
  EXPECT_NEAR(ss - after, 0.4, 1e-12);  // elapsed
  EXPECT_NEAR(ss / 0.005, std::round(ss / 0.005), 1e-9);
  EXPECT_GE(ss, 0.4 - 1e-12);
  EXPECT_DOUBLE_EQ(timed["steps"][3]["single_support"].get<double>(), ss);
  const auto delta = [](const io::Json& doc) {
    for (const auto& m : doc["reaction"]["modified_steps"])
      if (m["index"] == 4) return std::hypot(m["delta"][0].get<double>(), m["delta"][1].get<double>());
    return 0.0;
  };
  EXPECT_GT(delta(plain), 0.05);
  EXPECT_LT(delta(timed), delta(plain));
}

// The lock (gait-sim's 0.2 s): a push 0.15 s before step 4 lands leaves it where it is.
TEST(GaitReactCli, LockedSwingFootKeepsItsPosition) {
  const io::Json locked = react_to_shipped_push(3.25, "");
  const io::Json unlocked = react_to_shipped_push(3.25, "--lock 0");
  EXPECT_EQ(locked["steps"][4]["position"], io::Json::parse(test::read_file(test::source_dir() / "data/plans/straight.json"))["steps"][4]["position"]);
  EXPECT_NE(unlocked["steps"][4]["position"], locked["steps"][4]["position"]);
}
