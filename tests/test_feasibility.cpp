// Feasibility of the walks the tools write (issue 15, item 1): the ZMP within the support
// polygon, no crossing or overlapping feet, steps within reach; the "feasibility" block,
// the warnings and --strict (exit 3, no output).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "gaitkit/io/json.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/feasibility.h"
#include "gaitkit/sim/support.h"
#include "support/plans.h"
#include "support/test_support.h"

using namespace gaitkit;
namespace fs = std::filesystem;

namespace {

std::string tool(const std::string& name) { return test::tool(name).string(); }
std::string data(const std::string& rel) { return (test::source_dir() / "data" / rel).string(); }

plan::Footsteps straight() { return plan::load_footsteps(data("plans/straight.json")); }

// The block validates against its schema (schemas/feasibility.schema.json).
void expect_valid_block(const io::Json& block) {
  EXPECT_NO_THROW(io::parse_document(block.dump(), "feasibility", "feasibility")) << block.dump(1);
}

std::vector<std::string> kinds(const sim::Feasibility& f) {
  std::vector<std::string> k;
  for (const auto& v : f.violations) k.push_back(sim::to_string(v.kind));
  return k;
}

}  // namespace

TEST(Support, ProjectionAtIsTheAffineMapOfProject) {
  // a yawed hull of two soles: inside, beyond an edge, beyond a vertex
  const sim::Polygon poly = sim::Polygon::hull({{0, 0}, {0.2, 0.02}, {0.25, 0.15}, {0.05, 0.2}, {-0.04, 0.1}});
  std::size_t edges = 0, vertices = 0, inside = 0;
  for (int i = 0; i < 400; ++i) {
    const Eigen::Vector2d p(-0.3 + 0.9 * double((i * 37) % 400) / 400.0, -0.3 + 0.9 * double((i * 91) % 400) / 400.0);
    const sim::Affine2 m = poly.projection_at(p);
    EXPECT_LT((m.A * p + m.b - poly.project(p)).norm(), 1e-12) << p.transpose();
    // the map is the derivative: a small move of p moves the projection by A
    const Eigen::Vector2d d(1e-7, -0.6e-7);
    EXPECT_LT((poly.project(p + d) - poly.project(p) - m.A * d).norm(), 1e-12) << p.transpose();
    const double rank = m.A.trace();  // 2 inside, 1 on an edge (projector), 0 at a vertex
    (rank > 1.5 ? inside : rank > 0.5 ? edges : vertices)++;
  }
  EXPECT_GT(inside, 0u);
  EXPECT_GT(edges, 0u);
  EXPECT_GT(vertices, 0u);
}

TEST(Feasibility, TheShippedWalksAreFeasibleOnBothSoles) {
  const robot::Robot rob = robot::load_robot(data("robots/robot.json"));
  for (const char* name : {"straight", "turning", "stairs", "shortwalk", "single-start"}) {
    const plan::Footsteps w = plan::load_footsteps(data(std::string("plans/") + name + ".json"));
    const plan::Plan p = plan::plan_analytic(w);
    for (const robot::Robot* r : {&rob, static_cast<const robot::Robot*>(nullptr)}) {
      const sim::Feasibility f = sim::check_feasibility(w, &p, {r, "robot.json", 0.45});
      EXPECT_TRUE(f.feasible()) << name << ": " << (f.feasible() ? "" : f.violations[0].message);
      expect_valid_block(sim::feasibility_to_json(f));
    }
  }
}

TEST(Feasibility, CrossingFeetInTheStanceFootsFrame) {
  plan::Footsteps w = straight();
  w.steps[3].position.y() = 0.1;  // the right foot of step 3 left of the left foot of step 2 (y = 0.095)
  const sim::Feasibility f = sim::check_feasibility(w, nullptr, {});
  ASSERT_EQ(kinds(f), (std::vector<std::string>{"crossing", "overlap", "crossing", "overlap"}));
  EXPECT_EQ(f.violations[0].message,
            "steps 2 and 3 cross: the right foot (step 3) is 0.005 m to the left of the left foot (step 2), in its frame");
  EXPECT_EQ(f.violations[0].steps, (std::vector<int>{2, 3}));
  EXPECT_NEAR(f.violations[0].amount, 0.005, 1e-12);
  // in the frame of the earlier foot: a turned stance foot turns "left"
  plan::Footsteps t = straight();
  for (auto& s : t.steps) s.yaw = M_PI / 2, s.position = Eigen::Vector3d(-s.position.y(), s.position.x(), 0);
  EXPECT_TRUE(sim::check_feasibility(t, nullptr, {}).feasible());
}

