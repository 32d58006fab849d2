// gait-sim as a command: outputs, and bad input (exit 2, one line naming the flag or the
// file and JSON path, no output left behind).
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <regex>
#include <sstream>

#include "gaitkit/io/json.h"
#include "gaitkit/io/time_grid.h"
#include "gaitkit/sim/log_format.h"
#include "support/test_support.h"

using namespace gaitkit;

namespace {
std::string sim_tool() { return test::tool("gait-sim").string(); }
}  // namespace

TEST(GaitSimCli, RunWritesLogSidecarAndSummary) {
  test::TempDir tmp;
  test::write_file(tmp / "push.json",
                   R"({"schema":"gaitkit.push/1","onset":{"step":3,"fraction":0.1},"duration":0.1,"profile":"rectangle","magnitude":120,"direction_deg":0,"height":0.8})");
  const std::string walkp = (test::source_dir() / "data/plans/straight.json").string();
  const std::string robotp = (test::source_dir() / "data/robots/robot.json").string();
  const auto r = test::run(sim_tool() + " run " + walkp + " --robot " + robotp + " --push " + (tmp / "push.json").string() +
                           " -o " + (tmp / "log.csv").string() + " --summary " + (tmp / "s.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto s = io::load_document((tmp / "s.json").string(), "");
  for (const char* k : {"recovered", "fall_time_s", "fall_reason", "peak_zmp_deviation_m", "modified_steps", "parameters"})
    EXPECT_TRUE(s.root.contains(k)) << k;
  for (const char* k : {"poles", "lpf_cutoff_radps", "strategy", "seed", "robot", "push"})
    EXPECT_TRUE(s.root["parameters"].contains(k)) << k;
  const auto meta = io::load_document((tmp / "log.csv.meta.json").string(), "");
  EXPECT_EQ(meta.root["schema"], "gaitkit.simlog/1");
  const std::string log = test::read_file(tmp / "log.csv");
  EXPECT_EQ(log.substr(0, log.find('\n')), sim::log_header());
}

TEST(GaitSimCli, SidecarRecordsTheExecutedWalk) {
  // the shipped 30 N s push makes the combined strategy step: the sidecar's executed block
  // has the final walk (the summary's modified steps applied) and one time per re-plan
  test::TempDir tmp;
  const auto src = test::source_dir();
  const auto r = test::run(sim_tool() + " run " + (src / "data/plans/shortwalk.json").string() + " --robot " +
                           (src / "data/robots/robot.json").string() + " --push " +
                           (src / "data/pushes/forward.json").string() + " -o " + (tmp / "log.csv").string() +
                           " --summary " + (tmp / "s.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::Json meta = io::Json::parse(test::read_file(tmp / "log.csv.meta.json"));
  const io::Json summary = io::Json::parse(test::read_file(tmp / "s.json"));
  ASSERT_TRUE(meta.contains("executed"));
  const io::Json& ex = meta["executed"];
  ASSERT_FALSE(summary["modified_steps"].empty());
  for (const auto& m : summary["modified_steps"]) {
    const int i = m["index"].get<int>();
    for (int a = 0; a < 2; ++a)
      EXPECT_NEAR(ex["walk"]["steps"][std::size_t(i)]["position"][std::size_t(a)].get<double>(),
                  meta["walk"]["steps"][std::size_t(i)]["position"][std::size_t(a)].get<double>() +
                      m["delta"][std::size_t(a)].get<double>(),
                  1e-12);
  }
  ASSERT_FALSE(ex["replan_times_s"].empty());
  double last = 0;
  for (const auto& t : ex["replan_times_s"]) {
    EXPECT_GT(t.get<double>(), last);  // increasing, inside the walk
    last = t.get<double>();
  }
  // the executed walk reads back as a walk
  EXPECT_NO_THROW(io::parse_document(ex["walk"].dump(), "executed", "footsteps"));
}

TEST(GaitSimCli, BadInputExits2WithMessage) {
  test::TempDir tmp;
  const std::string walkp = (test::source_dir() / "data/plans/straight.json").string();
  const std::string robotp = (test::source_dir() / "data/robots/robot.json").string();
  struct Case {
    std::string push, extra, message;
  };
  const std::vector<Case> cases = {
      {R"({"schema":"gaitkit.push/1","onset":{"time":3},"duration":-0.1,"magnitude":50,"direction_deg":0})", "",
       "push.json: /duration: expected a number > 0, got -0.1"},
      {R"({"schema":"gaitkit.push/2"})", "", "push.json: /schema: expected \"gaitkit.push/1\", got \"gaitkit.push/2\""},
      {R"({"schema":"gaitkit.push/1","onset":{"time":3},"duration":0.1,"magnitude":50,"direction_deg":0})", "--dt 0.003",
       "--dt: the control period 0.003 s does not divide the REST phase of 1 s"},
      {R"({"schema":"gaitkit.push/1","onset":{"step":99},"duration":0.1,"magnitude":50,"direction_deg":0})", "",
       "push.json: /onset/step: the walk has no single-support phase on step 99"},
  };
  for (const auto& c : cases) {
    test::write_file(tmp / "push.json", c.push);
    const auto r = test::run("cd " + tmp.path().string() + " && " + sim_tool() + " run " + walkp + " --robot " + robotp +
                             " --push push.json -o log.csv " + c.extra);
    EXPECT_EQ(r.exit_code, 2) << c.push << ": " << r.err;
    EXPECT_EQ(r.err.rfind("gait-sim: " + c.message, 0), 0u) << "got: " << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp / "log.csv"));
  }
  test::write_file(tmp / "robot.json", R"({"schema":"gaitkit.robot/1"})");
  const auto r = test::run(sim_tool() + " run " + walkp + " --robot " + (tmp / "robot.json").string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("robot.json: "), std::string::npos) << r.err;
}

// The library speaks of the domain; the tool names the flag that carried the value.
TEST(GaitSimCli, FlagErrorsNameTheFlag) {
  test::TempDir tmp;
  const std::string walkp = (test::source_dir() / "data/plans/straight.json").string();
  const std::string robotp = (test::source_dir() / "data/robots/robot.json").string();
  const std::string sweep = sim_tool() + " sweep " + walkp + " --robot " + robotp + " -q -o " + (tmp / "map.csv").string();
  const std::string run = sim_tool() + " run " + walkp + " --robot " + robotp + " -o " + (tmp / "log.csv").string();
  struct Case {
    std::string command, message;
  };
  const std::vector<Case> cases = {
      {run + " --strategy bold", "--strategy: unknown strategy 'bold': expected combined, feedback, step, none or timing\n"},
      {run + " --poles -1,-2", "--poles: expected three poles a,b,c, got '-1,-2'\n"},
      {run + " --poles -1,2,-3", "--poles: poles must be negative, got '-1,2,-3'\n"},
      {run + " --dt 0.0007", "--dt: the control period 7e-04 s does not divide the REST phase of 1 s\n"},
      {sweep + " --impulse 0:10", "--impulse: expected a:b:n, got '0:10'\n"},
      {sweep + " --onset 0:1:2.5", "--onset: n must be a positive integer in '0:1:2.5'\n"},
      {sweep + " --direction 0,east", "--direction: 'east' is not a number\n"},
      {sweep + " --strategy combined,bold", "--strategy: unknown strategy 'bold': expected combined, feedback, step, none or timing\n"},
      {sweep + " --reference-step 42", "--reference-step: the walk has no single support on step 42\n"},
      {sweep + " --sweep-lpf 10,,20", "--sweep-lpf: '' is not a number\n"},
  };
  for (const auto& c : cases) {
    const auto r = test::run(c.command);
    EXPECT_EQ(r.exit_code, 2) << c.command << ": " << r.err;
    EXPECT_EQ(r.err, "gait-sim: " + c.message) << c.command;
    EXPECT_FALSE(std::filesystem::exists(tmp / "map.csv"));
    EXPECT_FALSE(std::filesystem::exists(tmp / "log.csv"));
  }
}

// --max-deviation 0 means what it says, as in gait-react: no step may move (it used to mean
// "unbounded", and a step moved 1.02 m).
TEST(GaitSimCli, MaxDeviationZeroMeansNoMovement) {
  test::TempDir tmp;
  const std::string walkp = (test::source_dir() / "data/plans/straight.json").string();
  const std::string robotp = (test::source_dir() / "data/robots/robot.json").string();
  test::write_file(tmp / "push.json",
                   R"({"schema":"gaitkit.push/1","onset":{"step":3,"fraction":0.1},"duration":0.1,"profile":"rectangle","magnitude":150,"direction_deg":0,"height":0.8})");
  const auto run = [&](const std::string& extra) {
    const auto r = test::run(sim_tool() + " run " + walkp + " --robot " + robotp + " --push " + (tmp / "push.json").string() +
                             " --strategy step " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    return io::Json::parse(r.out);
  };
  const io::Json moved = run(""), fixed = run("--max-deviation 0");
  EXPECT_FALSE(moved["modified_steps"].empty());
  EXPECT_TRUE(fixed["modified_steps"].empty()) << fixed["modified_steps"].dump();
  EXPECT_EQ(fixed["parameters"]["max_deviation_m"], 0.0);
  for (const auto& m : moved["modified_steps"])
    for (const auto& d : m["delta"]) EXPECT_LE(std::abs(d.get<double>()), 0.25 + 1e-9);
  // and in a sweep: no cell moves a step (column modified_steps), without the bound some do
  const auto sweep = [&](const std::string& extra) {
    const auto r = test::run(sim_tool() + " sweep " + walkp + " --robot " + robotp +
                             " --impulse 20,40 --onset 0,0.3 --strategy step -q " + extra);
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::vector<std::string> modified;
    std::istringstream in(r.out);
    std::string line;
    std::getline(in, line);
    EXPECT_EQ(line.substr(line.size() - 40), ",modified_steps,replans,feasible,outcome") << line;
    while (std::getline(in, line)) {  // the fourth field from the end
      std::size_t end = line.size();
      for (int k = 0; k < 3; ++k) end = line.rfind(',', end - 1);
      const auto before = line.rfind(',', end - 1);
      modified.push_back(line.substr(before + 1, end - before - 1));
    }
    EXPECT_EQ(modified.size(), 4u);
    return modified;
  };
  EXPECT_EQ(sweep("--max-deviation 0"), (std::vector<std::string>{"0", "0", "0", "0"}));
  const auto free = sweep("");
  EXPECT_NE(std::count(free.begin(), free.end(), "0"), 4);
}

// t = k dt at dt's precision in the log's t_s, the summary's fall_time_s and the map's
// fall_time_s cells (3.8930000000000002 was printed for a fall at tick 3893).
TEST(GaitSimCli, TimesAreKDtInTheLogTheSummaryAndTheMap) {
  test::TempDir tmp;
  const std::string walkp = (test::source_dir() / "data/plans/straight.json").string();
  const std::string robotp = (test::source_dir() / "data/robots/robot.json").string();
  const std::string pushp = (test::source_dir() / "data/pushes/forward.json").string();
  for (const std::string dt : {"0.001", "0.002"}) {
    const io::TimeGrid grid(std::stod(dt));
    const auto r = test::run(sim_tool() + " run " + walkp + " --robot " + robotp + " --push " + pushp +
                             " --strategy feedback --dt " + dt + " -o " + (tmp / "log.csv").string() + " --summary " +
                             (tmp / "s.json").string());
    ASSERT_EQ(r.exit_code, 0) << r.err;
    std::istringstream in(test::read_file(tmp / "log.csv"));
    std::string line, t;
    std::getline(in, line);
    std::int64_t k = 0;
    for (; std::getline(in, line); ++k) {
      t = line.substr(0, line.find(','));
      ASSERT_EQ(t, grid.text(k)) << "dt " << dt << ", row " << k;
    }
    // the fall (this push is too strong for the feedback alone) at the last row's time, as written
    const std::string summary = test::read_file(tmp / "s.json");
    std::smatch m;
    ASSERT_TRUE(std::regex_search(summary, m, std::regex(R"re("fall_time_s": ([^,
]+))re"))) << summary;
    EXPECT_EQ(m[1].str(), t) << "dt " << dt;
    EXPECT_GT(k, 1000);
  }
  const auto sw = test::run(sim_tool() + " sweep " + walkp + " --robot " + robotp +
                            " --impulse 30,45,60 --onset 0,0.13,0.29 --strategy feedback -q");
  ASSERT_EQ(sw.exit_code, 0) << sw.err;
  std::istringstream in(sw.out);
  std::string line;
  std::getline(in, line);
  int falls = 0;
  const io::TimeGrid grid(0.001);
  while (std::getline(in, line)) {
    std::vector<std::string> f;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    ASSERT_GE(f.size(), 11u) << line;
    if (f[10].empty()) continue;
    ++falls;
    const auto idx = grid.index(std::stod(f[10]));
    ASSERT_TRUE(idx) << line;
    EXPECT_EQ(f[10], grid.text(*idx)) << line;
  }
  EXPECT_GT(falls, 2);
}

// The summary's push block is a push document (it reads back to the same push); the noise
// parameters carry their units.
TEST(GaitSimCli, SummaryPushBlockIsAPushDocumentAndKeysCarryUnits) {
  test::TempDir tmp;
  const std::string walkp = (test::source_dir() / "data/plans/straight.json").string();
  const std::string robotp = (test::source_dir() / "data/robots/robot.json").string();
  const std::string pushp = (test::source_dir() / "data/pushes/forward.json").string();
  const auto r = test::run(sim_tool() + " run " + walkp + " --robot " + robotp + " --push " + pushp + " --force-noise 2 -o " +
                           (tmp / "log.csv").string() + " --summary " + (tmp / "s.json").string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const io::Json push = io::Json::parse(test::read_file(tmp / "s.json"))["parameters"]["push"];
  test::write_file(tmp / "again.json", push.dump());
  EXPECT_NO_THROW(io::load_document((tmp / "again.json").string(), "push")) << push.dump();
  const auto again = test::run(sim_tool() + " run " + walkp + " --robot " + robotp + " --push " + (tmp / "again.json").string() +
                               " --force-noise 2 --summary " + (tmp / "s2.json").string());
  ASSERT_EQ(again.exit_code, 0) << again.err;
  EXPECT_EQ(test::read_file(tmp / "s.json"), test::read_file(tmp / "s2.json"));  // the same run
  const io::Json sensors = io::Json::parse(test::read_file(tmp / "log.csv.meta.json"))["sensors"];
  EXPECT_EQ(sensors["force"], (io::Json{{"std_n", 2.0}, {"bias_n", 0.0}, {"delay_s", 0.0}}));
  EXPECT_TRUE(sensors["torque"].contains("std_nm"));
  EXPECT_TRUE(sensors["imu"].contains("std_mps2"));
}
