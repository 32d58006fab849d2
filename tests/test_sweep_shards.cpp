// gait-sim sweep past one machine, as a command: shards merged = the unsharded map byte
// for byte, refused merges (missing shard, foreign part, ...), an interrupted and resumed
// sweep = an uninterrupted one, progress lines, pushes outside the walk, and the GNU
// parallel and Slurm scripts.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>
#include <set>
#include <sstream>

#include "support/test_support.h"

using namespace gaitkit;

namespace {

std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }
std::string sim_tool() { return q(test::tool("gait-sim")); }
std::string inputs() {
  return q(test::source_dir() / "data/plans/straight.json") + " --robot " + q(test::source_dir() / "data/robots/robot.json");
}
// 6 impulses x 4 onsets x 2 directions x 2 strategies = 96 cells, a few tenths of a second
const std::string kGrid = " --impulse 0:60:6 --onset 0:0.8:4 --direction 0,90 --strategy combined,feedback";

std::string sweep(const std::string& extra) { return sim_tool() + " sweep " + inputs() + kGrid + " -q " + extra; }

std::string first_line(const std::string& text) { return text.substr(0, text.find('\n')); }
std::string fingerprint(const std::filesystem::path& part) {
  const std::string l = first_line(test::read_file(part));
  const auto a = l.find("fingerprint=") + 12;
  return l.substr(a, 16);
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::stringstream ss(text);
  for (std::string l; std::getline(ss, l);) out.push_back(l);
  return out;
}

std::vector<std::string> files_in(const std::filesystem::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator(dir)) out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

}  // namespace

