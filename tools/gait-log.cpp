// gait-log: push analysis of recorded experiments (detect and characterise pushes, replay
// the estimator and the selector, export pushes to simulate).
#include <CLI/CLI.hpp>
#include <filesystem>
#include <memory>
#include <set>

#include "gaitkit/fit/log.h"
#include "gaitkit/io/cli.h"
#include "gaitkit/io/cli11.h"
#include "gaitkit/io/output.h"
#include "gaitkit/io/text.h"
#include "gaitkit/log/pushes.h"
#include "gaitkit/log/replay.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/sweep.h"

using namespace gaitkit;

namespace {

// What both commands read: logs, the robot and the walk where no sidecar says them, a column map.
struct Inputs {
  std::vector<std::string> logs;
  std::string robot, walk, map;
  bool no_sidecar = false;

  void add(CLI::App* app, bool many) {
    app->add_option("LOG", logs, many ? "logs: gait-sim CSVs (sidecar LOG.meta.json) or CSVs with --map" : "the log")
        ->required()
        ->expected(1, many ? -1 : 1);
    app->add_option("--robot", robot, "robot document (gaitkit.robot/1); default: the sidecar's");
    app->add_option("--walk", walk, "the walk (gaitkit.footsteps/1); default: the sidecar's");
    app->add_option("--map", map, "column map: gaitkit.logmap/1 file, or signal=column[:unit][*scale],...");
    app->add_flag("--no-sidecar", no_sidecar, "ignore LOG.meta.json");
  }
  std::vector<io::NamedPath> named() const {
    std::vector<io::NamedPath> v{{"--robot", robot}, {"--walk", walk}, {"--map", map}};
    for (const auto& l : logs) v.push_back({"LOG", l});
    return v;
  }
  std::vector<fit::Log> read() const {
    fit::ReadOptions ro;
    ro.sidecar = !no_sidecar;
    std::unique_ptr<fit::LogMap> m;
    if (!map.empty()) m = std::make_unique<fit::LogMap>(fit::load_map(map)), ro.map = m.get();
    if (!robot.empty()) ro.robot = robot::load_robot(robot), ro.robot_source = robot;
    if (!walk.empty()) ro.walk = plan::load_footsteps(walk), ro.walk_source = walk;
    std::vector<fit::Log> out;
    for (const auto& l : logs) out.push_back(fit::read_log(l, ro));
    return out;
  }
};

struct PushesCommand {
  Inputs in;
  std::string out = "-", as_push;
  bool csv = false;
  log::DetectorOptions det;

  void add(CLI::App* app) {
    using io::cli::positive, io::cli::non_negative;
    in.add(app, true);
    app->add_option("-o,--output", out, "gaitkit.pushes/1 document (or the table with --csv), or - for stdout");
    app->add_flag("--csv", csv, "write the table instead: one row per push, units in the header");
    app->add_option("--as-push", as_push, "folder: one gaitkit.push/1 simulation document per push (LOGNAME-pushI.json)");
    app->add_option("--k-sigma", det.k_sigma, "detection threshold in sigmas of the quiet level")->check(positive());
    app->add_option("--k-low", det.k_low, "hysteresis: an event lasts while above this many sigmas")->check(positive());
    app->add_option("--min-force", det.min_force, "smallest detection threshold, N")->check(non_negative());
    app->add_option("--min-duration", det.min_duration, "shortest push above the threshold, s")->check(non_negative());
    app->add_option("--smooth", det.smooth, "centred moving mean for detection and peak, s")->check(non_negative());
  }

