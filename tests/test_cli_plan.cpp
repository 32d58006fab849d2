// gait-plan as users run it: outputs, pipes, and one test per class of bad input
// (message, exit code 2, no output file left behind).
#include <gtest/gtest.h>

#include <filesystem>
#include <sstream>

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
      {"both COG heights", [&] { io::Json j = good; j["com_z"] = std::vector<double>(10, 0.8); return j.dump(); }(),
       "plan.json: /: exactly one of \"com_height\" and \"com_z\" is required"},
      {"no COG height", [&] { io::Json j = good; j.erase("com_height"); return j.dump(); }(),
       "plan.json: /: exactly one of \"com_height\" and \"com_z\" is required"},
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
  j["qp"] = io::Json::parse(R"({"weights": [1, 2], "x-note": "x"})");
  j["x-user"] = {{"id", 7}};
  j["steps"][1]["x-label"] = "first";
  test::TempDir tmp;
  test::write_file(tmp / "w.json", j.dump());
  const auto r = test::run(gait_plan() + " " + (tmp / "w.json").string() + " -o " + (tmp / "t.csv").string() + " --json " +
                           (tmp / "p.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::Json f = io::Json::parse(test::read_file(tmp / "p.json"))["footsteps"];
  EXPECT_EQ(f["qp"].dump(), R"({"weights":[1,2],"x-note":"x"})");
  EXPECT_EQ(f["x-user"], j["x-user"]);
  EXPECT_EQ(f["steps"][1]["x-label"], "first");
}

// Every object of a document is strict: a typo is an error that names the nearest key
// (it would otherwise be ignored: "gravty": 1.62 ran with 9.81).
TEST(GaitPlanCli, UnknownKeysAreErrorsWithTheNearestKnownOne) {
  const io::Json good = test::walk_json(5, "rest");
  const auto bad = [&](const std::string& pointer, const io::Json& value) { return with(good, pointer, value); };
  const std::vector<BadCase> cases = {
      {"top-level typo", bad("/gravty", 1.62), "plan.json: /gravty: unknown field; did you mean \"gravity\"?\n"},
      {"block typo", bad("/zmp_ofset", io::Json::object()), "plan.json: /zmp_ofset: unknown field; did you mean \"zmp_offset\"?\n"},
      {"timing typo", bad("/timing/singel_support", 0.7),
       "plan.json: /timing/singel_support: unknown field; did you mean \"single_support\"?\n"},
      {"step typo", bad("/steps/2/sid", "left"), "plan.json: /steps/2/sid: unknown field; did you mean \"side\"?\n"},
      {"qp typo", bad("/qp", io::Json{{"weigths", {1, 2}}}), "plan.json: /qp/weigths: unknown field; did you mean \"weights\"?\n"},
      {"nothing close", bad("/banana", 1),
       "plan.json: /banana: unknown field; expected one of \"com_height\", \"com_z\", \"feasibility\", \"gravity\", "
       "\"qp\", \"reaction\", \"schema\", \"start\", \"steps\", \"timing\", \"zmp_offset\" (or a block of your own "
       "named \"x-...\")\n"},
  };
  for (const auto& c : cases) {
    test::TempDir tmp;
    test::write_file(tmp / "plan.json", c.text);
    const auto r = test::run("cd " + tmp.path().string() + " && " + gait_plan() + " plan.json -o out.csv");
    EXPECT_EQ(r.exit_code, 2) << c.name;
    EXPECT_EQ(r.err, "gait-plan: " + c.expected_message) << c.name;
    EXPECT_FALSE(fs::exists(tmp / "out.csv")) << c.name;
  }
  // the other documents too
  test::TempDir tmp;
  test::write_file(tmp / "push.json", R"({"schema":"gaitkit.push/1","onset":{"step":3},"duration":0.1,"magnitud":50})");
  test::write_file(tmp / "robot.json", R"({"schema":"gaitkit.robot/1","mass":58,"com_height":0.8,"sole":{"length":0.24,"width":0.14},"ft_heigth":0.03})");
  const std::string walk = (test::source_dir() / "data/plans/straight.json").string();
  const auto p = test::run("cd " + tmp.path().string() + " && " + test::tool("gait-sim").string() + " run " + walk +
                           " --robot robot.json --push push.json -o log.csv");
  EXPECT_EQ(p.exit_code, 2);
  EXPECT_EQ(p.err, "gait-sim: robot.json: /ft_heigth: unknown field; did you mean \"ft_height\"?\n");
  const auto q = test::run("cd " + tmp.path().string() + " && " + test::tool("gait-sim").string() + " run " + walk + " --robot " +
                           (test::source_dir() / "data/robots/robot.json").string() + " --push push.json -o log.csv");
  EXPECT_EQ(q.exit_code, 2);
  EXPECT_EQ(q.err, "gait-sim: push.json: /magnitud: unknown field; did you mean \"magnitude\"?\n");
  // a posture and a column map
  test::write_file(tmp / "posture.json", R"({"schema":"gaitkit.posture/1","joint":{}})");
  const auto r = test::run("cd " + tmp.path().string() + " && " + test::tool("gait-robot").string() + " describe " +
                           (test::source_dir() / "data/robots/hrp2class.urdf").string() + " --posture posture.json -o r.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "gait-robot: posture.json: /joint: unknown field; did you mean \"joints\"?\n");
  test::write_file(tmp / "map.json", R"({"schema":"gaitkit.logmap/1","colums":{}})");
  test::write_file(tmp / "log.csv", "t_s\n0\n");
  const auto m = test::run("cd " + tmp.path().string() + " && " + test::tool("gait-fit").string() +
                           " lpf log.csv --map map.json -q -o fit.json");
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_EQ(m.err, "gait-fit: map.json: /colums: unknown field; did you mean \"columns\"?\n");
  EXPECT_FALSE(fs::exists(tmp / "r.json"));
  EXPECT_FALSE(fs::exists(tmp / "fit.json"));
}

// Likely unit mistakes are warned about (the run goes on).
TEST(GaitPlanCli, LikelyUnitMistakesAreWarnedAbout) {
  io::Json j = test::walk_json(5, "rest");
  j["steps"][3]["yaw"] = 90;
  j["com_height"] = 80;
  test::TempDir tmp;
  test::write_file(tmp / "plan.json", j.dump());
  const auto r = test::run("cd " + tmp.path().string() + " && " + gait_plan() + " plan.json -o out.csv");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.err.find("gait-plan: warning: plan.json: /com_height: 80 m is outside 0.2-3 m for a COG height: another unit "
                       "(cm? mm?)? (heights are in m)\n"),
            std::string::npos)
      << r.err;
  EXPECT_NE(r.err.find("gait-plan: warning: plan.json: /steps/3/yaw: 90 rad is more than a full turn (2 pi rad): degrees? "
                       "(angles are in rad)\n"),
            std::string::npos)
      << r.err;
  const auto c = test::run(test::tool("gait-react").string() + " " + (test::source_dir() / "data/plans/straight.json").string() +
                           " --at 1.1 --change 4:yaw=90 -o " + (tmp / "w.json").string());
  EXPECT_EQ(c.exit_code, 0) << c.err;
  EXPECT_NE(c.err.find("gait-react: warning: step change '4:yaw=90': yaw: 90 rad is more than a full turn (2 pi rad): "
                       "degrees? (angles are in rad)\n"),
            std::string::npos)
      << c.err;
}

