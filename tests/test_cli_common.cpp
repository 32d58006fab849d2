// What every tool does the same way (issue 15): --version, "TOOL: " before every message,
// numbers in words, unreadable inputs named, outputs that cannot collide, pipes that close,
// output folders, the defaults in --help.
#include <gtest/gtest.h>

#include <cstring>
#include <filesystem>
#include <regex>

#include "gaitkit/io/time_grid.h"
#include "support/test_support.h"

using namespace gaitkit;
namespace fs = std::filesystem;

namespace {

const char* kTools[] = {"gait-plan", "gait-react", "gait-sim", "gait-fit", "gait-robot"};

std::string tool(const std::string& name) { return test::tool(name).string(); }
std::string data(const std::string& rel) { return (test::source_dir() / "data" / rel).string(); }
std::string straight() { return data("plans/straight.json"); }
std::string robot() { return data("robots/robot.json"); }

struct Expect {
  std::string command;
  int code;
  std::string err;
};

void expect_all(const std::vector<Expect>& cases) {
  for (const auto& c : cases) {
    const auto r = test::run(c.command);
    EXPECT_EQ(r.exit_code, c.code) << c.command << "\n" << r.err;
    EXPECT_EQ(r.err, c.err + "\n") << c.command;
  }
}

}  // namespace

TEST(EveryTool, VersionPrintsTheProjectVersion) {
  const std::regex version(R"(^gait-[a-z]+ \(gaitkit\) \d+\.\d+\.\d+( \(git [0-9a-f]{7}(-dirty)?\))?\n$)");
  for (const char* t : kTools) {
    const auto r = test::run(tool(t) + " --version");
    EXPECT_EQ(r.exit_code, 0) << t;
    EXPECT_TRUE(std::regex_match(r.out, version)) << t << ": '" << r.out << "'";
    EXPECT_EQ(r.out.rfind(std::string(t) + " (gaitkit) ", 0), 0u) << r.out;
    EXPECT_EQ(r.err, "") << t;
  }
  for (const char* sub : {"gait-sim run", "gait-sim sweep", "gait-sim merge", "gait-fit lpf", "gait-fit joint", "gait-robot describe",
                          "gait-robot check"}) {
    const std::string name(sub, std::strchr(sub, ' '));
    const auto r = test::run(tool(name) + std::strchr(sub, ' ') + " --version");
    EXPECT_EQ(r.exit_code, 0) << sub << ": " << r.err;
    EXPECT_TRUE(std::regex_match(r.out, version)) << sub << ": '" << r.out << "'";
    EXPECT_EQ(r.out.rfind(name + " (gaitkit) ", 0), 0u) << r.out;
  }
}

TEST(EveryTool, ADirectoryOrAnUnreadableInputIsNamed) {
  test::TempDir tmp;
  const std::string dir = tmp.path().string();
  test::write_file(tmp / "locked.json", "{}");
  fs::permissions(tmp / "locked.json", fs::perms::none);
  const bool root_reads_anything = test::run("test -r " + (tmp / "locked.json").string()).exit_code == 0;
  std::vector<Expect> cases = {
      {tool("gait-plan") + " " + dir, 2, "gait-plan: " + dir + ": is a directory, not a file"},
      {tool("gait-react") + " " + dir, 2, "gait-react: " + dir + ": is a directory, not a file"},
      {tool("gait-sim") + " run " + dir + " --robot " + robot(), 2, "gait-sim: " + dir + ": is a directory, not a file"},
      {tool("gait-sim") + " run " + straight() + " --robot " + dir, 2, "gait-sim: " + dir + ": is a directory, not a file"},
      {tool("gait-fit") + " lpf " + dir + " -q", 2, "gait-fit: " + dir + ": is a directory, not a file"},
      {tool("gait-robot") + " describe " + dir, 2, "gait-robot: " + dir + ": is a directory, not a file"},
      {tool("gait-robot") + " check " + dir, 2, "gait-robot: " + dir + ": is a directory, not a file"},
  };
  if (!root_reads_anything)
    cases.push_back({tool("gait-plan") + " " + (tmp / "locked.json").string(), 2,
                     "gait-plan: " + (tmp / "locked.json").string() + ": cannot open file: Permission denied"});
  expect_all(cases);
}