TEST(Feasibility, OverlappingSolesAndReach) {
  plan::Footsteps w = straight();
  w.steps[5].position = Eigen::Vector3d(0.65, -0.005, 0);  // 0.1 m right of step 4: the soles are 0.14 m wide
  const sim::Feasibility f = sim::check_feasibility(w, nullptr, {nullptr, "", 0.3});
  // step 5 is also closer beside step 4, and step 6 beside step 5, than the default sole's
  // min_step_width (0.07 + 0.07 + 0.02 m)
  ASSERT_EQ(kinds(f), (std::vector<std::string>{"step-limit", "overlap", "step-limit", "reach"}));
  EXPECT_EQ(f.violations[0].message, "step 5 lands 0.100 m beside step 4, closer than min_step_width = 0.160 m");
  EXPECT_EQ(f.violations[0].limit, "min_step_width");
  EXPECT_EQ(f.violations[1].message, "the soles of steps 4 and 5 overlap by 0.040 m");
  EXPECT_EQ(f.violations[3].message, "step 6 lands 0.364 m from step 5, beyond the reach of 0.300 m");
  EXPECT_EQ(f.violations[3].steps, (std::vector<int>{5, 6}));
  // the reach comes from the robot document when no max_step is given; none: not checked
  robot::Robot rob = robot::load_robot(data("robots/robot.json"));
  EXPECT_FALSE(sim::check_feasibility(straight(), nullptr, {&rob, "robot.json", std::nullopt}).max_step);
  rob.max_step = 0.1;
  EXPECT_EQ(kinds(sim::check_feasibility(straight(), nullptr, {&rob, "robot.json", std::nullopt})).size(), 9u);
  EXPECT_TRUE(sim::check_feasibility(straight(), nullptr, {&rob, "robot.json", 0.3}).feasible());
}

TEST(Feasibility, ZmpOutsideTheSoleIsFoundWithItsIntervalAndWorstInstant) {
  plan::Footsteps w = straight();
  w.zmp_ini = Eigen::Vector3d(0.2, 0, 0);  // the ZMP at the start of every single support 0.2 m ahead of the ankle
  const plan::Plan p = plan::plan_analytic(w);
  const sim::Feasibility f = sim::check_feasibility(w, &p, {});
  ASSERT_FALSE(f.feasible());
  const sim::Violation& v = f.violations.front();
  EXPECT_EQ(sim::to_string(v.kind), std::string("zmp-outside-support"));
  EXPECT_NEAR(v.amount, 0.2 - 0.12, 1e-9);  // default sole: 0.12 m ahead of the step position
  EXPECT_LE(v.t_start, v.t_worst);
  EXPECT_LE(v.t_worst, v.t_end);
  EXPECT_EQ(f.soles, "the default sole 0.24 x 0.14 m (no robot document)");
  expect_valid_block(sim::feasibility_to_json(f));
}

