// Plots a paper can use (issue 15, item 8), checked on the figure matplotlib saves: a
// sitecustomize module on PYTHONPATH (written by the test) wraps Figure.savefig and records,
// per figure, the title, every axis' title, labels and scale, the edges of its cell meshes and
// the lowest value drawn, then the script's own code saves the PNG as usual.
//   plot-map: no cell edges on a 50 x 50 map (they hatch it), edges on a coarse one; the
//             default title says what is drawn; --title "" removes it;
//   plot-fit: units in the titles and axis labels;
//   fig2:     the deviations on a symmetric log scale starting at 0, zeros drawn at 0;
//   every plot script takes -o PNG and the PNG positionally.
// Skipped when /usr/bin/python3 has no matplotlib (scripts/setup installs it).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <sstream>

#include "gaitkit/io/json.h"
#include "support/fit_logs.h"
#include "support/test_support.h"

namespace fs = std::filesystem;
using namespace gaitkit;
using test::q;

namespace {

const char* kHook = R"py(
import json, math, os
import matplotlib
matplotlib.use("Agg")
import matplotlib.collections, matplotlib.figure

_save = matplotlib.figure.Figure.savefig

def _lowest(ax):
    ys = [y for line in ax.get_lines() for y in line.get_ydata() if isinstance(y, (int, float)) and math.isfinite(y)]
    return min(ys) if ys else None

def _record(fig, fname, *args, **kwargs):
    axes = []
    for ax in fig.axes:
        meshes = [c for c in ax.collections if isinstance(c, matplotlib.collections.QuadMesh)]
        axes.append({"title": ax.get_title(), "xlabel": ax.get_xlabel(), "ylabel": ax.get_ylabel(),
                     "yscale": ax.get_yscale(), "ylim": list(ax.get_ylim()), "lowest": _lowest(ax),
                     "mesh_edges": [float(max(list(m.get_linewidths()) + [0.0])) for m in meshes]})
    title = fig._suptitle.get_text() if fig._suptitle is not None else None
    with open(os.environ["GAITKIT_PLOT_REPORT"], "a") as f:
        f.write(json.dumps({"file": os.path.basename(str(fname)), "title": title, "axes": axes}) + "\n")
    return _save(fig, fname, *args, **kwargs)

matplotlib.figure.Figure.savefig = _record
)py";

class Plots : public ::testing::Test {
 protected:
  void SetUp() override {
    if (test::run("/usr/bin/python3 -c 'import matplotlib'").exit_code != 0)
      GTEST_SKIP() << "/usr/bin/python3 has no matplotlib (scripts/setup installs python3-matplotlib): test skipped";
    fs::create_directory(tmp_ / "hook");
    test::write_file(tmp_ / "hook/sitecustomize.py", kHook);
  }

  /// Runs a plot script (the system python, the hook on PYTHONPATH); the figures it saved.
  std::vector<io::Json> plot(const std::string& args) {
    fs::remove(tmp_ / "report.jsonl");
    const auto r = test::run("cd " + q(tmp_.path()) + " && GAITKIT_BIN=" + q(test::tool("gait-plan").parent_path()) +
                             " GAITKIT_PLOT_REPORT=" + q(tmp_ / "report.jsonl") + " PYTHONPATH=" + q(tmp_ / "hook") +
                             " PATH=/usr/bin:$PATH " + q(test::source_dir() / "scripts") + "/" + args);
    EXPECT_EQ(r.exit_code, 0) << args << "\n" << r.err;
    std::vector<io::Json> figs;
    std::istringstream in(test::read_file(tmp_ / "report.jsonl"));
    for (std::string l; std::getline(in, l);) figs.push_back(io::Json::parse(l));
    EXPECT_FALSE(figs.empty()) << args << ": no figure saved\n" << r.err;
    return figs;
  }

