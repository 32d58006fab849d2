// Every example runs as printed (issue 15, item 6): each command of README.md's ```sh blocks
// and of the "Example:" section of every tool's and subcommand's --help (and of the sweep
// scripts' --help) is run from the root of a fresh checkout (data/, docs/, scripts/ copied,
// build/tools the tools under test, ../shared beside it when present), in the order printed,
// the commands of one block or help in the same checkout. Each must exit 0, warn about
// nothing (no "warning", nothing "infeasible") and write the files it names.
//
// What is not run exactly as printed, and why (every rule must match an example, so the
// list cannot go stale; GAITKIT_FULL_EXAMPLES=1 runs the sweeps at their printed size):
//   - scripts/test, bench and demo install packages and build the project: their --help is
//     run instead;
//   - the 50 x 50 recovery maps (up to 30,000 simulations, 81 s on two cores) run on a
//     3 x 3 grid of the same axes;
//   - the estimator and multibody studies run with --quick (one push, one walk: their full
//     runs are 17-23 s of multibody simulation, minutes under the sanitizers);
//   - commands that read ../shared are skipped when it is absent, the plot scripts when
//     /usr/bin/python3 has no matplotlib (both say so).
#include <gtest/gtest.h>

#include <algorithm>
#include <cctype>
#include <cstdlib>
#include <map>
#include <filesystem>
#include <fstream>
#include <regex>
#include <sstream>

#include "support/test_support.h"

namespace fs = std::filesystem;
using namespace gaitkit;

namespace {

struct Example {
  std::string where;                  ///< "README.md:120" or "gait-sim run --help"
  std::vector<std::string> commands;  ///< continuation lines joined, comments dropped
};

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t"), e = s.find_last_not_of(" \t");
  return b == std::string::npos ? "" : s.substr(b, e - b + 1);
}

/// Shell lines -> commands: a line ending in '\' continues on the next; '#' lines are comments;
/// a here-document (<<'TAG' or <<TAG) belongs to its command, up to its TAG line.
std::vector<std::string> commands_of(const std::vector<std::string>& lines) {
  static const std::regex here(R"(<<-?'?([A-Za-z_]+)'?)");
  std::vector<std::string> out;
  std::string cur, tag;
  for (const auto& raw : lines) {
    const std::string l = trim(raw);
    if (!tag.empty()) {
      cur += "\n" + raw;
      if (l == tag) out.push_back(cur), cur.clear(), tag.clear();
      continue;
    }
    if (cur.empty() && (l.empty() || l[0] == '#')) continue;
    if (std::smatch m; std::regex_search(l, m, here)) {
      cur += l;
      tag = m[1];
      continue;
    }
    if (!l.empty() && l.back() == '\\') {
      cur += trim(l.substr(0, l.size() - 1)) + " ";
      continue;
    }
    out.push_back(cur + l);
    cur.clear();
  }
  if (!cur.empty()) out.push_back(cur);
  return out;
}

std::vector<std::string> lines_of(const std::string& text) {
  std::vector<std::string> v;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) v.push_back(l);
  return v;
}

/// The ```sh blocks of a README (a path relative to the repository).
std::vector<Example> readme_examples(const std::string& readme) {
  const auto lines = lines_of(test::read_file(test::source_dir() / readme));
  std::vector<Example> out;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i] != "```sh") continue;
    std::vector<std::string> block;
    std::size_t j = i + 1;
    for (; j < lines.size() && lines[j] != "```"; ++j) block.push_back(lines[j]);
    out.push_back({readme + ":" + std::to_string(i + 1), commands_of(block)});
    i = j;
  }
  return out;
}

/// The indented lines after "Example:" / "Examples:" / "Example (...):" of a --help text.
std::vector<std::string> help_example(const std::string& help) {
  static const std::regex heading(R"(^Examples?( \(.*\))?:$)");
  const auto lines = lines_of(help);
  std::vector<std::string> block;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (!std::regex_match(lines[i], heading)) continue;
    for (std::size_t j = i + 1; j < lines.size() && lines[j].rfind("  ", 0) == 0; ++j) block.push_back(lines[j]);
    break;
  }
  return commands_of(block);
}