// The issue's two examples, as a user runs them.
TEST(FeasibilityCli, ImpossibleResultsAreReportedInTheBlockAndOnStderr) {
  test::TempDir tmp;
  const auto r = test::run("cd " + tmp.path().string() + " && " + tool("gait-react") + " " + data("plans/straight.json") +
                           " --at 2.5 --change 3:x=0.55,y=0.1 -o w.json --trajectory t.csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err,
            "gait-react: warning: infeasible: the ZMP leaves the support polygon (SS on step 2) from t = 2.509 to 2.591 s, by "
            "up to 0.746 m (at t = 2.55 s, ZMP (-0.332, -0.597))\n"
            "gait-react: warning: infeasible: steps 2 and 3 cross: the right foot (step 3) is 0.005 m to the left of the "
            "left foot (step 2), in its frame\n"
            "gait-react: warning: infeasible: steps 3 and 4 cross: the left foot (step 4) is 0.005 m to the right of the "
            "right foot (step 3), in its frame\n"
            "gait-react: warning: infeasible: the soles of steps 3 and 4 overlap by 0.135 m\n");
  const io::Json doc = io::load_document((tmp / "w.json").string(), "footsteps").root;
  const io::Json& b = doc["feasibility"];
  expect_valid_block(b);
  EXPECT_FALSE(b["feasible"].get<bool>());
  EXPECT_EQ(b["violations"].size(), 4u);
  EXPECT_EQ(b["violations"][0]["kind"], "zmp-outside-support");
  // how far and when: the interval outside the sole, the worst instant and the ZMP there
  const io::Json& z = b["violations"][0];
  EXPECT_EQ(z["phase"], "SS");
  EXPECT_EQ(z["steps"], io::Json::array({2}));
  EXPECT_EQ(z["t_start_s"], 2.509);
  EXPECT_EQ(z["t_end_s"], 2.591);
  EXPECT_EQ(z["worst_t_s"], 2.55);
  EXPECT_NEAR(z["distance_m"].get<double>(), 0.746, 5e-4);
  EXPECT_NEAR(z["zmp_m"][0].get<double>(), -0.332, 5e-4);
  EXPECT_NEAR(z["zmp_m"][1].get<double>(), -0.597, 5e-4);
  // the right foot of step 3 lands at y = 0.1, left of the left foot of step 2 at 0.095
  const io::Json& c = b["violations"][1];
  EXPECT_EQ(c["kind"], "crossing");
  EXPECT_EQ(c["steps"], io::Json::array({2, 3}));
  EXPECT_NEAR(c["wrong_side_m"].get<double>(), 0.005, 1e-12);
  EXPECT_EQ(b["checked"]["zmp_support"], "the default sole 0.24 x 0.14 m (no robot document)");
  // the paper's QP (no step limits) of the first README example before issue 15 (both axes):
  // the last feet overlap
  const auto q = test::run("cd " + tmp.path().string() + " && " + tool("gait-react") + " " + data("plans/single-start.json") +
                           " --weights 1,1,2,4 -o moved.json --no-step-limits --robot " + data("robots/robot.json"));
  ASSERT_EQ(q.exit_code, 0) << q.err;
  EXPECT_NE(q.err.find("gait-react: warning: infeasible: the soles of steps 3 and 4 overlap by "), std::string::npos) << q.err;
  const io::Json moved = io::Json::parse(test::read_file(tmp / "moved.json"));
  EXPECT_FALSE(moved["feasibility"]["feasible"].get<bool>());
  EXPECT_EQ(moved["feasibility"]["checked"]["zmp_support"], "the soles of " + data("robots/robot.json"));
}

TEST(FeasibilityCli, StrictExits3WithNoOutput) {
  test::TempDir tmp;
  const auto r = test::run("cd " + tmp.path().string() + " && " + tool("gait-react") + " " + data("plans/straight.json") +
                           " --at 2.5 --change 3:x=0.55,y=0.1 --strict -o w.json --trajectory t.csv");
  EXPECT_EQ(r.exit_code, 3);
  EXPECT_EQ(r.err,
            "gait-react: infeasible: the ZMP leaves the support polygon (SS on step 2) from t = 2.509 to 2.591 s, by up to "
            "0.746 m (at t = 2.55 s, ZMP (-0.332, -0.597)) (and 3 more violations)\n");
  EXPECT_TRUE(fs::is_empty(tmp.path()));
  // reach from --max-step, in gait-plan and gait-sim too
  const auto p = test::run("cd " + tmp.path().string() + " && " + tool("gait-plan") + " " + data("plans/straight.json") +
                           " --max-step 0.2 --strict -o t.csv --json p.json");
  EXPECT_EQ(p.exit_code, 3);
  EXPECT_EQ(p.err,
            "gait-plan: infeasible: step 2 lands 0.276 m from step 1, beyond the reach of 0.200 m (and 6 more violations)\n");
  const auto s = test::run("cd " + tmp.path().string() + " && " + tool("gait-sim") + " run " + data("plans/straight.json") +
                           " --robot " + data("robots/robot.json") + " --max-step 0.2 --strict -o log.csv --summary s.json");
  EXPECT_EQ(s.exit_code, 3);
  EXPECT_EQ(s.err.rfind("gait-sim: infeasible: step 2 lands 0.276 m from step 1", 0), 0u) << s.err;
  EXPECT_TRUE(fs::is_empty(tmp.path()));
}