  /// A recovery map on an n x n grid of impulse x onset (recovered below the line
  /// impulse = limit - 20 onset).
  fs::path map(int n, double limit = 40) {
    const fs::path p = tmp_ / ("map" + std::to_string(n) + "-" + std::to_string(int(limit)) + ".csv");
    std::ostringstream s;
    s << "impulse_ns,onset_s,direction_deg,duration_s,lpf_cutoff_radps,pole1_re,pole2_re,pole3_re,strategy,recovered,"
         "fall_time_s,peak_zmp_deviation_m,modified_steps,replans\n";
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) {
        const double impulse = 60.0 * i / (n - 1), onset = 0.8 * j / (n - 1);
        const bool ok = impulse < limit - 20 * onset;
        s << impulse << "," << onset << ",0,0.1,20,-0.5,-3.5,-20,combined," << ok << "," << (ok ? "" : "3.5") << ",0.1,0,0\n";
      }
    test::write_file(p, s.str());
    return p;
  }

  test::TempDir tmp_;
};

std::string title_of(const io::Json& fig) { return fig["title"].is_null() ? "" : fig["title"].get<std::string>(); }

}  // namespace

TEST_F(Plots, MapsHaveNoCellEdgesWhenFineAndTitlesThatSayWhatIsDrawn) {
  const auto fine = plot("plot-map " + q(map(50)) + " -o fine.png");
  ASSERT_EQ(fine.size(), 1u);
  ASSERT_FALSE(fine[0]["axes"].empty());
  for (const auto& ax : fine[0]["axes"])
    for (const auto& w : ax["mesh_edges"]) EXPECT_EQ(w.get<double>(), 0.0) << "cell edges on a 50 x 50 map";
  EXPECT_EQ(title_of(fine[0]).rfind("recovered or fell after a push, by impulse and onset", 0), 0u) << title_of(fine[0]);
  EXPECT_NE(fine[0]["axes"][0]["title"].get<std::string>().find("combined, direction 0"), std::string::npos);
  EXPECT_TRUE(fs::is_regular_file(tmp_ / "fine.png"));
  const auto coarse = plot("plot-map " + q(map(4)) + " coarse.png --title ''");  // the PNG positionally
  ASSERT_EQ(coarse.size(), 1u);
  double edges = 0;
  for (const auto& ax : coarse[0]["axes"])
    for (const auto& w : ax["mesh_edges"]) edges = std::max(edges, w.get<double>());
  EXPECT_GT(edges, 0.0) << "a 4 x 4 map shows its cells";
  EXPECT_EQ(title_of(coarse[0]), "");
  EXPECT_TRUE(fs::is_regular_file(tmp_ / "coarse.png"));
  EXPECT_EQ(title_of(plot("plot-map " + q(map(4)) + " -o t.png --title 'Fig. 5'")[0]), "Fig. 5");
}

TEST_F(Plots, FitPlotsCarryUnitsInTitlesAndLabels) {
  const fs::path log = test::gait_sim_log(tmp_, "log.csv");
  struct Case {
    std::string problem, unit, estimate;
  };
  for (const Case& c : {Case{"lpf", "[N]", "rad/s"}, Case{"joint", "[m]", "1/s"}}) {
    const auto r = test::run(q(test::tool("gait-fit")) + " " + c.problem + " " + q(log) + " -q -o " +
                             q(tmp_ / (c.problem + ".json")) + " --residuals " + q(tmp_ / (c.problem + ".csv")));
    ASSERT_EQ(r.exit_code, 0) << r.err;
    const auto figs = plot("plot-fit " + c.problem + ".csv --fit " + c.problem + ".json " + c.problem + ".png");  // (after --fit)
    ASSERT_EQ(figs.size(), 1u);
    EXPECT_EQ(title_of(figs[0]).rfind("gait-fit " + c.problem + ": ", 0), 0u) << title_of(figs[0]);
    EXPECT_NE(title_of(figs[0]).find(c.estimate), std::string::npos) << title_of(figs[0]);
    for (const auto& ax : figs[0]["axes"]) {
      EXPECT_NE(ax["ylabel"].get<std::string>().find(c.unit), std::string::npos) << ax.dump();
      if (!ax["title"].get<std::string>().empty())
        EXPECT_NE(ax["title"].get<std::string>().find(c.unit), std::string::npos) << ax.dump();
      if (!ax["xlabel"].get<std::string>().empty()) EXPECT_EQ(ax["xlabel"], "t [s]");
    }
    EXPECT_TRUE(fs::is_regular_file(tmp_ / (c.problem + ".png")));
  }
}

