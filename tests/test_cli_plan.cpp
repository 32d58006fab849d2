// gait-plan as users run it: outputs, pipes, and one test per class of bad input
// (message, exit code 2, no output file left behind).
#include <gtest/gtest.h>

#include <filesystem>

#include "gaitkit/plan/plan_io.h"
#include "support/plans.h"
#include "support/test_support.h"

using namespace gaitkit;
namespace fs = std::filesystem;

namespace {

std::string gait_plan() { return test::tool("gait-plan").string(); }

struct BadCase {
  const char* name;
  std::string text;
  std::string expected_message;
};

std::string with(io::Json j, const std::string& pointer, const io::Json& value) {
  j[io::Json::json_pointer(pointer)] = value;
  return j.dump(1);
}

}  // namespace

TEST(GaitPlanCli, WritesCsvWithExactHeaderAndPlanJson) {
  test::TempDir tmp;
  test::write_file(tmp / "walk.json", test::walk_json(5, "rest").dump());
  const auto r = test::run(gait_plan() + " " + (tmp / "walk.json").string() + " --dt 0.01 -o " +
                           (tmp / "traj.csv").string() + " --json " + (tmp / "plan.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string csv = test::read_file(tmp / "traj.csv");
  EXPECT_EQ(csv.substr(0, csv.find('\n')), plan::kTrajectoryHeader);
  const auto doc = io::load_document((tmp / "plan.json").string(), "plan");
  EXPECT_EQ(doc.root["schema"], "gaitkit.plan/1");
  EXPECT_EQ(doc.root["segments"].size(), 9u);  // REST, (DS, SS) x 3, DS, REST
}

TEST(GaitPlanCli, ReadsStdinAndWritesStdout) {
  const auto r = test::run(gait_plan() + " - --dt 0.1", test::walk_json(4, "rest").dump());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind(plan::kTrajectoryHeader, 0), 0u);
  EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1 + 38);  // header + 3.7 s at 0.1 s
}

TEST(GaitPlanCli, ClosedStdoutIsNotACrash) {
  const auto r = test::run("bash -c 'set -o pipefail; " + gait_plan() + " - --dt 0.0001 | head -n 2'", test::walk_json(6, "rest").dump());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
}

TEST(GaitPlanCli, WritingToADeviceDoesNotReplaceIt) {
  test::TempDir tmp;
  test::write_file(tmp / "walk.json", test::walk_json(4, "rest").dump());
  const auto r = test::run("mkfifo " + (tmp / "fifo").string() + " && (cat " + (tmp / "fifo").string() + " > " +
                           (tmp / "got.csv").string() + " &) && " + gait_plan() + " " + (tmp / "walk.json").string() +
                           " --dt 0.1 -o " + (tmp / "fifo").string() + " && sleep 0.2 && test -p " + (tmp / "fifo").string());
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(tmp / "got.csv").rfind(plan::kTrajectoryHeader, 0), 0u);
}

TEST(GaitPlanCli, HelpShowsAnExample) {
  const auto r = test::run(gait_plan() + " --help");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("Example:"), std::string::npos);
}

