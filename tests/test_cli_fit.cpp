// gait-fit on the command line: logs with their sidecar, help and exit codes, corrupt logs,
// and the options that belong to one problem.
#include <gtest/gtest.h>

#include <algorithm>
#include <sstream>

#include "gaitkit/io/json.h"
#include "support/fit_logs.h"
#include "support/test_support.h"

using namespace gaitkit;
namespace fs = std::filesystem;
using test::gait_sim_log;
using test::q;

TEST(FitCli, SidecarParametersAreNeverRead) {
  test::TempDir dir;
  const fs::path log = gait_sim_log(dir, "log.csv", "--poles -1,-5,-15 --lpf-cutoff 12");
  const auto a = test::run(q(test::tool("gait-fit")) + " joint " + q(log) + " -q -o " + q(dir / "a.json"));
  ASSERT_EQ(a.exit_code, 0) << a.err;
  // remove the controller (and the push) from the sidecar: the same answer
  io::Json meta = io::Json::parse(test::read_file(log.string() + ".meta.json"));
  ASSERT_TRUE(meta.contains("controller"));
  meta.erase("controller");
  meta.erase("push");
  test::write_file(log.string() + ".meta.json", meta.dump());
  const auto b = test::run(q(test::tool("gait-fit")) + " joint " + q(log) + " -q -o " + q(dir / "b.json"));
  ASSERT_EQ(b.exit_code, 0) << b.err;
  io::Json ja = io::Json::parse(test::read_file(dir / "a.json")), jb = io::Json::parse(test::read_file(dir / "b.json"));
  EXPECT_EQ(ja["lpf_cutoff_radps"], jb["lpf_cutoff_radps"]);
  EXPECT_EQ(ja["poles"], jb["poles"]);
  EXPECT_NEAR(ja["lpf_cutoff_radps"]["value"].get<double>(), 12.0, 12.0 * 0.02);
  const double want[3] = {-15, -5, -1};
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(ja["poles"][std::size_t(i)]["value"].get<double>(), want[i], 0.05 * std::abs(want[i]));
  EXPECT_NO_THROW(io::parse_document(test::read_file(dir / "a.json"), "a.json", "fit"));
  // the push found in the log, its keys with their units (they had none: "peak", "threshold")
  const io::Json& push = ja["logs"][0]["push"];
  EXPECT_TRUE(push["detected"].get<bool>()) << push.dump();
  EXPECT_GT(push["peak_n"].get<double>(), push["threshold_n"].get<double>()) << push.dump();
  EXPECT_GT(push["threshold_n"].get<double>(), 0.0) << push.dump();
  EXPECT_FALSE(push.contains("peak") || push.contains("threshold")) << push.dump();
  // without a sidecar and without --robot: exit 2, saying what is missing
  fs::remove(log.string() + ".meta.json");
  const auto c = test::run(q(test::tool("gait-fit")) + " joint " + q(log) + " -q -o " + q(dir / "c.json"));
  EXPECT_EQ(c.exit_code, 2);
  EXPECT_NE(c.err.find("--robot"), std::string::npos) << c.err;
  EXPECT_FALSE(fs::exists(dir / "c.json"));
  // --robot and --walk instead of the sidecar: the same answer
  const auto d = test::run(q(test::tool("gait-fit")) + " joint " + q(log) + " -q --robot " +
                           q(test::source_dir() / "data/robots/robot.json") + " --walk " +
                           q(test::source_dir() / "data/plans/straight.json") + " -o " + q(dir / "d.json") +
                           " --residuals " + q(dir / "res.csv"));
  ASSERT_EQ(d.exit_code, 0) << d.err;
  EXPECT_EQ(ja["poles"], io::Json::parse(test::read_file(dir / "d.json"))["poles"]);
  const std::string res = test::read_file(dir / "res.csv");
  EXPECT_EQ(res.rfind("log,t_s,zmp_cmd_x_meas_m,zmp_cmd_x_fit_m,zmp_cmd_x_res_m,", 0), 0u) << res.substr(0, 200);
}