  // LOGNAME-pushI.json in the folder, one per push; two logs of one name would collide.
  std::vector<std::pair<std::string, io::Json>> documents(const std::vector<log::LogPushes>& all) const {
    std::vector<std::pair<std::string, io::Json>> docs;
    std::set<std::string> names;
    for (const auto& l : all) {
      const std::string stem = std::filesystem::path(l.source).stem().string();
      for (std::size_t i = 0; i < l.pushes.size(); ++i) {
        const std::string path = (std::filesystem::path(as_push) / (stem + "-push" + std::to_string(i) + ".json")).string();
        if (!names.insert(path).second)
          throw InputError("--as-push: two logs named " + stem + " would both write " + path);
        docs.push_back({path, log::push_document(l.pushes[i])});
      }
    }
    return docs;
  }

  int operator()() {
    io::check_outputs({{"-o", out}}, in.named());
    if (!(det.k_low <= det.k_sigma))
      throw InputError("--k-low: expected at most --k-sigma (" + io::format_number(det.k_sigma) + "), got " +
                       io::format_number(det.k_low));
    const std::vector<fit::Log> logs = in.read();
    std::vector<log::LogPushes> all;
    for (const auto& l : logs) all.push_back(log::analyse_pushes(l, det));
    io::OutputFile o(out);
    if (csv) {
      io::CsvWriter w(o, log::pushes_csv_header());
      for (const auto& l : all) log::write_pushes_csv(w, l);
      w.flush();
    } else {
      o.write(log::pushes_to_json(all, det).dump(2) + "\n");
    }
    std::vector<std::unique_ptr<io::OutputFile>> files;
    if (!as_push.empty())
      for (const auto& [path, doc] : documents(all)) {
        files.push_back(std::make_unique<io::OutputFile>(path));
        files.back()->write(doc.dump(2) + "\n");
      }
    o.commit();
    for (auto& f : files) f->commit();
    return 0;
  }
};

struct ReplayCommand {
  Inputs in;
  std::string out = "-", summary, poles, strategy;
  log::ReplayOverrides o;
  std::optional<double> lpf, lock, max_dev, margin;
  std::optional<int> window;

  void add(CLI::App* app) {
    using io::cli::positive, io::cli::non_negative;
    in.add(app, false);
    app->add_option("-o,--output", out, "timeline CSV, or - for stdout");
    app->add_option("--summary", summary, "decisions (gaitkit.replay/1), or - for stdout (default when -o is a file)");
    app->add_option("--lpf-cutoff", lpf, "estimator low-pass cut-off, rad/s (default: the sidecar's)")->check(positive());
    app->add_option("--poles", poles, "feedback poles a,b,c (default: the sidecar's)");
    app->add_flag("--limit-poles", o.limit_poles, "the limit {0, -omega, -inf} of (10)");
    app->add_option("--strategy", strategy, "combined, feedback, step or none (default: the sidecar's)");
    app->add_option("--lock", lock, "swing-foot lock before landing, s")->check(non_negative());
    app->add_option("--max-deviation", max_dev, "bound on step modifications per axis, m")->check(non_negative());
    app->add_option("--window", window, "free steps of the reactive window")
        ->check(io::cli::integer_at_least(2, "the QP needs at least two free steps"));
    app->add_option("--support-margin", margin, "selector bounds this far inside the support polygon, m (negative: wider)")
        ->check(io::cli::number());
  }

  int operator()() {
    if (summary.empty()) summary = io::is_stdout_path(out) ? "" : "-";
    io::check_outputs({{"-o", out}, {"--summary", summary}}, in.named());
    o.lpf_cutoff = lpf, o.lock = lock, o.max_deviation = max_dev, o.support_margin = margin, o.window = window;
    if (!poles.empty()) o.poles = io::for_flag("--poles", [&] { return sim::parse_poles(poles); });
    if (!strategy.empty()) o.strategy = io::for_flag("--strategy", [&] { return sim::strategy_from_string(strategy); });
    const fit::Log lg = in.read().front();
    std::optional<io::Document> side;
    const std::string side_path = in.logs.front() + ".meta.json";
    std::error_code ec;
    if (!in.no_sidecar && in.logs.front() != "-" && std::filesystem::exists(side_path, ec))
      side = io::load_document(side_path, "");
    const log::ReplaySetup setup = log::replay_setup(lg, side ? &*side : nullptr, o);
    const log::Replay r = log::replay_log(lg, setup.cfg);
    io::OutputFile t(out);
    io::CsvWriter w(t, log::timeline_header());
    for (const auto& tk : r.ticks) log::write_timeline_row(w, tk);
    w.flush();
    std::unique_ptr<io::OutputFile> s;
    if (!summary.empty()) {
      s = std::make_unique<io::OutputFile>(summary);
      s->write(log::replay_summary_json(r, lg, setup).dump(2) + "\n");
    }
    t.commit();
    if (s) s->commit();
    return 0;
  }
};

}  // namespace

