// gait-log on the command line: gait-sim logs with their truth columns removed, the table
// over several logs, --as-push replayed by gait-sim (same outcome), the replay against the
// log, exact messages for bad input, and the examples of --help and of the README section
// run as printed.
#include <gtest/gtest.h>

#include <cmath>
#include <regex>
#include <sstream>

#include "gaitkit/io/json.h"
#include "gaitkit/log/pushes.h"
#include "gaitkit/log/replay.h"
#include "support/fit_logs.h"
#include "support/test_support.h"

using namespace gaitkit;
namespace fs = std::filesystem;
using test::q;

namespace {

std::string data(const std::string& rel) { return q(test::source_dir() / "data" / rel); }

// A gait-sim run of the straight walk in `dir` (cwd), push from data/pushes (or none).
void run_sim(const test::TempDir& dir, const std::string& name, const std::string& push, const std::string& extra = "") {
  const auto r = test::run("cd " + q(dir.path()) + " && " + q(test::tool("gait-sim")) + " run " + data("plans/straight.json") +
                           " --robot " + data("robots/robot.json") + (push.empty() ? "" : " --push " + push) +
                           " --force-noise 3 --imu-noise 0.05 " + extra + " -o " + name + " --summary " + name +
                           ".summary.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
}

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> f;
  std::stringstream ss(line);
  std::string c;
  while (std::getline(ss, c, ',')) f.push_back(c);
  return f;
}

// Removes the ground-truth columns of a gait-sim log (the applied push, the truth COG and
// realised ZMP) and the controller's own raw F_ext: what is left is what a robot logs.
void strip_truth(const fs::path& log) {
  std::istringstream in(test::read_file(log));
  std::string line, out;
  std::getline(in, line);
  const auto names = split(line);
  std::vector<bool> keep(names.size());
  const std::regex truth("^(push_f.|fext_raw_.|com_.*|zmp_[xy]_m)(_n|_m|_mps|_mps2)?$");
  for (std::size_t i = 0; i < names.size(); ++i) keep[i] = !std::regex_match(names[i], truth);
  auto emit = [&](const std::vector<std::string>& f) {
    std::string row;
    for (std::size_t i = 0; i < f.size(); ++i)
      if (keep[i]) row += (row.empty() ? "" : ",") + f[i];
    out += row + "\n";
  };
  emit(names);
  while (std::getline(in, line)) emit(split(line));
  test::write_file(log, out);
}

double angle_diff(double a, double b) {
  double d = std::fmod(a - b + 540.0, 360.0) - 180.0;
  return std::abs(d);
}

test::RunResult gait_log(const test::TempDir& dir, const std::string& args) {
  return test::run("cd " + q(dir.path()) + " && " + q(test::tool("gait-log")) + " " + args);
}

}  // namespace