TEST(EveryTool, AUrdfGivenAsTheRobotPointsAtGaitRobotDescribe) {
  const std::string urdf = data("robots/hrp2class.urdf");
  expect_all({{tool("gait-sim") + " run " + straight() + " --robot " + urdf, 2,
               "gait-sim: " + urdf + ": an XML file (a URDF?), not a gaitkit.robot/1 document: make one with "
               "`gait-robot describe " + urdf + " -o robot.json`"},
              {tool("gait-robot") + " check " + urdf, 2,
               "gait-robot: " + urdf + ": an XML file (a URDF?), not a gaitkit.robot/1 document: make one with "
               "`gait-robot describe " + urdf + " -o robot.json`"}});
}

TEST(EveryTool, NumbersAreCheckedInWords) {
  const std::string sim = tool("gait-sim") + " run " + straight() + " --robot " + robot() + " ";
  expect_all({
      {tool("gait-plan") + " " + straight() + " --dt abc", 2, "gait-plan: --dt: 'abc' is not a number"},
      {tool("gait-plan") + " " + straight() + " --dt 0", 2, "gait-plan: --dt: expected a number > 0, got 0"},
      {tool("gait-react") + " " + straight() + " --at soon", 2, "gait-react: --at: 'soon' is not a number"},
      {tool("gait-react") + " " + straight() + " --max-deviation -1", 2, "gait-react: --max-deviation: expected a number >= 0, got -1"},
      {tool("gait-react") + " " + straight() + " --at 2.3 --push " + data("pushes/estimated.json") + " --window 1", 2,
       "gait-react: --window: expected an integer >= 2 (the QP needs at least two free steps), got 1"},
      {sim + "--seed -1", 2, "gait-sim: --seed: expected an integer >= 0, got -1"},
      {sim + "--seed 1.5", 2, "gait-sim: --seed: expected an integer >= 0, got 1.5"},
      {sim + "--window 1", 2, "gait-sim: --window: expected an integer >= 2 (the QP needs at least two free steps), got 1"},
      {sim + "--lpf-cutoff x", 2, "gait-sim: --lpf-cutoff: 'x' is not a number"},
      {sim + "--settle -1", 2, "gait-sim: --settle: expected a number >= 0, got -1"},
      {sim + "--imu-bias one", 2, "gait-sim: --imu-bias: 'one' is not a number"},
      {tool("gait-fit") + " lpf x.csv --max-iterations 0", 2, "gait-fit: --max-iterations: expected an integer >= 1, got 0"},
      {tool("gait-robot") + " describe x.urdf --gravity -9.81", 2, "gait-robot: --gravity: expected a number > 0, got -9.81"},
  });
}

TEST(EveryTool, HelpShowsTheDefaults) {
  const std::pair<std::string, std::vector<std::string>> cases[] = {
      {"gait-plan", {"--dt FLOAT=0.005", "=analytic"}},
      {"gait-react", {"--dt FLOAT=0.005", "--window INT=3", "--terminal TEXT:{foot,zmp}=foot"}},
      {"gait-sim run", {"--dt FLOAT=0.001", "--lock FLOAT=0.2", "--lpf-cutoff FLOAT=20", "--seed UINT=1", "--settle FLOAT=1",
                        "--fall-distance FLOAT=0.25", "--max-deviation FLOAT=0.25", "--strategy TEXT=combined", "Example:"}},
      {"gait-sim sweep", {"--dt FLOAT=0.001", "--lock FLOAT=0.2", "Example:"}},
      {"gait-fit lpf", {"--max-delay FLOAT=0.05", "--loss TEXT=huber", "--max-iterations INT=100", "Example:"}},
      {"gait-fit poles", {"--shape TEXT:{auto,real,complex}=auto", "--gains", "Example:"}},
      {"gait-fit joint", {"--zmp-lag INT=1", "--shooting FLOAT=0.5", "Example:"}},
      {"gait-robot describe", {"--gravity FLOAT=9.81", "Example:"}},
  };
  for (const auto& [command, wanted] : cases) {
    const auto r = test::run(tool(command.substr(0, command.find(' '))) + command.substr(std::min(command.size(), command.find(' '))) +
                             " --help");
    EXPECT_EQ(r.exit_code, 0) << command;
    for (const auto& w : wanted) EXPECT_NE(r.out.find(w), std::string::npos) << command << ": no '" << w << "' in\n" << r.out;
  }
}