// Every tool and subcommand, and the scripts whose help shows a command line.
const char* kHelps[] = {"gait-plan",  "gait-react",     "gait-sim",       "gait-sim run",        "gait-sim sweep",
                        "gait-sim merge", "gait-fit",   "gait-fit lpf",   "gait-fit poles",      "gait-fit joint",
                        "gait-robot", "gait-robot describe", "gait-robot check", "scripts/sweep-parallel",
                        "scripts/sweep-slurm", "scripts/plot-trajectory", "scripts/plot-map", "scripts/plot-fit",
                        "scripts/estimator-study", "scripts/multibody-study"};

std::string help_command(const std::string& h) {
  if (h.rfind("scripts/", 0) == 0) return (test::source_dir() / h).string() + " --help";
  const auto space = h.find(' ');
  return test::tool(h.substr(0, space)).string() + (space == std::string::npos ? "" : h.substr(space)) + " --help";
}

const char* kReadmes[] = {"README.md", "data/robots/README.md", "lib/gaitkit/fit/README.md"};

/// Where an example is printed: a README block (its ```sh line) or a --help (kHelps). Only the
/// READMEs are read to list them; a --help runs in its own test.
struct Source {
  std::string readme;  ///< "" for a --help
  std::size_t index;   ///< the block of the README, or the entry of kHelps
  std::string name;    ///< "README.md:105", "gait-sim run --help"
};
void PrintTo(const Source& s, std::ostream* os) { *os << s.name; }

std::vector<Source> all_sources() {
  std::vector<Source> v;
  for (const char* r : kReadmes) {
    const auto blocks = readme_examples(r);
    for (std::size_t i = 0; i < blocks.size(); ++i) v.push_back({r, i, blocks[i].where});
  }
  for (std::size_t i = 0; i < std::size(kHelps); ++i) v.push_back({"", i, std::string(kHelps[i]) + " --help"});
  return v;
}

Example example_at(const Source& s) {
  if (!s.readme.empty()) return readme_examples(s.readme).at(s.index);
  return {s.name, help_example(test::run(help_command(kHelps[s.index])).out)};
}

/// What the test runs instead of a printed command (see the header); `used` counts matches.
struct Rules {
  bool full = std::getenv("GAITKIT_FULL_EXAMPLES") != nullptr;
  const std::vector<std::pair<std::string, std::string>> smaller = {
      {"--impulse 0:60:50 --onset 0:0.8:50", "--impulse 0:60:3 --onset 0:0.8:3"},
      {"--impulse 0:60:20 --onset 0:0.8:20", "--impulse 0:60:3 --onset 0:0.8:3"},
      {"--impulse 3:57:10 --onset 0.05:0.75:8", "--impulse 3:57:2 --onset 0.05:0.75:2"},
      {"scripts/estimator-study -o", "scripts/estimator-study --quick -o"},
      {"scripts/multibody-study -o", "scripts/multibody-study --quick -o"}};
  const std::vector<std::string> builders = {"scripts/test", "scripts/bench", "scripts/demo"};
  std::map<std::string, int> used;

  std::string apply(const std::string& command) {
    for (const auto& b : builders)
      if (command.rfind(b, 0) == 0 && (command.size() == b.size() || command[b.size()] == ' ')) {
        ++used[b];
        return b + " --help";
      }
    std::string c = command;
    for (const auto& [from, to] : smaller)
      if (const auto at = c.find(from); at != std::string::npos) {
        ++used[from];
        if (!full) c.replace(at, from.size(), to);
      }
    return c;
  }
};