TEST_F(Plots, Fig2DrawsZeroDeviationsAtZero) {
  const auto figs = plot("fig2 -o " + q(tmp_ / "fig2"));
  ASSERT_EQ(figs.size(), 1u);
  int deviation_axes = 0;
  for (const auto& ax : figs[0]["axes"]) {
    if (ax["ylabel"].get<std::string>().rfind("|ZMP - reference| [m]", 0) != 0) continue;
    ++deviation_axes;
    EXPECT_EQ(ax["yscale"], "symlog");
    EXPECT_EQ(ax["ylim"][0].get<double>(), 0.0) << "the axis starts at an exact zero, not a log floor";
    EXPECT_EQ(ax["lowest"].get<double>(), 0.0) << "a zero deviation is drawn as 0";
  }
  EXPECT_EQ(deviation_axes, 2);  // analytic and preview
  EXPECT_TRUE(fs::is_regular_file(tmp_ / "fig2/fig2.png"));
}

TEST_F(Plots, TrajectoryPlotsTakeThePngEitherWay) {
  const auto r = test::run(q(test::tool("gait-plan")) + " " + q(test::source_dir() / "data/plans/straight.json") + " -o " +
                           q(tmp_ / "t.csv"));
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(title_of(plot("plot-trajectory t.csv -o a.png")[0]).rfind("t.csv", 0), 0u);
  plot("plot-trajectory t.csv --no-phases b.png");  // the PNG after an option
  EXPECT_TRUE(fs::is_regular_file(tmp_ / "a.png"));
  EXPECT_TRUE(fs::is_regular_file(tmp_ / "b.png"));
}

// plot-map --pushes: each recorded push (gait-log pushes --csv) lands in the map's cell of
// its impulse and step-cycle onset, on the nearest direction; the table says the map's
// outcome there. A push far from every direction, or without a step cycle, says so; a CSV
// that is not gait-log's is a one-line error, exit 2.
TEST_F(Plots, RecordedPushesAreListedWithTheMapOutcomeOfTheirCell) {
  test::write_file(tmp_ / "pushes.csv",
                   "log,push,onset_s,impulse_ns,direction_deg,phase,step,cycle_time_s\n"
                   "a.csv,0,2.8,15,2,SS,3,0.1\n"     // cell (20 N s, 0 s): recovered (20 < 40)
                   "b.csv,0,3.4,45,-3,SS,3,0.7\n"    // cell (40 N s, 0.8 s): fell (40 > 24)
                   "c.csv,1,2.9,15,120,SS,3,0.1\n"   // 120 deg from the map's only direction
                   "d.csv,0,0.3,15,0,rest,,\n");     // no step cycle
  const std::string env = "cd " + q(tmp_.path()) + " && PYTHONPATH=" + q(tmp_ / "hook") +
                          " GAITKIT_PLOT_REPORT=" + q(tmp_ / "report.jsonl") + " PATH=/usr/bin:$PATH " +
                          q(test::source_dir() / "scripts/plot-map") + " " + q(map(4));
  const auto r = test::run(env + " --pushes pushes.csv -o pushes.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(tmp_ / "pushes.png"));
  EXPECT_NE(r.out.find("a.csv#0"), std::string::npos) << r.out;
  const auto line_of = [&](const std::string& key) {
    const std::size_t at = r.out.find(key);
    return at == std::string::npos ? std::string() : r.out.substr(at, r.out.find('\n', at) - at);
  };
  EXPECT_NE(line_of("a.csv#0").find("direction 0: combined: recovered"), std::string::npos) << line_of("a.csv#0");
  EXPECT_NE(line_of("b.csv#0").find("direction 0: combined: fell"), std::string::npos) << line_of("b.csv#0");
  EXPECT_NE(line_of("c.csv#1").find("no map direction near it"), std::string::npos) << line_of("c.csv#1");
  EXPECT_NE(line_of("d.csv#0").find("no step cycle"), std::string::npos) << line_of("d.csv#0");

  test::write_file(tmp_ / "other.csv", "log,push,impulse_ns\na.csv,0,15\n");
  const auto bad = test::run(env + " --pushes other.csv -o bad.png");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err, "plot-map: other.csv: missing column(s) direction_deg, cycle_time_s in header log,push,impulse_ns "
                     "(expected the CSV of gait-log pushes --csv)\n");
  EXPECT_FALSE(fs::exists(tmp_ / "bad.png"));
}