TEST(LogCli, PushesOfALogWithoutItsTruthColumns) {
  test::TempDir dir;
  run_sim(dir, "log.csv", data("pushes/forward.json"));
  strip_truth(dir / "log.csv");
  ASSERT_EQ(test::read_file(dir / "log.csv").find("push_fx_n"), std::string::npos);
  const auto r = gait_log(dir, "pushes log.csv -o pushes.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string text = test::read_file(dir / "pushes.json");
  EXPECT_NO_THROW(io::parse_document(text, "pushes.json", "pushes"));
  const io::Json j = io::Json::parse(text);
  ASSERT_EQ(j["logs"][0]["pushes"].size(), 1u);
  const io::Json& p = j["logs"][0]["pushes"][0];
  // forward.json: 300 N over 0.1 s, 0 deg, from 0.1 of the single support on step 3 (t = 2.77 s)
  EXPECT_NEAR(p["onset_s"].get<double>(), 2.77, 0.020);
  EXPECT_NEAR(p["impulse_ns"].get<double>(), 30.0, 3.0);
  EXPECT_LT(angle_diff(p["direction_deg"].get<double>(), 0.0), 5.0);
  EXPECT_EQ(p["step_cycle"]["step"], 3);
  EXPECT_EQ(p["step_cycle"]["phase"], "SS");
  EXPECT_NEAR(p["step_cycle"]["phase_fraction"].get<double>(), 0.1, 0.03);
  EXPECT_GT(p["uncertainty"]["impulse_ns"].get<double>(), 0.0);
}

TEST(LogCli, OneTableOverSeveralLogs) {
  test::TempDir dir;
  fs::create_directory(dir / "runs");
  run_sim(dir, "runs/forward.csv", data("pushes/forward.json"));
  run_sim(dir, "runs/lateral.csv", data("pushes/lateral.json"), "--seed 2");
  run_sim(dir, "runs/quiet.csv", "", "--seed 3");
  const auto r = gait_log(dir, "pushes runs/forward.csv runs/lateral.csv runs/quiet.csv --csv");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream in(r.out);
  std::string line;
  std::getline(in, line);
  EXPECT_EQ(line, log::pushes_csv_header());
  std::vector<std::vector<std::string>> rows;
  while (std::getline(in, line)) rows.push_back(split(line));
  ASSERT_EQ(rows.size(), 2u) << r.out;  // the quiet log has no push, so no row
  EXPECT_EQ(rows[0][0], "runs/forward.csv");
  EXPECT_EQ(rows[1][0], "runs/lateral.csv");
  EXPECT_LT(angle_diff(std::stod(rows[1][9]), 90.0), 5.0);  // direction_deg
  // lateral.json: half-sine of 300 N over 0.1 s: 2/pi 300 0.1 = 19.1 N s
  EXPECT_NEAR(std::stod(rows[1][5]), 600.0 / std::acos(-1.0) * 0.1, 1.9);
}

TEST(LogCli, AsPushSimulatedGivesTheSameOutcome) {
  struct Case {
    const char* push;
    const char* strategy;
    bool recovers;
  };
  for (const Case& c : {Case{"pushes/forward.json", "combined", true}, Case{"pushes/lateral.json", "feedback", false}}) {
    test::TempDir dir;
    run_sim(dir, "log.csv", data(c.push), std::string("--strategy ") + c.strategy);
    strip_truth(dir / "log.csv");
    const auto r = gait_log(dir, "pushes log.csv -o pushes.json --as-push out/pushes");
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_TRUE(fs::exists(dir / "out/pushes/log-push0.json"));
    run_sim(dir, "again.csv", "out/pushes/log-push0.json", std::string("--strategy ") + c.strategy);
    const io::Json a = io::Json::parse(test::read_file(dir / "log.csv.summary.json"));
    const io::Json b = io::Json::parse(test::read_file(dir / "again.csv.summary.json"));
    EXPECT_EQ(a["recovered"].get<bool>(), c.recovers) << c.push;
    EXPECT_EQ(b["recovered"], a["recovered"]) << c.push;
    EXPECT_EQ(b["fall_reason"], a["fall_reason"]) << c.push;
    if (!c.recovers) EXPECT_NEAR(b["fall_time_s"].get<double>(), a["fall_time_s"].get<double>(), 0.05) << c.push;
  }
}

TEST(LogCli, ReplayWithTheRecordedParametersEqualsTheLog) {
  test::TempDir dir;
  run_sim(dir, "log.csv", data("pushes/forward.json"), "--lpf-cutoff 15 --poles -1,-4,-18 --lock 0.15");
  const auto r = gait_log(dir, "replay log.csv -o timeline.csv --summary replay.json");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  std::istringstream lg(test::read_file(dir / "log.csv")), tl(test::read_file(dir / "timeline.csv"));
  std::string a, b;
  std::getline(lg, a), std::getline(tl, b);
  const auto log_names = split(a), tl_names = split(b);
  EXPECT_EQ(b, log::timeline_header());
  std::vector<std::size_t> col;
  for (const auto& n : tl_names) col.push_back(std::size_t(std::find(log_names.begin(), log_names.end(), n) - log_names.begin()));
  std::size_t rows = 0, differing = 0;
  while (std::getline(lg, a) && std::getline(tl, b)) {
    const auto la = split(a), lb = split(b);
    for (std::size_t i = 0; i < lb.size(); ++i) differing += la[col[i]] != lb[i];  // the same text: the same double
    ++rows;
  }
  EXPECT_EQ(rows, 9501u);
  EXPECT_EQ(differing, 0u);
  const std::string s = test::read_file(dir / "replay.json");
  EXPECT_NO_THROW(io::parse_document(s, "replay.json", "replay"));
  const io::Json j = io::Json::parse(s);
  EXPECT_EQ(j["parameters"]["lpf_cutoff_radps"], 15.0);
  EXPECT_EQ(j["parameters_from"]["poles"], "sidecar");
  EXPECT_EQ(j["against_log"]["fext_max_abs_n"], 0.0);
  const io::Json summary = io::Json::parse(test::read_file(dir / "log.csv.summary.json"));
  EXPECT_EQ(j["modified_steps"], summary["modified_steps"]);
  EXPECT_EQ(j["decisions"].size(), summary["replans"].get<std::size_t>());
  // another cut-off: the filtered force and the decisions change
  const auto o = gait_log(dir, "replay log.csv --lpf-cutoff 4 -o t4.csv --summary r4.json");
  ASSERT_EQ(o.exit_code, 0) << o.err;
  const io::Json k = io::Json::parse(test::read_file(dir / "r4.json"));
  EXPECT_EQ(k["parameters_from"]["lpf_cutoff_radps"], "option");
  EXPECT_GT(k["against_log"]["fext_max_abs_n"].get<double>(), 10.0);
  EXPECT_NE(k["decisions"], j["decisions"]);
}

TEST(LogCli, BadInputIsOneLineAndExit2WithoutOutput) {
  test::TempDir dir;
  run_sim(dir, "log.csv", data("pushes/forward.json"));
  fs::create_directory(dir / "b");
  fs::copy_file(dir / "log.csv", dir / "b/log.csv");
  fs::copy_file(dir / "log.csv.meta.json", dir / "b/log.csv.meta.json");
  // a non-finite sensor value
  {
    std::istringstream in(test::read_file(dir / "log.csv"));
    std::string line, out;
    std::size_t row = 0, rf = 0;
    while (std::getline(in, line)) {
      auto f = split(line);
      if (row == 0) rf = std::size_t(std::find(f.begin(), f.end(), "rf_fx_n") - f.begin());
      if (row == 10) f[rf] = "nan";
      std::string r;
      for (const auto& c : f) r += (r.empty() ? "" : ",") + c;
      out += r + "\n";
      ++row;
    }
    fs::create_directory(dir / "nan");
    test::write_file(dir / "nan/log.csv", out);
    fs::copy_file(dir / "log.csv.meta.json", dir / "nan/log.csv.meta.json");
  }
  io::Json meta = io::Json::parse(test::read_file(dir / "log.csv.meta.json"));
  meta["controller"]["poles"][0] = "fast";
  fs::create_directory(dir / "poles");
  fs::copy_file(dir / "log.csv", dir / "poles/log.csv");
  test::write_file(dir / "poles/log.csv.meta.json", meta.dump());
  const std::string robot = data("robots/robot.json");
  const std::pair<std::string, std::string> cases[] = {
      {"pushes log.csv --no-sidecar -o out.json",
       "gait-log: log.csv: no robot model: the log has no sidecar (log.csv.meta.json) with a robot and none was given; "
       "needed by gait-log pushes for the mass"},
      {"pushes log.csv --map time=t_s,rf_fx=rf_fx_n -o out.json",
       "gait-log: log.csv: column '?' (signal rf_fy, right ankle force y) is not mapped; needed by gait-log pushes (raw "
       "F_ext (24) from the sensors)"},
      {"pushes log.csv --map time=t_s:hours -o out.json",
       "gait-log: --map: time: unknown unit 'hours' (expected one of s, ms, us)"},
      {"pushes nan/log.csv -o out.json",
       "gait-log: nan/log.csv: line 11 (data row 10), column 'rf_fx_n' (signal rf_fx): not a finite number: 'nan'"},
      {"pushes log.csv --k-low 6 -o out.json", "gait-log: --k-low: expected at most --k-sigma (5), got 6"},
      {"pushes log.csv b/log.csv -o out.json --as-push out",
       "gait-log: --as-push: two logs named log would both write out/log-push0.json"},
      {"replay log.csv --no-sidecar --robot " + robot + " -o out.csv",
       "gait-log: log.csv: the replay needs the walk and the robot (no sidecar log.csv.meta.json with them): give --walk "
       "and --robot"},
      {"replay poles/log.csv -o out.csv",
       "gait-log: poles/log.csv.meta.json: /controller/poles/0: expected a number, {\"re\", \"im\"} or \"-inf\""},
      {"replay log.csv --strategy sideways -o out.csv",
       "gait-log: --strategy: unknown strategy 'sideways': expected combined, feedback, step, none or timing"},
      {"replay log.csv b/log.csv -o out.csv", "gait-log: LOG: At Most 1 required but received 2"},
      {"pushes missing.csv -o out.json", "gait-log: missing.csv: cannot open file"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = gait_log(dir, args);
    EXPECT_EQ(r.exit_code, 2) << args << "\n" << r.err;
    EXPECT_EQ(r.err, message + "\n") << args;
    EXPECT_FALSE(fs::exists(dir / "out.json") || fs::exists(dir / "out.csv") || fs::exists(dir / "out")) << args;
  }
}

namespace {

// The command lines of an example block: "  gait-..." or "  scripts/..." lines, with
// backslash continuations joined.
std::vector<std::string> example_commands(const std::string& text) {
  std::vector<std::string> cmds;
  std::istringstream in(text);
  std::string line, cur;
  while (std::getline(in, line)) {
    const std::string t = line.substr(std::min(line.size(), line.find_first_not_of(' ')));
    if (cur.empty() && line.rfind("  gait-", 0) != 0) continue;  // an example line: indented by two
    cur += (cur.empty() ? "" : " ") + t;
    if (!cur.empty() && cur.back() == '\\') {
      cur.pop_back();
      continue;
    }
    cmds.push_back(cur);
    cur.clear();
  }
  return cmds;
}

// Runs the commands in a fresh folder with the repository's data/ beside them, the tool
// names resolved to the built tools.
void run_as_printed(const std::vector<std::string>& cmds, const std::string& where) {
  test::TempDir dir;
  fs::create_directory_symlink(test::source_dir() / "data", dir / "data");
  fs::create_directory(dir / "build");
  fs::create_directory_symlink(test::tool("gait-log").parent_path(), dir / "build/tools");
  ASSERT_FALSE(cmds.empty()) << where;
  for (std::string c : cmds) {
    static const std::regex tool_name("(^|[ |(])(gait-(log|sim|fit|plan|react|robot))\\b");
    if (c.rfind("build/tools/", 0) != 0)
      c = std::regex_replace(c, tool_name, "$1" + test::tool("gait-log").parent_path().string() + "/$2");
    const auto r = test::run("cd " + q(dir.path()) + " && " + c);
    EXPECT_EQ(r.exit_code, 0) << where << ": " << c << "\n" << r.err;
  }
}

}  // namespace

TEST(LogCli, HelpExamplesRunAsPrinted) {
  for (const char* sub : {"", " pushes", " replay"}) {
    const auto h = test::run(q(test::tool("gait-log")) + sub + " --help");
    ASSERT_EQ(h.exit_code, 0);
    if (std::string(sub).empty()) EXPECT_EQ(h.out.rfind("Examples:", 0), 0u) << h.out.substr(0, 100);
    run_as_printed(example_commands(h.out.substr(h.out.find("Example"))), std::string("gait-log") + sub + " --help");
  }
}

TEST(LogCli, ReadmeSectionRunsAsPrinted) {
  // the section's shell block, run as one script from a folder laid out like the repository
  const std::string readme = test::read_file(test::source_dir() / "README.md");
  const std::size_t at = readme.find("### gait-log");
  ASSERT_NE(at, std::string::npos);
  const std::size_t a = readme.find("```sh\n", at), b = readme.find("```\n", a + 6);
  ASSERT_NE(a, std::string::npos);
  test::TempDir dir;
  for (const char* d : {"data", "scripts", "schemas"}) fs::create_directory_symlink(test::source_dir() / d, dir / d);
  fs::create_directory(dir / "build");
  fs::create_directory_symlink(test::tool("gait-log").parent_path(), dir / "build/tools");
  test::write_file(dir / "readme.sh", readme.substr(a + 6, b - a - 6));
  const auto r = test::run("cd " + q(dir.path()) + " && bash -eo pipefail readme.sh");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::exists(dir / "out/pushes.csv"));
}

// On the multibody plant's logs (README "gait-log"): with the COG's acceleration from the
// kinematics in (24) (gait-sim --com-acceleration kinematic), no push is found in a walk
// without one, and a 15 N s forward push 0.3 into the single support of step 3 is found at
// its onset, impulse and direction, the only event of the log (the robot recovers it).
TEST(LogCli, MultibodyLogsWithTheKinematicAcceleration) {
  test::TempDir dir;
  test::write_file(dir / "push.json", R"({"schema":"gaitkit.push/1","onset":{"step":3,"fraction":0.3},"duration":0.1,)"
                                      R"("profile":"rectangle","magnitude":150,"direction_deg":0,"height":0.81})");
  const std::string mb = "--plant mujoco --model " + data("robots/hrp2class.xml") + " --com-acceleration kinematic";
  run_sim(dir, "quiet.csv", "", mb);
  run_sim(dir, "pushed.csv", "push.json", mb);
  const auto quiet = gait_log(dir, "pushes quiet.csv --csv");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.err;
  EXPECT_EQ(quiet.out, log::pushes_csv_header() + "\n") << "no push in a walk without one";
  const auto pushed = gait_log(dir, "pushes pushed.csv --csv");
  ASSERT_EQ(pushed.exit_code, 0) << pushed.err;
  std::istringstream in(pushed.out);
  std::string line;
  std::getline(in, line);
  ASSERT_TRUE(std::getline(in, line)) << pushed.out;
  const std::vector<std::string> f = split(line);
  const double onset = 2.7 + 0.3 * 0.7;  // step 3's single support starts at 2.7 s
  EXPECT_NEAR(std::stod(f[2]), onset, 0.02) << line;
  EXPECT_NEAR(std::stod(f[5]), 15.0, 1.5) << line;  // impulse_ns within 10 %
  EXPECT_LT(angle_diff(std::stod(f[9]), 0.0), 5.0) << line;
  EXPECT_EQ(f[13], "3") << line;  // step
  EXPECT_FALSE(std::getline(in, line)) << "one push, no other event: " << line;
}