/// The files a command says it writes: the values of -o/--output/--json/--summary/--trajectory/
/// --residuals/--mjcf, and a plot script's positional PNG.
std::vector<std::string> outputs_of(const std::string& command) {
  std::vector<std::string> words;
  std::istringstream in(command);
  for (std::string w; in >> w;) {
    if (w == "#") break;
    if (w == "|") return {};  // a pipeline: its output is the pipe's
    words.push_back(w);
  }
  if (std::find(words.begin(), words.end(), "--dry-run") != words.end()) return {};
  std::vector<std::string> out;
  const std::vector<std::string> flags = {"-o", "--output", "--json", "--summary", "--trajectory", "--residuals", "--mjcf"};
  const bool sweep_script = !words.empty() && words[0].find("scripts/sweep-") != std::string::npos;
  for (std::size_t i = 0; i + 1 < words.size(); ++i) {
    if (sweep_script && words[i] == "--") break;  // the sweep's own arguments
    if (std::find(flags.begin(), flags.end(), words[i]) != flags.end() && words[i + 1] != "-" &&
        words[i + 1] != "/dev/stdout")
      out.push_back(words[i + 1]);
  }
  if (!words.empty() && words[0].rfind("scripts/plot-", 0) == 0)
    for (std::size_t i = 1; i < words.size(); ++i)
      if (words[i].size() > 4 && words[i].substr(words[i].size() - 4) == ".png" && words[i - 1].rfind("-", 0) != 0)
        out.push_back(words[i]);
  return out;
}

/// A fresh checkout: data/, docs/ and scripts/ copied, build/tools -> the tools under test,
/// ../shared -> the shared folder when present.
class Checkout {
 public:
  Checkout() {
    fs::create_directories(repo_ / "build");
    for (const char* d : {"data", "docs", "scripts"})
      fs::copy(test::source_dir() / d, repo_ / d, fs::copy_options::recursive | fs::copy_options::copy_symlinks);
    fs::create_directory_symlink(test::tool("gait-plan").parent_path(), repo_ / "build/tools");
    if (test::have_shared()) fs::create_directory_symlink(fs::absolute(test::shared_dir()), tmp_ / "shared");
  }
  const fs::path& root() const { return repo_; }

  test::RunResult run(const std::string& command) const {
    test::write_file(tmp_ / "command.sh", command + "\n");
    return test::run("cd '" + repo_.string() + "' && PATH='" + test::tool("gait-plan").parent_path().string() +
                     "':\"$PATH\" bash -o pipefail '" + (tmp_ / "command.sh").string() + "'");
  }

 private:
  test::TempDir tmp_;
  fs::path repo_ = tmp_ / "repo";
};

bool have_matplotlib() { return test::run("/usr/bin/python3 -c 'import matplotlib'").exit_code == 0; }

void run_examples(const std::vector<Example>& examples, Rules& rules) {
  const bool plots = have_matplotlib();
  for (const auto& e : examples) {
    const Checkout co;
    for (const auto& printed : e.commands) {
      if (printed.find("../shared") != std::string::npos && !test::have_shared()) {
        std::printf("[ SKIPPED  ] %s: %s (../shared absent)\n", e.where.c_str(), printed.c_str());
        continue;
      }
      if (printed.rfind("scripts/plot-", 0) == 0 && !plots) {
        std::printf("[ SKIPPED  ] %s: %s (no matplotlib in /usr/bin/python3)\n", e.where.c_str(), printed.c_str());
        continue;
      }
      const std::string command = rules.apply(printed);
      const auto r = co.run(command);
      EXPECT_EQ(r.exit_code, 0) << e.where << ": " << command << "\n" << r.err;
      const bool warned = r.err.find("warning") != std::string::npos || r.err.find("infeasible") != std::string::npos;
      EXPECT_FALSE(warned) << e.where << ": " << command << "\n" << r.err;
      for (const auto& o : outputs_of(command)) {  // a file, or a study's output folder with files in it
        const fs::path p = co.root() / o;
        EXPECT_TRUE(fs::is_regular_file(p) || (fs::is_directory(p) && !fs::is_empty(p)))
            << e.where << ": " << command << ": no " << o << " written";
      }
    }
  }
}

}  // namespace