TEST(SweepShards, MergedShardsAreTheUnshardedMapByteForByte) {
  test::TempDir tmp;
  auto r = test::run(sweep("-o " + q(tmp / "map.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string map = test::read_file(tmp / "map.csv");
  ASSERT_EQ(lines(map).size(), 97u);
  for (int n : {1, 3, 7}) {
    std::string parts;
    for (int i = 0; i < n; ++i) {
      const auto part = tmp / ("part-" + std::to_string(n) + "-" + std::to_string(i) + ".csv");
      r = test::run(sweep("--threads 1 --shard " + std::to_string(i) + "/" + std::to_string(n) + " -o " + q(part)));
      ASSERT_EQ(r.exit_code, 0) << r.err;
      const std::string text = test::read_file(part);
      EXPECT_EQ(first_line(text), "# gaitkit.sweeppart/1 fingerprint=" + fingerprint(part) +
                                      " cells=96 shard=" + std::to_string(i) + "/" + std::to_string(n) +
                                      " state=complete");
      // the rows are the shard's cells i, i + n, ...
      const auto rows = lines(text);
      ASSERT_EQ(rows.size(), 2 + (96 - std::size_t(i) + std::size_t(n) - 1) / std::size_t(n));
      for (std::size_t k = 2; k < rows.size(); ++k)
        EXPECT_EQ(rows[k].substr(0, rows[k].find(',')), std::to_string(std::size_t(i) + (k - 2) * std::size_t(n)));
      parts += " " + q(part);
    }
    r = test::run(sim_tool() + " merge" + parts + " -o " + q(tmp / "merged.csv"));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    EXPECT_EQ(test::read_file(tmp / "merged.csv"), map) << "N = " << n;
  }
  // the parts of one sweep share its fingerprint whatever the thread count
  EXPECT_EQ(fingerprint(tmp / "part-3-0.csv"), fingerprint(tmp / "part-7-6.csv"));
}

// --capturability: one more column, capturable_steps (an integer <= --capture-steps or
// empty); the same column in parts and the merged map; early stop does not change it; the
// column is part of the sweep (no merge with the parts of the sweep without it).
TEST(SweepShards, CapturabilityColumnShardsMergesAndEarlyStops) {
  test::TempDir tmp;
  auto r = test::run(sweep("--capturability -o " + q(tmp / "map.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string map = test::read_file(tmp / "map.csv");
  const auto rows = lines(map);
  ASSERT_EQ(rows.size(), 97u);
  EXPECT_EQ(rows[0].substr(rows[0].rfind(',') + 1), "capturable_steps");
  std::set<std::string> values;
  for (std::size_t k = 1; k < rows.size(); ++k) values.insert(rows[k].substr(rows[k].rfind(',') + 1));
  for (const auto& v : values) EXPECT_TRUE(v.empty() || (v.size() == 1 && v[0] >= '0' && v[0] <= '3')) << v;
  EXPECT_TRUE(values.count("")) << "a 60 N s push at these onsets is not capturable";
  EXPECT_GE(values.size(), 3u);
  // the same push in both strategies: the same envelope
  for (std::size_t k = 1; k + 1 < rows.size(); k += 2)
    EXPECT_EQ(rows[k].substr(rows[k].rfind(',')), rows[k + 1].substr(rows[k + 1].rfind(',')));
  r = test::run(sweep("--capturability --full-length -o " + q(tmp / "full.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(tmp / "full.csv"), map);
  for (int i = 0; i < 2; ++i) {
    r = test::run(sweep("--capturability --shard " + std::to_string(i) + "/2 -o " + q(tmp / ("p" + std::to_string(i) + ".csv"))));
    ASSERT_EQ(r.exit_code, 0) << r.err;
  }
  EXPECT_EQ(lines(test::read_file(tmp / "p0.csv"))[1], "cell," + rows[0]);
  r = test::run(sim_tool() + " merge " + q(tmp / "p0.csv") + " " + q(tmp / "p1.csv") + " -o " + q(tmp / "merged.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(tmp / "merged.csv"), map);
  // a part of the sweep without the column does not merge with these
  r = test::run(sweep("--shard 1/2 -o " + q(tmp / "plain1.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  r = test::run(sim_tool() + " merge " + q(tmp / "p0.csv") + " " + q(tmp / "plain1.csv") + " -o " + q(tmp / "bad.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("another sweep"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "bad.csv"));
  // fewer steps allowed: capturable with no more than that, or not at all
  r = test::run(sweep("--capturability --capture-steps 0 -o " + q(tmp / "zero.csv")));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto zero = lines(test::read_file(tmp / "zero.csv"));
  for (std::size_t k = 1; k < rows.size(); ++k) {
    const std::string a = rows[k].substr(rows[k].rfind(',') + 1), b = zero[k].substr(zero[k].rfind(',') + 1);
    EXPECT_EQ(b, a == "0" ? "0" : "") << k;
  }
  r = test::run(sweep("--capture-steps 2 -o " + q(tmp / "x.csv")));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--capture-steps: only with --capturability"), std::string::npos) << r.err;
}

// The timing strategy with its bounds collapsed to the walk's single support (0.7 s) is the
// combined strategy: the same map but for the strategy's name (the grid's timing and
// combined cells alternate). With the default bounds it is another map.
TEST(SweepShards, TimingWithCollapsedBoundsIsCombined) {
  test::TempDir tmp;
  const std::string grid = " --impulse 10:50:5 --onset 0:0.75:4 --direction 0,90 --strategy combined,timing -q ";
  auto r = test::run(sim_tool() + " sweep " + inputs() + grid + "--min-swing-time 0.7 --max-step-time 0.7 -o " +
                     q(tmp / "collapsed.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto rows = lines(test::read_file(tmp / "collapsed.csv"));
  ASSERT_EQ(rows.size(), 81u);
  const auto without_strategy = [](std::string row, const std::string& name) {
    const auto at = row.find("," + name + ",");
    return at == std::string::npos ? std::string("no strategy ") + name : row.erase(at, name.size() + 1);
  };
  for (std::size_t k = 1; k + 1 < rows.size(); k += 2)
    EXPECT_EQ(without_strategy(rows[k], "combined"), without_strategy(rows[k + 1], "timing")) << "rows " << k;
  r = test::run(sim_tool() + " sweep " + inputs() + grid + "-o " + q(tmp / "free.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto free = lines(test::read_file(tmp / "free.csv"));
  int differ = 0;
  for (std::size_t k = 1; k + 1 < free.size(); k += 2)
    differ += without_strategy(free[k], "combined") != without_strategy(free[k + 1], "timing");
  EXPECT_GT(differ, 5);
  r = test::run(sim_tool() + " sweep " + inputs() + grid + "--min-swing-time 0.8 --max-step-time 0.7 -o " + q(tmp / "x.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("--min-swing-time"), std::string::npos) << r.err;
}

TEST(SweepShards, NoFallIsAnEmptyFallTime) {
  test::TempDir tmp;
  ASSERT_EQ(test::run(sweep("-o " + q(tmp / "map.csv"))).exit_code, 0);
  int recovered = 0, fell = 0;
  const auto rows = lines(test::read_file(tmp / "map.csv"));
  for (std::size_t k = 1; k < rows.size(); ++k) {
    std::vector<std::string> f;
    std::stringstream ss(rows[k]);
    for (std::string c; std::getline(ss, c, ',');) f.push_back(c);
    if (rows[k].back() == ',') f.push_back("");
    ASSERT_EQ(f.size(), 16u) << rows[k];
    if (f[9] == "1") {
      ++recovered;
      EXPECT_EQ(f[10], "") << rows[k];
    } else {
      ++fell;  // fell: a time within the walk (none of this grid ends "not at rest")
      EXPECT_GT(std::stod(f[10]), 2.0) << rows[k];
    }
  }
  EXPECT_GT(recovered, 10);
  EXPECT_GT(fell, 10);
}

TEST(SweepShards, MergeRefusesMissingForeignPartialAndRepeatedParts) {
  test::TempDir tmp;
  for (int i = 0; i < 3; ++i)
    ASSERT_EQ(test::run(sweep("--shard " + std::to_string(i) + "/3 -o " + q(tmp / ("p" + std::to_string(i) + ".csv"))))
                  .exit_code,
              0);
  ASSERT_EQ(test::run(sweep("--shard 1/2 -o " + q(tmp / "half.csv"))).exit_code, 0);
  ASSERT_EQ(test::run(sweep("--lpf-cutoff 15 --shard 1/3 -o " + q(tmp / "other.csv"))).exit_code, 0);
  const std::string fp = fingerprint(tmp / "p0.csv"), other = fingerprint(tmp / "other.csv");
  ASSERT_NE(fp, other);
  // a partial part: an interrupted run's state, rewritten here with its last row dropped
  std::string partial = test::read_file(tmp / "p2.csv");
  partial.erase(partial.rfind('\n', partial.size() - 2) + 1);
  partial.replace(partial.find("state=complete"), 14, "state=partial");
  test::write_file(tmp / "partial.csv", partial);
  struct Case {
    std::string parts, message;
  };
  const std::vector<Case> cases = {
      {"p0.csv p2.csv", "missing shard 1/3 of the sweep (32 cells: 1, 4, 7, 10, 13, ...)\n"},
      {"p0.csv", "missing shards 1/3, 2/3 of the sweep (64 cells: 1, 2, 4, 5, 7, ...)\n"},
      {"p0.csv other.csv p2.csv",
       "other.csv: a part of another sweep (fingerprint " + other + "; p0.csv has " + fp + ")\n"},
      {"p0.csv p1.csv p1.csv p2.csv", "p1.csv: shard 1/3 again (also in p1.csv)\n"},
      {"p0.csv half.csv", "half.csv: shard 1/2, but p0.csv is a shard of 3\n"},
      {"p0.csv p1.csv partial.csv",
       "partial.csv: shard 2/3 is partial (an interrupted run's resume state, 31 of 32 cells): finish it first\n"},
  };
  for (const auto& c : cases) {
    const auto r = test::run("cd " + q(tmp.path()) + " && " + sim_tool() + " merge " + c.parts + " -o map.csv");
    EXPECT_EQ(r.exit_code, 2) << c.parts;
    EXPECT_EQ(r.err, "gait-sim: " + c.message) << c.parts;
    EXPECT_FALSE(std::filesystem::exists(tmp / "map.csv")) << c.parts;
  }
  // a resume state of another sweep or shard is refused too
  std::filesystem::copy_file(tmp / "partial.csv", tmp / "m.csv.resume");
  auto r = test::run("cd " + q(tmp.path()) + " && " + sweep("--shard 1/3 --resume -o m.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "gait-sim: m.csv.resume: the resume state of shard 2/3; this run is shard 1/3\n");
  r = test::run("cd " + q(tmp.path()) + " && " + sweep("--shard 2/3 --seed 7 --resume -o m.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("m.csv.resume: the resume state of another sweep (fingerprint " + fp + "; this sweep has "),
            std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "m.csv"));
}

// SIGINT (and SIGTERM) during a sweep: exit 130 (143), the finished cells in OUTPUT.resume,
// no temporary file; --resume runs the rest and ends with the uninterrupted map.
TEST(SweepShards, InterruptedAndResumedIsTheUninterruptedMap) {
  test::TempDir tmp;
  // 480 cells, one thread: about a second, long enough to be interrupted
  const std::string grid = " --impulse 0:60:12 --onset 0:0.8:10 --direction 0,90 --strategy combined,feedback --threads 1";
  const std::string cmd = sim_tool() + " sweep " + inputs() + grid;
  ASSERT_EQ(test::run(cmd + " -q -o " + q(tmp / "full.csv")).exit_code, 0);
  for (const char* sig : {"INT", "TERM"}) {
    const auto out = tmp / (std::string("r-") + sig + ".csv");
    // the signal goes out once the first cells are done (a progress line on stderr)
    const std::string script = cmd + " --progress-interval 0 -o " + q(out) + " 2>" + q(tmp / "err.txt") +
                               " & pid=$!; for i in $(seq 200); do grep -q cells " + q(tmp / "err.txt") +
                               " 2>/dev/null && break; sleep 0.02; done; kill -" + sig +
                               " $pid; wait $pid; echo $?";
    const auto r = test::run(script);
    ASSERT_EQ(r.out, std::string(sig) == "INT" ? "130\n" : "143\n") << test::read_file(tmp / "err.txt");
    const std::string err = test::read_file(tmp / "err.txt");
    EXPECT_NE(err.find(std::string("gait-sim sweep: interrupted by SIG") + sig + ": "), std::string::npos) << err;
    EXPECT_NE(err.find(" of 480 cells saved in " + out.string() + ".resume; the same command with --resume finishes it\n"),
              std::string::npos)
        << err;
    EXPECT_FALSE(std::filesystem::exists(out));
    const std::string state = test::read_file(out.string() + ".resume");
    EXPECT_NE(first_line(state).find(" cells=480 shard=0/1 state=partial"), std::string::npos) << first_line(state);
    EXPECT_LT(lines(state).size(), 482u);  // some cells were left
    for (const auto& f : files_in(tmp.path())) EXPECT_EQ(f.find(".tmp-"), std::string::npos) << f;
    const auto resumed = test::run(cmd + " -q --resume -o " + q(out));
    ASSERT_EQ(resumed.exit_code, 0) << resumed.err;
    EXPECT_EQ(test::read_file(out), test::read_file(tmp / "full.csv"));
    EXPECT_FALSE(std::filesystem::exists(out.string() + ".resume"));
  }
}

TEST(SweepShards, ProgressIsWholeLinesWhenStderrIsNotATerminal) {
  test::TempDir tmp;
  const std::string cmd = sim_tool() + " sweep " + inputs() + " --impulse 0:60:4 --onset 0:0.8:3 --threads 1 -o " +
                          q(tmp / "map.csv");
  const auto r = test::run(cmd + " --progress-interval 0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find('\r'), std::string::npos);
  const auto ls = lines(r.err);
  ASSERT_GE(ls.size(), 3u) << r.err;
  const std::regex line(R"(gait-sim sweep: \d+/12 cells \(\d+%\), \d+\.\d s elapsed(, [0-9.e+]+ cells/s(, ETA \d+\.\d s)?)?)");
  for (const auto& l : ls) EXPECT_TRUE(std::regex_match(l, line)) << l;
  EXPECT_EQ(ls.back().rfind("gait-sim sweep: 12/12 cells (100%), ", 0), 0u) << ls.back();
  // rate-limited: at the default interval (10 s) a short sweep prints its first and its last line
  const auto quiet_ls = lines(test::run(cmd).err);
  ASSERT_EQ(quiet_ls.size(), 2u);
  EXPECT_EQ(quiet_ls[0].rfind("gait-sim sweep: 1/12 cells (8%), ", 0), 0u) << quiet_ls[0];
  EXPECT_EQ(test::run(cmd + " -q").err, "");
}

TEST(SweepShards, PushesOutsideTheWalkAreRefused) {
  test::TempDir tmp;
  auto r = test::run(sim_tool() + " sweep " + inputs() + " -q --onset 50,500 -o " + q(tmp / "map.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "gait-sim: --onset: a push at 52.7 s (onset 50 s) starts outside the walk [0, 8.5) s\n");
  r = test::run(sim_tool() + " sweep " + inputs() + " -q --onset=-3 -o " + q(tmp / "map.csv"));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_EQ(r.err, "gait-sim: --onset: a push at -0.3 s (onset -3 s) starts outside the walk [0, 8.5) s\n");
  EXPECT_FALSE(std::filesystem::exists(tmp / "map.csv"));
  struct Case {
    std::string onset, message;
  };
  for (const Case& c : {Case{R"({"time":53.2})", "push.json: /onset/time: a push at 53.2 s starts outside the walk [0, 8.5) s\n"},
                        Case{R"({"time":8.5})", "push.json: /onset/time: a push at 8.5 s starts outside the walk [0, 8.5) s\n"},
                        Case{R"({"time":-0.5})", "push.json: /onset/time: expected a number >= 0, got -0.5\n"}}) {  // (the schema)
    test::write_file(tmp / "push.json", R"({"schema":"gaitkit.push/1","onset":)" + c.onset +
                                            R"(,"duration":0.1,"magnitude":50,"direction_deg":0})");
    r = test::run("cd " + q(tmp.path()) + " && " + sim_tool() + " run " + inputs() + " --push push.json -o log.csv");
    EXPECT_EQ(r.exit_code, 2) << c.onset;
    EXPECT_EQ(r.err, "gait-sim: " + c.message);
    EXPECT_FALSE(std::filesystem::exists(tmp / "log.csv"));
  }
}

TEST(SweepScripts, GnuParallelShardsMergeToTheUnshardedMap) {
  if (test::run("command -v parallel").exit_code != 0)
    GTEST_SKIP() << "GNU parallel is not installed (scripts/setup installs the Debian package parallel): test skipped";
  test::TempDir tmp;
  ASSERT_EQ(test::run(sweep("-o " + q(tmp / "map.csv"))).exit_code, 0);
  const auto r = test::run("cd " + q(test::source_dir()) + " && scripts/sweep-parallel -j 2 --shards 5 --gait-sim " +
                           sim_tool() + " -o " + q(tmp / "par.csv") + " -- " + inputs() + kGrid);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(test::read_file(tmp / "par.csv"), test::read_file(tmp / "map.csv"));
  EXPECT_FALSE(std::filesystem::exists(tmp / "par.csv.parts"));  // removed after the merge
}

// No Slurm here: --dry-run prints the sbatch command lines; the scripts it wrote, run by
// hand task by task (as Slurm would, SLURM_ARRAY_TASK_ID set), give the unsharded map.
TEST(SweepScripts, SlurmArrayScriptsGiveTheUnshardedMap) {
  test::TempDir tmp;
  ASSERT_EQ(test::run(sweep("-o " + q(tmp / "map.csv"))).exit_code, 0);
  const std::filesystem::path dir = tmp / "slurm";
  const auto r = test::run("cd " + q(test::source_dir()) + " && scripts/sweep-slurm --dry-run --shards 3 --dir " + q(dir) +
                           " --gait-sim " + sim_tool() + " -o " + q(tmp / "slurm.csv") +
                           " -- data/plans/straight.json --robot data/robots/robot.json" + kGrid);
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out, "sbatch --parsable " + (dir / "shards.sbatch").string() + "\nsbatch --parsable --dependency=afterok:JOBID " +
                       (dir / "merge.sbatch").string() + "\n");
  const std::string shards = test::read_file(dir / "shards.sbatch");
  EXPECT_NE(shards.find("\n#SBATCH --array=0-2\n"), std::string::npos) << shards;
  EXPECT_NE(shards.find("--shard \"${SLURM_ARRAY_TASK_ID}/3\" --resume -o \"$part\""), std::string::npos) << shards;
  EXPECT_NE(shards.find(" " + (test::source_dir() / "data/plans/straight.json").string() + " "), std::string::npos)
      << "inputs made absolute: " << shards;
  for (int i = 0; i < 3; ++i) {
    const auto t = test::run("cd " + q(dir) + " && SLURM_ARRAY_TASK_ID=" + std::to_string(i) + " bash shards.sbatch");
    ASSERT_EQ(t.exit_code, 0) << t.err;
  }
  const auto m = test::run("cd " + q(dir) + " && bash merge.sbatch");
  ASSERT_EQ(m.exit_code, 0) << m.err;
  EXPECT_EQ(test::read_file(tmp / "slurm.csv"), test::read_file(tmp / "map.csv"));
}