TEST(FitCli, HelpStartsWithAnExampleAndBadInputExits2) {
  const auto h = test::run(q(test::tool("gait-fit")) + " --help");
  EXPECT_EQ(h.exit_code, 0);
  EXPECT_EQ(h.out.rfind("Example", 0), 0u) << h.out.substr(0, 100);
  const auto u = test::run(q(test::tool("gait-fit")) + " banana x.csv");
  EXPECT_EQ(u.exit_code, 2);
  const auto l = test::run(q(test::tool("gait-fit")) + " lpf /nonexistent/log.csv");
  EXPECT_EQ(l.exit_code, 2);
}

TEST(FitCli, NonConvergedFitExits3) {
  test::TempDir dir;
  const fs::path log = gait_sim_log(dir, "log.csv");
  const auto r = test::run(q(test::tool("gait-fit")) + " joint " + q(log) +
                           " --target zmp --max-iterations 1 -q -o " + q(dir / "fit.json"));
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_NE(r.err.find("did not converge"), std::string::npos) << r.err;
  ASSERT_TRUE(fs::exists(dir / "fit.json"));  // written, with converged false
  EXPECT_FALSE(io::Json::parse(test::read_file(dir / "fit.json"))["converged"].get<bool>());
}

namespace {
/// Rewrites a CSV: the cell of `column` in data row `row` (1-based) set to `value`.
std::string set_cell(const std::string& csv, const std::string& column, std::size_t row, const std::string& value) {
  std::istringstream in(csv);
  std::string line, out;
  std::getline(in, line);
  out += line + "\n";
  std::vector<std::string> names;
  {
    std::stringstream ss(line);
    std::string c;
    while (std::getline(ss, c, ',')) names.push_back(c);
  }
  const std::size_t ci = std::size_t(std::find(names.begin(), names.end(), column) - names.begin());
  std::size_t r = 0;
  while (std::getline(in, line)) {
    ++r;
    if (r == row) {
      std::vector<std::string> f;
      std::stringstream ss(line);
      std::string c;
      while (std::getline(ss, c, ',')) f.push_back(c);
      f[ci] = value;
      line.clear();
      for (std::size_t i = 0; i < f.size(); ++i) line += (i ? "," : "") + f[i];
    }
    out += line + "\n";
  }
  return out;
}
}  // namespace