// The extraction itself: continuation lines, comments, the example section only.
TEST(Examples, CommandsAreExtractedAsAShellReadsThem) {
  EXPECT_EQ(commands_of({"# a comment", "gait-plan a.json \\", "    --dt 0.01 -o x.csv", "", "  gait-sim run b"}),
            (std::vector<std::string>{"gait-plan a.json --dt 0.01 -o x.csv", "gait-sim run b"}));
  EXPECT_EQ(help_example("tool: text\n\nExamples:\n  a \\\n      b\n  # c\n  d\nMore text\n  e\n"),
            (std::vector<std::string>{"a b", "d"}));
  EXPECT_EQ(help_example("Example (from the repository root):\n  x -o y\n\nExit status"), (std::vector<std::string>{"x -o y"}));
  EXPECT_EQ(outputs_of("gait-plan w.json -o out/t.csv --json p.json"), (std::vector<std::string>{"out/t.csv", "p.json"}));
  EXPECT_EQ(outputs_of("scripts/plot-map map.csv map.png"), (std::vector<std::string>{"map.png"}));
  EXPECT_EQ(outputs_of("scripts/sweep-parallel -j 2 -o m.csv -- w.json --robot r.json -o x"),
            (std::vector<std::string>{"m.csv"}));
  EXPECT_EQ(commands_of({"cat > p.json <<'J'", "{\"a\":", " 1}", "J", "gait-sim run w.json --push p.json"}),
            (std::vector<std::string>{"cat > p.json <<'J'\n{\"a\":\n 1}\nJ", "gait-sim run w.json --push p.json"}));
  EXPECT_TRUE(outputs_of("gait-plan w.json | head").empty());
  EXPECT_TRUE(outputs_of("scripts/sweep-slurm --dry-run -o m.csv -- w.json").empty());
}

// One test per README block and per --help (GAITKIT_FULL_EXAMPLES=1: the sweeps at full size).
class ExampleRuns : public ::testing::TestWithParam<Source> {};

TEST_P(ExampleRuns, AsPrinted) {
  const Example e = example_at(GetParam());
  ASSERT_FALSE(e.commands.empty()) << e.where << ": no command";
  Rules rules;
  run_examples({e}, rules);
}

INSTANTIATE_TEST_SUITE_P(Docs, ExampleRuns, ::testing::ValuesIn(all_sources()),
                         [](const ::testing::TestParamInfo<Source>& info) {
                           std::string name = info.param.name;
                           for (char& c : name)
                             if (!std::isalnum(static_cast<unsigned char>(c))) c = '_';
                           return name;
                         });

TEST(Examples, EveryReadmeAndEveryHelpHasExamples) {
  for (const char* r : kReadmes) {
    const auto blocks = readme_examples(r);
    EXPECT_FALSE(blocks.empty()) << r;
    for (const auto& b : blocks) EXPECT_FALSE(b.commands.empty()) << b.where << ": an empty block";
  }
  std::size_t readme_commands = 0;
  for (const auto& b : readme_examples("README.md")) readme_commands += b.commands.size();
  EXPECT_GE(readme_commands, 20u);
  for (const std::string h : kHelps) {
    const auto r = test::run(help_command(h));
    EXPECT_EQ(r.exit_code, 0) << h;
    EXPECT_FALSE(help_example(r.out).empty()) << h << " --help shows no example:\n" << r.out;
  }
}

// Every rule of what is not run as printed still matches a printed command.
TEST(Examples, EveryExceptionMatchesAPrintedCommand) {
  Rules rules;
  for (const auto& s : all_sources())
    for (const auto& c : example_at(s).commands) rules.apply(c);
  for (const auto& b : rules.builders) EXPECT_GT(rules.used[b], 0) << b << ": no command left to replace";
  for (const auto& r : rules.smaller) EXPECT_GT(rules.used[r.first], 0) << r.first << ": no command left to shrink";
}

// The scripts table of README.md lists every script (it said the fit stage was skipped
// long after gait-fit existed).
TEST(Examples, EveryScriptIsInTheReadmeTable) {
  const std::string readme = test::read_file(test::source_dir() / "README.md");
  for (const auto& e : fs::directory_iterator(test::source_dir() / "scripts"))
    EXPECT_TRUE(std::regex_search(readme, std::regex("\\| (`scripts/[a-z-]+`, )*`scripts/" + e.path().filename().string() + "[` ]")))
        << "scripts/" << e.path().filename().string() << " is not in README.md's scripts table";
  EXPECT_EQ(readme.find("skipped until"), std::string::npos);
}