int main(int argc, char** argv) {
  return io::run_tool("gait-log", [&]() -> int {
    CLI::App app{
        "Examples:\n"
        "  gait-sim run data/plans/straight.json --robot data/robots/robot.json --push data/pushes/forward.json \\\n"
        "      --force-noise 3 --imu-noise 0.05 -o log.csv --summary summary.json\n"
        "  gait-log pushes log.csv -o pushes.json --as-push pushes\n"
        "  gait-log replay log.csv --lpf-cutoff 10 -o timeline.csv --summary replay.json\n\n"
        "gait-log: push analysis of recorded experiments: where the pushes were, how strong, from which\n"
        "direction, at which point of the step cycle (from the raw F_ext (24) rebuilt from the ankle wrenches\n"
        "and the IMU, never a ground-truth column); what the estimator and the selector made of them, or would\n"
        "have with other parameters; each push as a simulation document for gait-sim run --push.\n"
        "Logs: gait-sim CSVs (robot and walk from the sidecar LOG.meta.json) or any CSV with --map\n"
        "(signal=column[:unit][*scale],... or a gaitkit.logmap/1 file) and --robot, --walk.\n"
        "Each command has its own --help.\n"};
    io::cli::setup(app, "gait-log");
    app.require_subcommand(1);
    PushesCommand pushes;
    ReplayCommand replay;
    CLI::App* p = app.add_subcommand("pushes", "detect and characterise the pushes of logs");
    p->footer(
        "Example:\n"
        "  gait-sim run data/plans/straight.json --robot data/robots/robot.json --push data/pushes/lateral.json \\\n"
        "      --force-noise 3 --imu-noise 0.05 -o log.csv --summary summary.json\n"
        "  gait-log pushes log.csv -o pushes.json --as-push pushes\n"
        "  gait-log pushes log.csv --csv\n"
        "  gait-sim run data/plans/straight.json --robot data/robots/robot.json --push pushes/log-push0.json -o again.csv\n"
        "Detection: k sigma of the quiet level of the 10 ms mean (noise from the log's quiet stretches), hysteresis,\n"
        "minimum duration; onset and end by change points on the raw force; uncertainties from the noise.");
    pushes.add(p);
    CLI::App* r = app.add_subcommand("replay", "re-run the estimator, p_dis, the selector and the reactive step over a log");
    r->footer(
        "Example:\n"
        "  gait-sim run data/plans/straight.json --robot data/robots/robot.json --push data/pushes/forward.json \\\n"
        "      --force-noise 3 --imu-noise 0.05 -o log.csv --summary summary.json\n"
        "  gait-log replay log.csv -o timeline.csv --summary replay.json\n"
        "  gait-log replay log.csv --lpf-cutoff 5 --support-margin 0.02 -o timeline.csv --summary replay.json\n"
        "Parameters not given are the sidecar's (the ones the log was recorded with): the timeline then equals\n"
        "the log's columns. Open loop over the recording: after a decision that differs from the recorded one\n"
        "the recorded motion no longer follows from the replay's decisions.");
    replay.add(r);
    if (auto rc = io::cli::parse(app, argc, argv)) return *rc;
    return *p ? pushes() : replay();
  });
}