TEST(GaitPlanCli, BadInputIsReportedWithPathAndExitCode2) {
  const io::Json good = test::walk_json(5, "rest");
  const std::vector<BadCase> cases = {
      {"malformed JSON", "{\"schema\": \"gaitkit.footsteps/1\",", "plan.json: malformed JSON: "},
      {"schema violation: type", with(good, "/steps/3/yaw", "north"), "plan.json: /steps/3/yaw: expected number"},
      {"schema violation: enum", with(good, "/start/phase", "flying"),
       "plan.json: /start/phase: expected one of \"single\", \"double\", \"rest\", got \"flying\""},
      {"schema violation: missing field", [&] { io::Json j = good; j.erase("timing"); return j.dump(); }(),
       "plan.json: /: missing required field \"timing\""},
      {"non-finite number", [&] {
         std::string t = good.dump();
         const std::string key = "\"com_height\":0.8";
         t.replace(t.find(key), key.size(), "\"com_height\":1e999");
         return t;
       }(),
       "plan.json: malformed JSON: number overflow parsing '1e999'"},
      {"NaN literal", [&] {
         std::string t = good.dump();
         const std::string key = "\"com_height\":0.8";
         t.replace(t.find(key), key.size(), "\"com_height\":NaN");
         return t;
       }(),
       "plan.json: malformed JSON: "},
      {"negative duration", with(good, "/timing/single_support", -0.7),
       "plan.json: /timing/single_support: expected a number > 0, got -0.7"},
      {"negative per-step duration", with(good, "/steps/2/double_support", -0.1),
       "plan.json: /steps/2/double_support: expected a number > 0, got -0.1"},
      {"too few steps", [&] { io::Json j = good; j["steps"].erase(2); j["steps"].erase(2); j["steps"].erase(2); return j.dump(); }(),
       "plan.json: /steps: a \"rest\" plan needs at least 3 steps, got 2"},
      {"rest plan without rest timing", [&] { io::Json j = good; j["timing"].erase("rest_end"); return j.dump(); }(),
       "plan.json: /timing: missing required field \"rest_end\" (needed by a \"rest\" plan)"},
      {"com_z of the wrong length", [&] { io::Json j = good; j.erase("com_height"); j["com_z"] = {0.8, 0.8, 0.8}; return j.dump(); }(),
       "plan.json: /com_z: expected 10 heights (one per segment boundary), got 3"},
  };
  for (const auto& c : cases) {
    test::TempDir tmp;
    test::write_file(tmp / "plan.json", c.text);
    const auto r = test::run("cd " + tmp.path().string() + " && " + gait_plan() + " plan.json -o out.csv --json out.json");
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.err;
    EXPECT_EQ(r.err.rfind("gait-plan: " + c.expected_message, 0), 0u) << c.name << ": got '" << r.err << "'";
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << c.name << ": not one line: " << r.err;
    std::size_t files = 0;
    for (const auto& e : fs::directory_iterator(tmp.path())) files += e.path().filename() != "plan.json";
    EXPECT_EQ(files, 0u) << c.name << ": output left behind";
  }
}

TEST(GaitPlanCli, PreviewOfANonRestPlanNamesTheFlag) {
  io::Json j = test::walk_json(4, "single");
  j["start"]["com"] = {{"x", {0.0, 0.35}}, {"y", {0.02, 0.05}}};
  test::TempDir tmp;
  test::write_file(tmp / "s.json", j.dump());
  const auto r = test::run("cd " + tmp.path().string() + " && " + gait_plan() + " s.json --method preview -o out.csv");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "gait-plan: s.json: /start/phase: --method preview needs a \"rest\" plan\n");
  EXPECT_FALSE(fs::exists(tmp / "out.csv"));
}

// The plan document embeds the footsteps with the blocks gaitkit does not interpret.
TEST(GaitPlanCli, PlanDocumentKeepsUnknownBlocks) {
  io::Json j = test::walk_json(4, "rest");
  j["qp"] = io::Json::parse(R"({"weights": [1, 2], "note": "x"})");
  j["user"] = {{"id", 7}};
  j["steps"][1]["label"] = "first";
  test::TempDir tmp;
  test::write_file(tmp / "w.json", j.dump());
  const auto r = test::run(gait_plan() + " " + (tmp / "w.json").string() + " -o " + (tmp / "t.csv").string() + " --json " +
                           (tmp / "p.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::Json f = io::Json::parse(test::read_file(tmp / "p.json"))["footsteps"];
  EXPECT_EQ(f["qp"].dump(), R"({"note":"x","weights":[1,2]})");
  EXPECT_EQ(f["user"], j["user"]);
  EXPECT_EQ(f["steps"][1]["label"], "first");
}

TEST(GaitPlanCli, UsageErrorsExit2) {
  EXPECT_EQ(test::run(gait_plan()).exit_code, 2);
  EXPECT_EQ(test::run(gait_plan() + " x.json --method magic").exit_code, 2);
  EXPECT_EQ(test::run(gait_plan() + " x.json --dt -1").exit_code, 2);
  const auto r = test::run(gait_plan() + " /nonexistent/plan.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "gait-plan: /nonexistent/plan.json: cannot open file\n");
}