TEST(GaitPlanCli, UsageErrorsExit2) {
  EXPECT_EQ(test::run(gait_plan()).exit_code, 2);
  EXPECT_EQ(test::run(gait_plan() + " x.json --method magic").exit_code, 2);
  EXPECT_EQ(test::run(gait_plan() + " x.json --dt -1").exit_code, 2);
  const auto r = test::run(gait_plan() + " /nonexistent/plan.json");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "gait-plan: /nonexistent/plan.json: cannot open file\n");
}

// t = k dt exactly at dt's precision (227 of the 1701 rows of straight.csv carried float
// noise, 0.17500000000000002); a --dt that does not sample the walk on a whole grid is a
// usage error, not a silently shorter last interval.
TEST(GaitPlanCli, TimesAreKDtAtDtsPrecisionAndDtMustDivideTheWalk) {
  const std::string walk = (test::source_dir() / "data/plans/straight.json").string();
  const auto r = test::run(gait_plan() + " " + walk + " --dt 0.005");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  std::size_t k = 0;
  while (std::getline(in, line)) {
    const std::string t = line.substr(0, line.find(','));
    char want[32];
    std::snprintf(want, sizeof want, "%.3f", double(k) * 0.005);
    std::string w = want;
    while (w.back() == '0') w.pop_back();
    if (w.back() == '.') w.pop_back();
    ASSERT_EQ(t, w) << "row " << k;
    ++k;
  }
  EXPECT_EQ(k, 1701u);  // 8.5 s at 5 ms, both ends
  struct Case {
    std::string dt, message;
  };
  for (const Case& c : {Case{"0.003", "gait-plan: --dt: the sampling period 0.003 s does not divide the duration of the walk, "
                                      "8.5 s (the last interval would be shorter)\n"},
                        Case{"10", "gait-plan: --dt: the sampling period 10 s is longer than the walk (8.5 s)\n"}}) {
    test::TempDir tmp;
    const auto bad = test::run(gait_plan() + " " + walk + " --dt " + c.dt + " -o " + (tmp / "t.csv").string());
    EXPECT_EQ(bad.exit_code, 2);
    EXPECT_EQ(bad.err, c.message);
    EXPECT_FALSE(fs::exists(tmp / "t.csv"));
  }
}