TEST(EveryTool, TwoOutputsOnOneStreamOrOntoAnInputAreUsageErrors) {
  test::TempDir tmp;
  fs::copy_file(straight(), tmp / "walk.json");
  const std::string walk = (tmp / "walk.json").string(), before = test::read_file(walk);
  const std::string sim = "cd " + tmp.path().string() + " && " + tool("gait-sim") + " run walk.json --robot " + robot();
  expect_all({
      {sim + " -o - --summary -", 2, "gait-sim: -o and --summary both write to standard output: give one of them a file"},
      {sim + " -o /dev/stdout --summary -", 2, "gait-sim: -o and --summary both write to standard output: give one of them a file"},
      {sim + " -o walk.json", 2, "gait-sim: -o: walk.json is also the input WALK (it would be overwritten)"},
      {sim + " -o log.csv --summary ./walk.json", 2, "gait-sim: --summary: ./walk.json is also the input WALK (it would be overwritten)"},
      {sim + " -o log.csv --summary log.csv", 2, "gait-sim: -o and --summary both write log.csv: give them different files"},
      {"cd " + tmp.path().string() + " && " + tool("gait-plan") + " walk.json -o walk.json", 2,
       "gait-plan: -o: walk.json is also the input FILE (it would be overwritten)"},
      {"cd " + tmp.path().string() + " && " + tool("gait-plan") + " walk.json -o t.csv --json t.csv", 2,
       "gait-plan: -o and --json both write t.csv: give them different files"},
      {"cd " + tmp.path().string() + " && " + tool("gait-react") + " walk.json --at 2.5 --change 4:x=0.7 -o - --trajectory /dev/stdout", 2,
       "gait-react: -o and --trajectory both write to standard output: give one of them a file"},
      {"cd " + tmp.path().string() + " && " + tool("gait-fit") + " lpf walk.json -q -o walk.json", 2,
       "gait-fit: -o: walk.json is also the input LOG (it would be overwritten)"},
  });
  EXPECT_EQ(test::read_file(walk), before);
  std::size_t files = 0;
  for (const auto& e : fs::directory_iterator(tmp.path())) files += e.path().filename() != "walk.json";
  EXPECT_EQ(files, 0u) << "output left behind";
}

TEST(EveryTool, AClosedPipeNamedDevStdoutEndsQuietly) {
  for (const std::string out : {"-", "/dev/stdout"}) {
    const auto r = test::run("bash -c 'set -o pipefail; " + tool("gait-plan") + " " + straight() + " --dt 0.0001 -o " + out +
                             " | head -n 2'");
    EXPECT_EQ(r.exit_code, 0) << out << ": " << r.err;
    EXPECT_EQ(r.err, "") << out;
    EXPECT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 2) << out;
  }
  // the log of gait-sim on /dev/stdout: no sidecar "/dev/stdout.meta.json", the summary needs a file
  test::TempDir tmp;
  const auto r = test::run("bash -c 'set -o pipefail; " + tool("gait-sim") + " run " + straight() + " --robot " + robot() +
                           " -o /dev/stdout --summary " + (tmp / "s.json").string() + " | head -n 3'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
}

TEST(EveryTool, MissingOutputFoldersAreCreatedAndRemovedOnFailure) {
  test::TempDir tmp;
  const auto ok = test::run("cd " + tmp.path().string() + " && " + tool("gait-plan") + " " + straight() +
                            " -o out/plans/straight.csv --json out/plans/straight.plan.json");
  ASSERT_EQ(ok.exit_code, 0) << ok.err;
  EXPECT_TRUE(fs::is_regular_file(tmp / "out/plans/straight.csv"));
  EXPECT_TRUE(fs::is_regular_file(tmp / "out/plans/straight.plan.json"));
  // a failure after the outputs were opened leaves no folder behind
  const auto bad = test::run("cd " + tmp.path().string() + " && " + tool("gait-react") + " " + straight() +
                             " --at 6.5 --change 6:x=0.5 -o new/a/walk.json --trajectory new/b/t.csv");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_FALSE(fs::exists(tmp / "new"));
}

TEST(TimeGrid, TimesAreKDtAtDtsPrecision) {
  const io::TimeGrid g(0.005);
  EXPECT_EQ(g.text(0), "0");
  EXPECT_EQ(g.text(35), "0.175");
  EXPECT_EQ(g.text(200), "1");
  EXPECT_EQ(g.text(1701), "8.505");
  EXPECT_EQ(g.at(35), 0.175);
  EXPECT_NE(35 * 0.005, 0.175);  // what the product gives (0.17500000000000002)
  EXPECT_EQ(io::TimeGrid(0.001).at(3893), 3.893);
  EXPECT_EQ(io::TimeGrid(1e-4).text(3), "0.0003");
  EXPECT_EQ(io::TimeGrid(0.25).text(-3), "-0.75");
  EXPECT_EQ(io::TimeGrid(2).text(7), "14");
  EXPECT_EQ(io::TimeGrid(0.1).index(0.30000000000000004), std::optional<std::int64_t>(3));
  EXPECT_EQ(io::TimeGrid(0.1).index(0.35), std::nullopt);
}