TEST(FitLogs, CorruptLogsAreRejectedNamingColumnAndRow) {
  test::TempDir dir;
  const fs::path log = gait_sim_log(dir, "log.csv");
  const std::string csv = test::read_file(log);
  const std::string meta = test::read_file(log.string() + ".meta.json");
  auto run_on = [&](const std::string& text, const std::string& problem) {
    const fs::path p = dir / "bad.csv";
    test::write_file(p, text);
    test::write_file(p.string() + ".meta.json", meta);
    return test::run(q(test::tool("gait-fit")) + " " + problem + " " + q(p) + " -q -o " + q(dir / "out.json"));
  };
  {  // NaN in a needed column
    const auto r = run_on(set_cell(csv, "com_x_m", 1500, "nan"), "joint --target com");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("line 1501"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'com_x_m'"), std::string::npos) << r.err;
    EXPECT_FALSE(fs::exists(dir / "out.json"));
  }
  {  // NaN in a sensor column
    const auto r = run_on(set_cell(csv, "imu_ay_mps2", 42, "NaN"), "lpf");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("line 43"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'imu_ay_mps2'"), std::string::npos) << r.err;
  }
  {  // non-monotonic time
    const auto r = run_on(set_cell(csv, "t_s", 300, "0.1"), "poles");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("line 301"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("'t_s'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("time not increasing"), std::string::npos) << r.err;
  }
  {  // missing column
    std::string text = csv;
    const std::size_t p = text.find("imu_ax_mps2");
    text.replace(p, 11, "imu_zz_mps2");
    const auto r = run_on(text, "lpf");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("'imu_ax_mps2'"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("missing"), std::string::npos) << r.err;
  }
  {  // a short row
    std::string text = csv;
    std::size_t p = 0;
    for (int i = 0; i < 10; ++i) p = text.find('\n', p) + 1;
    text.insert(p, "0.5,SS,1\n");
    const auto r = run_on(text, "lpf");
    EXPECT_EQ(r.exit_code, 2);
    EXPECT_NE(r.err.find("line 11"), std::string::npos) << r.err;
  }
}


// --------------------------------------------------------------------------------------
// An option of one problem given to another is a usage error (it would be ignored)
// --------------------------------------------------------------------------------------

TEST(FitCli, AnOptionOfAnotherProblemIsAUsageError) {
  test::TempDir dir;
  const fs::path log = gait_sim_log(dir, "log.csv");
  const std::pair<std::string, std::string> cases[] = {
      {"joint --delay", "gait-fit: --delay is an option of the lpf problem, not of joint"},
      {"poles --max-delay 0.02", "gait-fit: --max-delay is an option of the lpf problem, not of poles"},
      {"lpf --shape real", "gait-fit: --shape is an option of the poles and joint problems, not of lpf"},
      {"lpf --gains continuous", "gait-fit: --gains is an option of the poles and joint problems, not of lpf"},
      {"lpf --cmd-timing after", "gait-fit: --cmd-timing is an option of the poles and joint problems, not of lpf"},
      {"lpf --no-push-check", "gait-fit: --no-push-check is an option of the poles and joint problems, not of lpf"},
      {"poles --zmp-lag 2", "gait-fit: --zmp-lag is an option of the joint problem, not of poles"},
      {"lpf --zmp-source log", "gait-fit: --zmp-source is an option of the joint problem, not of lpf"},
      {"poles --shooting 0", "gait-fit: --shooting is an option of the joint problem, not of poles"},
      {"poles --target auto", "gait-fit: --target is an option of the lpf and joint problems, not of poles"},
      // a value the flag's problem does not accept: the library's words, the flag's name
      {"lpf --target com", "--target: lpf target: expected auto, fext or pdis, got 'com'"},
      {"joint --target fext", "--target: joint targets: expected auto or a comma list of zmp_cmd, zmp, com; got 'fext'"},
      {"joint --loss banana", "--loss: robust loss: expected huber[:scale], cauchy[:scale] or none, got 'banana'"},
      {"lpf --loss huber:0", "--loss: robust loss: expected a positive scale after ':', got '0'"},
      {"lpf --time-window 3", "--time-window: time window: expected a:b in seconds (either may be empty), got '3'"},
      {"lpf --time-window 3:1", "--time-window: time window: expected a < b, got '3:1'"},
      // --window is gait-react's and gait-sim's step count; the fit's time range has its own name
      {"lpf --window 1:3", "lpf: unexpected argument --window (the samples fitted are chosen with --time-window a:b, in s)"},
      {"poles --bogus", "poles: unexpected argument --bogus (gait-fit poles --help lists the options)"},
  };
  for (const auto& [args, message] : cases) {
    const std::string problem = args.substr(0, args.find(' '));
    const auto r = test::run(q(test::tool("gait-fit")) + " " + problem + " " + q(log) + args.substr(problem.size()) +
                             " -q -o " + q(dir / "out.json") + " --residuals " + q(dir / "res.csv"));
    EXPECT_EQ(r.exit_code, 2) << args;
    EXPECT_EQ(r.err, (message.rfind("gait-fit: ", 0) == 0 ? message : "gait-fit: " + message) + "\n") << args;
    EXPECT_FALSE(fs::exists(dir / "out.json")) << args;
    EXPECT_FALSE(fs::exists(dir / "res.csv")) << args;
  }
  // an option shared by two problems is fine for both
  for (const std::string args : {"poles --shape real --gains sampled --cmd-timing before --no-push-check",
                                 "lpf --target fext --delay --max-delay 0.01"}) {
    const std::string problem = args.substr(0, args.find(' '));
    const auto r = test::run(q(test::tool("gait-fit")) + " " + problem + " " + q(log) + args.substr(problem.size()) +
                             " -q -o " + q(dir / "ok.json"));
    EXPECT_EQ(r.exit_code, 0) << args << ": " << r.err;
  }
}