TEST(FeasibilityCli, TheShippedExamplesWriteAFeasibleBlock) {
  test::TempDir tmp;
  const std::string cd = "cd " + test::source_dir().string() + " && ";
  const std::string o = tmp.path().string() + "/";
  struct Case {
    std::string command, document, pointer;
  };
  const std::vector<Case> cases = {
      {tool("gait-plan") + " data/plans/straight.json -o " + o + "a.csv --json " + o + "a.json", "a.json", "/feasibility"},
      {tool("gait-plan") + " data/plans/turning.json --robot data/robots/robot.json -o " + o + "b.csv --json " + o + "b.json",
       "b.json", "/feasibility"},
      {tool("gait-react") + " data/plans/single-start.json --weights 1,1,2,4 --axes x -o " + o + "c.json --trajectory " + o +
           "c.csv",
       "c.json", "/feasibility"},
      {tool("gait-react") + " data/plans/straight.json --at 2.5 --change 4:x=0.7,y=0.12 --trajectory " + o + "d.csv -o " + o +
           "d.json",
       "d.json", "/feasibility"},
      {tool("gait-react") + " data/plans/straight.json --at 3.1 --push data/pushes/estimated.json -o " + o + "e.json", "e.json",
       "/feasibility"},
      {tool("gait-sim") + " run data/plans/straight.json --robot data/robots/robot.json --push data/pushes/forward.json -o " +
           o + "f.csv --summary " + o + "f.json",
       "f.json", "/feasibility"},
  };
  for (const auto& c : cases) {
    const auto r = test::run(cd + c.command);
    ASSERT_EQ(r.exit_code, 0) << c.command << "\n" << r.err;
    EXPECT_EQ(r.err, "") << c.command;
    const io::Json block = io::Json::parse(test::read_file(tmp / c.document))[io::Json::json_pointer(c.pointer)];
    expect_valid_block(block);
    EXPECT_TRUE(block["feasible"].get<bool>()) << c.command << "\n" << block.dump(1);
  }
}

// Reach without --strict: warnings (at most 5, then how many more), the block lists them all.
TEST(FeasibilityCli, StepsBeyondTheReachAreWarningsAndInTheBlock) {
  test::TempDir tmp;
  const auto r = test::run("cd " + tmp.path().string() + " && " + tool("gait-plan") + " " + data("plans/straight.json") +
                           " --max-step 0.25 -o t.csv --json p.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("gait-plan: warning: infeasible: step 2 lands 0.276 m from step 1, beyond the reach of 0.250 m\n", 0),
            0u)
      << r.err;
  EXPECT_NE(r.err.find("gait-plan: warning: infeasible: 2 more violations (see the feasibility block)\n"), std::string::npos)
      << r.err;
  const io::Json b = io::Json::parse(test::read_file(tmp / "p.json"))["feasibility"];
  expect_valid_block(b);
  EXPECT_EQ(b["checked"]["max_step_m"], 0.25);
  ASSERT_EQ(b["violations"].size(), 7u);  // steps 2..8 of the straight walk: 0.2 m ahead and 0.19 m across
  for (const auto& v : b["violations"]) {
    EXPECT_EQ(v["kind"], "reach");
    EXPECT_NEAR(v["length_m"].get<double>(), std::hypot(0.2, 0.19), 1e-9);
    EXPECT_EQ(v["max_step_m"], 0.25);
  }
  EXPECT_TRUE(fs::is_regular_file(tmp / "t.csv"));
}