// --compare OTHER: the other map's recovered boundary on each panel, its fraction and the
// cells only one of the two recovers in the table (4 x 4 grid, impulses 0, 20, 40, 60 N s:
// below 40 - 20 onset this map recovers 20 N s at every onset, the other (30 - 20 onset)
// only at the first two); a map of another grid is refused: exit 2, one line, no PNG.
TEST_F(Plots, CompareCountsTheCellsOnlyOneMapRecovers) {
  const std::string env = "cd " + q(tmp_.path()) + " && PYTHONPATH=" + q(tmp_ / "hook") + " GAITKIT_PLOT_REPORT=" +
                          q(tmp_ / "report.jsonl") + " PATH=/usr/bin:$PATH " + q(test::source_dir() / "scripts/plot-map") +
                          " " + q(map(4));
  const auto r = test::run(env + " --compare " + q(map(4, 30)) + " --compare-label LIPM -o cmp.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(fs::is_regular_file(tmp_ / "cmp.png"));
  std::istringstream in(r.out);
  std::string head, row;
  std::getline(in, head);
  std::getline(in, row);
  std::istringstream h(head), v(row);
  std::vector<std::string> hs, vs;
  for (std::string w; h >> w;) hs.push_back(w);
  for (std::string w; v >> w;) vs.push_back(w);
  ASSERT_EQ(hs, (std::vector<std::string>{"strategy", "direction_deg", "recovered_fraction", "recovered/runs", "infeasible",
                                          "LIPM_fraction", "only_here", "only_LIPM"})) << r.out;
  ASSERT_EQ(vs.size(), hs.size()) << r.out;
  EXPECT_EQ(vs[3], "8/16");
  EXPECT_EQ(vs[4], "0");
  EXPECT_LT(std::stod(vs[5]), std::stod(vs[2]));
  EXPECT_EQ(vs[6], "2");
  EXPECT_EQ(vs[7], "0");
  const auto bad = test::run(env + " --compare " + q(map(5)) + " -o bad.png");
  EXPECT_EQ(bad.exit_code, 2);
  EXPECT_EQ(bad.err, "plot-map: --compare: " + map(5).string() + " is not a sweep of the same grid as " + map(4).string() +
                         " (impulses, onsets, directions, strategies and swept parameters must agree)\n");
  EXPECT_FALSE(fs::exists(tmp_ / "bad.png"));
}

// The paper's claim per direction, from one map with combined and feedback: the cells only
// combined recovers (here 20 N s at the last two onsets: quarters 0 0 1 1) and those only
// feedback recovers (none).
TEST_F(Plots, CombinedIsComparedWithEachOtherStrategy) {
  std::string both = test::read_file(map(4));
  std::string other = test::read_file(map(4, 30));
  other = other.substr(other.find('\n') + 1);
  for (std::size_t at; (at = other.find(",combined,")) != std::string::npos;) other.replace(at, 10, ",feedback,");
  test::write_file(tmp_ / "two.csv", both + other);
  const auto r = test::run("cd " + q(tmp_.path()) + " && PYTHONPATH=" + q(tmp_ / "hook") + " GAITKIT_PLOT_REPORT=" +
                           q(tmp_ / "report.jsonl") + " PATH=/usr/bin:$PATH " + q(test::source_dir() / "scripts/plot-map") +
                           " two.csv -o two.png");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const auto at = r.out.find("combined vs feedback");
  ASSERT_NE(at, std::string::npos) << r.out;
  std::istringstream line(r.out.substr(at, r.out.find('\n', at) - at));
  std::vector<std::string> w;
  for (std::string x; line >> x;) w.push_back(x);
  ASSERT_GE(w.size(), 10u) << r.out;
  EXPECT_EQ(w[3], "0");  // direction
  EXPECT_EQ(w[4], "2");  // only combined
  EXPECT_EQ(w[5], "0");  // only feedback
  EXPECT_EQ(w[6] + " " + w[7] + " " + w[8] + " " + w[9], "0 0 1 1,") << r.out;
  EXPECT_EQ(r.out.find("combined vs step"), std::string::npos) << "no step strategy in the map";
}