// gait-sim checks the walk again after the reactive steps moved it: a push to the right in
// the left foot's swing moves that foot 0.25 m to the right, across the right foot.
TEST(FeasibilityCli, ReactiveStepsThatCrossTheFeetAreReported) {
  test::TempDir tmp;
  test::write_file(tmp / "push.json", R"({"schema":"gaitkit.push/1","onset":{"step":3,"fraction":0.1},"duration":0.1,)"
                                      R"("magnitude":150,"direction_deg":270})");
  const std::string cmd = "cd " + tmp.path().string() + " && " + tool("gait-sim") + " run " + data("plans/straight.json") +
                          " --robot " + data("robots/robot.json") +
                          " --push push.json --strategy step --no-step-limits -o log.csv --summary s.json";
  const auto r = test::run(cmd);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.rfind("gait-sim: warning: infeasible: after the reactive steps: steps 3 and 4 cross: the left foot (step 4) "
                        "is 0.060 m to the right of the right foot (step 3), in its frame\n",
                        0),
            0u)
      << r.err;
  const io::Json s = io::Json::parse(test::read_file(tmp / "s.json"));
  expect_valid_block(s["feasibility"]);
  EXPECT_FALSE(s["feasibility"]["feasible"].get<bool>());
  const io::Json& v = s["feasibility"]["violations"][0];
  EXPECT_EQ(v["kind"], "crossing");
  EXPECT_EQ(v["steps"], io::Json::array({3, 4}));
  EXPECT_NEAR(v["wrong_side_m"].get<double>(), 0.06, 1e-9);
  // the step that crossed is one the reactive stepping moved, by the whole reach to the right
  ASSERT_FALSE(s["modified_steps"].empty());
  EXPECT_EQ(s["modified_steps"][0]["index"], 4);
  EXPECT_NEAR(s["modified_steps"][0]["delta"][1].get<double>(), -0.25, 1e-9);
  // --strict: exit 3, no log, no sidecar, no summary
  fs::remove(tmp / "log.csv");
  fs::remove(tmp / "log.csv.meta.json");
  fs::remove(tmp / "s.json");
  const auto strict = test::run(cmd + " --strict");
  EXPECT_EQ(strict.exit_code, 3);
  EXPECT_EQ(strict.err.rfind("gait-sim: infeasible: after the reactive steps: steps 3 and 4 cross: ", 0), 0u) << strict.err;
  EXPECT_EQ(std::count(strict.err.begin(), strict.err.end(), '\n'), 1) << strict.err;
  for (const char* f : {"log.csv", "log.csv.meta.json", "s.json"}) EXPECT_FALSE(fs::exists(tmp / f)) << f;
  // the run is not recovered: its outcome says why
  EXPECT_EQ(s["outcome"], "infeasible");
  EXPECT_FALSE(s["recovered"].get<bool>());
  // with the step limits (the default) the same push moves no foot across: feasible steps
  std::string limited = cmd;
  limited.replace(limited.find(" --no-step-limits"), 17, "");
  const auto l = test::run(limited);
  ASSERT_EQ(l.exit_code, 0) << l.err;
  EXPECT_EQ(l.err.find("infeasible"), std::string::npos) << l.err;
  const io::Json ls = io::Json::parse(test::read_file(tmp / "s.json"));
  EXPECT_TRUE(ls["feasibility"]["feasible"].get<bool>());
  EXPECT_NE(ls["outcome"], "infeasible");
  EXPECT_EQ(ls["recovered"].get<bool>(), ls["outcome"] == "recovered");
}

// Issue 25's example, as a new user ran it: a 20 N s push to the right early in the left
// foot's swing. With the step limits no foot lands across another, and the summary's outcome
// and feasibility block agree; with the paper's QP the left foot crosses and the run is
// infeasible, never recovered.
TEST(FeasibilityCli, IssueExampleHasNoCrossingStep) {
  test::TempDir tmp;
  test::write_file(tmp / "r20.json", R"({"schema":"gaitkit.push/1","onset":{"time":2.9},"duration":0.1,)"
                                     R"("profile":"rectangle","magnitude":200,"direction_deg":270,"height":0.81})");
  const std::string cmd = tool("gait-sim") + " run " + data("plans/straight.json") + " --robot " + data("robots/robot.json") +
                          " --push " + (tmp / "r20.json").string() + " --summary -";
  for (const bool paper : {false, true}) {
    const auto r = test::run(cmd + (paper ? " --no-step-limits" : ""));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const io::Json s = io::Json::parse(r.out);
    expect_valid_block(s["feasibility"]);
    const bool feasible = s["feasibility"]["feasible"].get<bool>();
    EXPECT_EQ(s["outcome"] == "infeasible", !feasible) << s.dump(1);
    EXPECT_EQ(s["recovered"].get<bool>(), s["outcome"] == "recovered");
    if (!paper) {
      EXPECT_TRUE(feasible) << s["feasibility"].dump(1);
      EXPECT_EQ(r.err.find("cross"), std::string::npos) << r.err;
      EXPECT_GT(s["replans_limited"].get<int>() + s["replans_refused"].get<int>(), 0) << "the limits cut the step short";
    } else {
      EXPECT_FALSE(feasible);
      EXPECT_EQ(s["feasibility"]["violations"][0]["kind"], "crossing");
    }
  }
}
