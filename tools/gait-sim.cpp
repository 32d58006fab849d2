// gait-sim: closed-loop push simulation, strategy comparison and recovery maps.
#include <CLI/CLI.hpp>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <sstream>
#include <thread>

#include "gaitkit/io/cli.h"
#include "gaitkit/io/cli11.h"
#include "gaitkit/io/csv.h"
#include "gaitkit/io/interrupt.h"
#include "gaitkit/io/output.h"
#include "gaitkit/io/progress.h"
#include "gaitkit/io/warning.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/react/timing_flags.h"
#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/feasibility.h"
#include "gaitkit/sim/plant_choice.h"
#include "gaitkit/sim/sweep.h"
#include "gaitkit/sim/sweep_part.h"

namespace {

using namespace gaitkit;

control::Poles parse_poles(const std::string& text) {
  return io::for_flag("--poles", [&] { return sim::parse_poles(text); });
}

// One warning for the cells whose executed walk is infeasible (their outcome says so).
void warn_infeasible_cells(const std::vector<sim::SweepCell>& cells) {
  const auto n = std::count_if(cells.begin(), cells.end(), [](const auto& c) { return c.outcome == sim::Outcome::Infeasible; });
  if (n > 0)
    io::warn(std::to_string(n) + " of " + std::to_string(cells.size()) +
             " cells executed an infeasible walk (outcome infeasible: crossing, overlapping soles, reach or step limits)");
}

struct Common {
  std::string walk, robot;
  double dt = 0.001, lpf = 20, lock = 0.2, fall = 0.25, settle = 1.0, force_std = 0, torque_std = 0, imu_std = 0;
  double imu_bias = 0, force_delay = 0, imu_delay = 0;
  std::string poles, strategy = "combined", com_acceleration = "imu";
  bool limit = false, no_step_limits = false;
  double max_dev = 0.25;
  react::TimingLimits timing;
  int window = 3;
  std::uint64_t seed = 1;
  sim::PlantChoice plant;

  void add(CLI::App* app, bool strategy_list) {
    using io::cli::non_negative, io::cli::positive;
    app->add_option("WALK", walk, "rest walk (gaitkit.footsteps/1), or - for stdin")->required();
    app->add_option("--robot", robot, "robot document (gaitkit.robot/1)")->required();
    app->add_option("--dt", dt, "control period, s (must divide the phases)")->check(positive());
    app->add_option("--poles", poles, "feedback poles a,b,c (default -0.5,-omega,-20)");
    app->add_flag("--limit-poles", limit, "use the limit {0, -omega, -inf} of (10)");
    app->add_option("--lpf-cutoff", lpf, "estimator low-pass cut-off, rad/s")->check(positive());
    app->add_option("--strategy", strategy, strategy_list ? "strategies, comma separated: combined,feedback,step,none,timing"
                                                          : "combined, feedback, step, none or timing");
    app->add_option("--lock", lock, "swing-foot lock before landing, s")->check(non_negative());
    app->add_option("--max-deviation", max_dev, "bound on step modifications per axis, m (0: the steps cannot move)")
        ->check(non_negative());
    app->add_flag("--no-step-limits", no_step_limits,
                  "reactive steps without the robot's kinematic step limits (the paper's QP: a step may cross or overlap "
                  "the stance foot, and the run's outcome is then infeasible)");
    react::add_timing_flags(app, timing);
    app->add_option("--window", window, "free steps of the reactive window")
        ->check(io::cli::integer_at_least(2, "the QP needs at least two free steps"));
    app->add_option("--fall-distance", fall, "COG deviation declared a fall, m")->check(positive());
    app->add_option("--settle", settle, "simulated time after the plan, s")->check(non_negative());
    app->add_option("--force-noise", force_std, "F/T force noise std, N")->check(non_negative());
    app->add_option("--torque-noise", torque_std, "F/T torque noise std, N m")->check(non_negative());
    app->add_option("--imu-noise", imu_std, "IMU noise std, m/s^2")->check(non_negative());
    app->add_option("--imu-bias", imu_bias, "IMU bias, m/s^2")->check(io::cli::number());
    app->add_option("--force-delay", force_delay, "F/T delay, s")->check(non_negative());
    app->add_option("--imu-delay", imu_delay, "IMU delay, s")->check(non_negative());
    app->add_option("--com-acceleration", com_acceleration,
                    "acceleration of the estimator (24): imu (the IMU's, the paper) or kinematic (the IMU's plus the COG's "
                    "relative acceleration from the joint encoders; the same on the LIPM plant); logged as imu_a*")
        ->check(CLI::IsMember({"imu", "kinematic"}))
        ->capture_default_str();
    app->add_option("--seed", seed, "noise seed")->check(io::cli::integer_at_least(0));
    app->add_option("--plant", plant.name, "what the controller runs on: lipm (the LIPM it assumes) or mujoco (the multibody model)")
        ->check(CLI::IsMember({"lipm", "mujoco"}))
        ->capture_default_str();
    app->add_option("--model", plant.model, "MuJoCo model of the robot (gait-robot describe --mjcf), with --plant mujoco");
    app->add_option_function<std::string>(
           "--stabilizer", [this](const std::string& v) { plant.stabilizer = v == "on"; },
           "the multibody plant's ground-reaction stabiliser and angular-momentum compensation: on (default) or off "
           "(the plant without them, for comparison), with --plant mujoco")
        ->check(CLI::IsMember({"on", "off"}));
  }
  sim::SimConfig config() const {
    sim::SimConfig c;
    c.dt = dt;
    if (!poles.empty()) c.poles = parse_poles(poles);
    c.limit_poles = limit;
    c.lpf_cutoff = lpf;
    c.lock = lock;
    c.max_deviation = max_dev;  // 0: no step may move
    c.step_limits = !no_step_limits;
    c.window = window;
    react::check_timing_flags(timing);
    c.timing = timing;
    c.fall_distance = fall;
    c.settle = settle;
    c.sensors.force = {force_std, 0, force_delay};
    c.sensors.torque = {torque_std, 0, force_delay};
    c.sensors.imu = {imu_std, imu_bias, imu_delay};
    c.sensors.seed = seed;
    c.sensors.com_acceleration = sim::com_acceleration_from_string(com_acceleration);
    return c;
  }
};
// gait-sim run: one walk, an optional push -> log CSV + sidecar, summary.
struct RunCommand {
  Common c;
  std::string push_file, log_out, summary_out;
  std::optional<double> max_step;
  bool strict = false;

  void add(CLI::App* app) {
    c.add(app, false);
    app->add_option("--push", push_file, "push (gaitkit.push/1, simulation form)");
    app->add_option("-o,--output", log_out, "log CSV (a sidecar LOG.meta.json is written beside it)");
    app->add_option("--summary", summary_out, "summary JSON, or - for stdout (default when no log goes there)");
    app->add_option("--max-step", max_step, "reach: longest step, m, checked and kept by the reactive steps (default: the robot's max_step)")
        ->check(io::cli::positive());
    app->add_flag("--strict", strict, "an infeasible walk (before or after the reactive steps) is an error: exit 3");
  }

  int operator()() {
    if (summary_out.empty()) summary_out = io::is_stdout_path(log_out) ? "" : "-";
    io::check_outputs({{"-o", log_out}, {"--summary", summary_out}},
                      {{"WALK", c.walk}, {"--robot", c.robot}, {"--push", push_file}, {"--model", c.plant.model}});
    const plan::FootstepsDocument doc = plan::load_footsteps_document(c.walk);
    const plan::Footsteps& walk = doc.walk;
    robot::Robot robot = robot::load_robot(c.robot);
    if (max_step) robot.max_step = *max_step;  // the reach checked and kept by the reactive steps
    sim::SimConfig cfg = c.config();
    cfg.strategy = io::for_flag("--strategy", [&] { return sim::strategy_from_string(c.strategy); });
    // the walk as given (its ideal ZMP on the robot's soles), before anything is written
    const plan::Plan ideal = plan::plan_analytic(walk);
    io::for_flag("--dt", [&] { sim::check_control_period(ideal, cfg.dt); });
    const sim::FeasibilityOptions fopt = sim::feasibility_options(&robot, c.robot, max_step);
    sim::Feasibility feasibility = sim::check_feasibility(walk, &ideal, fopt);
    sim::report_feasibility(feasibility, strict);
    std::optional<sim::SimPush> push;
    if (!push_file.empty())
      push = sim::sim_push_from_document(io::load_document(push_file, "push"), push_file, plan::plan_analytic(walk));
    std::unique_ptr<io::OutputFile> log;
    std::unique_ptr<io::CsvWriter> csv;
    if (!log_out.empty()) {
      log = std::make_unique<io::OutputFile>(log_out);
      csv = std::make_unique<io::CsvWriter>(*log, sim::log_header());
    }
    sim::check_plant_choice(c.plant);
    sim::ClosedLoop loop(walk, robot, cfg);
    const std::unique_ptr<sim::Plant> body =
        sim::make_plant(c.plant, robot, walk, cfg.dt, cfg.sensors, push ? push->height : 0.0);
    const sim::SimResult res =
        loop.run(*body, push, csv ? sim::TickSink([&](const sim::Tick& t) { sim::write_log_row(*csv, t); }) : sim::TickSink());
    if (!res.modified_steps.empty()) {  // the steps the reactive stepping moved (its ZMP is the plant's, saturated)
      sim::Feasibility moved = feasibility;
      moved.violations = res.step_violations;  // the closed loop's check of the executed walk
      sim::report_feasibility(moved, strict);
      feasibility.violations.insert(feasibility.violations.end(), moved.violations.begin(), moved.violations.end());
    }
    std::unique_ptr<io::OutputFile> meta, summary;
    if (log && !log->is_stdout()) {
      meta = std::make_unique<io::OutputFile>(log_out + ".meta.json");
      io::Json m = sim::log_meta_json(walk, robot, push, cfg, res, doc.extra);
      m["plant"] = sim::plant_identity(c.plant);  // the MuJoCo model file and its hash
      meta->write(m.dump(2) + "\n");
    }
    if (!summary_out.empty()) {
      summary = std::make_unique<io::OutputFile>(summary_out);
      io::Json j = sim::summary_to_json(res, cfg, robot, push);
      j["feasibility"] = sim::feasibility_to_json(feasibility);
      summary->write(j.dump(2) + "\n");
    }
    if (csv) csv->flush();
    if (log) log->commit();
    if (meta) meta->commit();
    if (summary) summary->commit();
    return 0;
  }
};

// gait-sim sweep: a recovery map over a grid of pushes, or one shard of it.
struct SweepCommand {
  Common c;
  std::string impulse = "20", onset = "0", direction = "0", duration = "0.1", lpf_list, poles_list, map_out = "-";
  std::string profile = "rectangle", shard_text;
  int ref_step = 3;
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  bool quiet = false, full_length = false, resume = false, capturability = false;
  double progress_interval = 10, push_height = 0;
  int capture_steps = 3;
  CLI::Option* capture_steps_option = nullptr;

  void add(CLI::App* sweep) {
    c.add(sweep, true);
    sweep->add_option("--impulse", impulse, "impulses a:b:n or list, N s");
    sweep->add_option("--onset", onset, "onsets after the start of the reference single support, a:b:n or list, s");
    sweep->add_option("--direction", direction, "directions, degrees from +x towards +y");
    sweep->add_option("--duration", duration, "push durations, s");
    sweep->add_option("--profile", profile, "rectangle or half-sine")->check(CLI::IsMember({"rectangle", "half-sine"}));
    sweep->add_option("--push-height", push_height,
                      "m above the soles where the pushes act on the multibody robot (default 0: at its root body's "
                      "COM), with --plant mujoco")
        ->check(io::cli::non_negative());
    sweep->add_option("--sweep-lpf", lpf_list, "sweep the LPF cut-off too, rad/s");
    sweep->add_option("--sweep-poles", poles_list, "sweep pole triples 'a,b,c;a,b,c;...'");
    sweep->add_option("--reference-step", ref_step, "onsets are relative to the single support on this step");
    sweep->add_option("--threads", threads, "worker threads (default: all cores)")->check(CLI::PositiveNumber);
    sweep->add_option("--shard", shard_text,
                      "run shard i/N only (cells i, i+N, ...; 0 <= i < N) and write a part for gait-sim merge");
    sweep->add_flag("--resume", resume,
                    "continue from OUTPUT.resume, the state an interrupted run (SIGINT, SIGTERM) saved: run only the "
                    "missing cells");
    sweep->add_flag("--capturability", capturability,
                    "also write capturable_steps per cell: the smallest N <= --capture-steps with which the push is "
                    "N-step capturable for the LIPM under the controller's limits (--max-deviation, --lock, the soles, "
                    "the walk's timing), whatever the controller; empty when it is not");
    capture_steps_option = sweep->add_option("--capture-steps", capture_steps, "N_max of --capturability")
        ->check(io::cli::integer_at_least(0))
        ->capture_default_str();
    sweep->add_flag("--full-length", full_length, "run every cell to its end or fall (no early stop; the same map)");
    sweep->add_flag("-q,--quiet", quiet, "no progress on stderr");
    sweep->add_option("--progress-interval", progress_interval,
                      "seconds between progress lines when stderr is not a terminal (default 10)")
        ->check(CLI::NonNegativeNumber);
    sweep->add_option("-o,--output", map_out, "map CSV (a part CSV with --shard), or - for stdout (default)");
  }

  sim::SweepAxes axes_of(const plan::Footsteps& walk) const {
    sim::SweepAxes axes;
    const auto range = [](const char* flag, const std::string& text) {
      return io::for_flag(flag, [&] { return sim::parse_range(text); });
    };
    axes.impulse = range("--impulse", impulse);
    axes.onset = range("--onset", onset);
    axes.direction_deg = range("--direction", direction);
    axes.duration = range("--duration", duration);
    for (double d : axes.duration)
      if (!(d > 0)) throw InputError("--duration: push durations must be positive");
    for (double j : axes.impulse)
      if (!(j >= 0)) throw InputError("--impulse: impulses must be non-negative");
    if (!lpf_list.empty()) axes.lpf_cutoff = range("--sweep-lpf", lpf_list);
    if (!poles_list.empty()) {
      std::stringstream ss(poles_list);
      std::string triple;
      while (std::getline(ss, triple, ';')) axes.poles.push_back(parse_poles(triple));
    }
    axes.strategy.clear();
    std::stringstream ss(c.strategy);
    std::string st;
    while (std::getline(ss, st, ','))
      axes.strategy.push_back(io::for_flag("--strategy", [&] { return sim::strategy_from_string(st); }));
    axes.reference_step = ref_step;
    const plan::Plan plan = plan::plan_analytic(walk);
    io::for_flag("--reference-step", [&] { sim::reference_onset(plan, ref_step); });
    io::for_flag("--dt", [&] { sim::check_control_period(plan, c.dt); });
    io::for_flag("--onset", [&] { sim::check_sweep_onsets(plan, axes); });
    axes.profile = profile == "rectangle" ? sim::Profile::Rectangle : sim::Profile::HalfSine;
    if (capture_steps_option->count() > 0 && !capturability)
      throw InputError("--capture-steps: only with --capturability");
    if (capturability) axes.capturability = capture_steps;
    if (push_height > 0 && c.plant.name != "mujoco") throw InputError("--push-height: only with --plant mujoco");
    axes.push_height = push_height;
    return axes;
  }

  int operator()() {
    const plan::Footsteps walk = plan::load_footsteps(c.walk);
    const robot::Robot robot = robot::load_robot(c.robot);
    const sim::SweepAxes axes = axes_of(walk);
    const sim::SimConfig base = c.config();
    const std::size_t total = sim::sweep_size(axes);
    const bool sharded = !shard_text.empty();
    const sim::Shard shard = sharded ? io::for_flag("--shard", [&] { return sim::parse_shard(shard_text); }) : sim::Shard{};
    sim::check_plant_choice(c.plant);
    const std::string fingerprint = sim::sweep_fingerprint(walk, robot, axes, base, sim::plant_identity(c.plant));
    const std::string state_path = map_out + ".resume";
    if (resume && map_out == "-") throw InputError("--resume: needs -o FILE (the resume state is FILE.resume)");
    std::vector<sim::SweepCell> cells;  // done, by index
    if (resume && std::filesystem::exists(state_path))
      cells = sim::resumed_cells(sim::load_sweep_part(state_path), fingerprint, total, shard);
    std::vector<std::size_t> todo;
    {
      std::size_t r = 0;
      for (std::size_t i : sim::shard_cells(total, shard)) {
        while (r < cells.size() && cells[r].index < i) ++r;
        if (r == cells.size() || cells[r].index != i) todo.push_back(i);
      }
    }
    io::OutputFile out(map_out);
    io::Progress progress(stderr, "gait-sim sweep", cells.size() + todo.size(), cells.size(), ::isatty(2) == 1,
                          progress_interval);
    io::InterruptScope interrupt;
    sim::SweepOptions opt;
    opt.threads = threads;
    opt.plant = c.plant;
    opt.early_stop = !full_length;
    opt.interrupt = &io::InterruptScope::flag();
    if (!quiet) opt.progress = [&](std::size_t done) { progress.update(done); };
    std::vector<sim::SweepCell> fresh = sim::run_sweep_cells(walk, robot, axes, base, todo, opt);
    if (!quiet) progress.finish();
    cells.insert(cells.end(), fresh.begin(), fresh.end());
    std::sort(cells.begin(), cells.end(), [](const auto& a, const auto& b) { return a.index < b.index; });
    sim::SweepPart part{fingerprint, total, shard, true, sim::SweepColumns::of(axes), std::move(cells), map_out};
    if (const int sig = io::InterruptScope::signal()) {
      part.complete = false;
      const std::size_t n = part.rows.size(), of = sim::shard_size(total, shard);
      if (map_out == "-") {
        std::fprintf(stderr, "gait-sim sweep: interrupted by %s: %zu of %zu cells done and lost (-o - keeps no resume state)\n",
                     io::signal_name(sig).c_str(), n, of);
      } else {
        io::OutputFile state(state_path);
        sim::write_sweep_part(part, state);
        state.commit();
        std::fprintf(stderr, "gait-sim sweep: interrupted by %s: %zu of %zu cells saved in %s; the same command with --resume finishes it\n",
                     io::signal_name(sig).c_str(), n, of, state_path.c_str());
      }
      return io::exit_status_for_signal(sig);  // (the output's temporary file goes with `out`)
    }
    warn_infeasible_cells(part.rows);
    if (sharded)
      sim::write_sweep_part(part, out);
    else
      sim::write_sweep_csv(part.rows, out, part.columns);
    out.commit();
    if (map_out != "-") std::filesystem::remove(state_path);
    return 0;
  }
};

// gait-sim merge: the map of a sharded sweep from its parts.
struct MergeCommand {
  std::vector<std::string> parts;
  std::string map_out = "-";

  void add(CLI::App* app) {
    app->add_option("PART", parts, "the parts of one sweep (gait-sim sweep --shard i/N -o PART), every shard once")
        ->required();
    app->add_option("-o,--output", map_out, "map CSV, or - for stdout (default)");
  }

  int operator()() {
    std::vector<sim::SweepPart> loaded;
    for (const auto& p : parts) loaded.push_back(sim::load_sweep_part(p));
    const std::vector<sim::SweepCell> cells = sim::merge_sweep_parts(loaded);
    warn_infeasible_cells(cells);
    io::OutputFile out(map_out);
    sim::write_sweep_csv(cells, out, loaded.front().columns);
    out.commit();
    return 0;
  }
};

}  // namespace

int main(int argc, char** argv) {
  return io::run_tool("gait-sim", [&]() -> int {
    CLI::App app{
        "gait-sim: closed-loop push simulation (Morisawa et al. 2010, corrected), strategy comparison, recovery maps.\n\n"
        "Examples:\n"
        "  gait-sim run data/plans/straight.json --robot data/robots/robot.json --push data/pushes/forward.json \\\n"
        "      -o log.csv --summary summary.json\n"
        "  gait-sim sweep data/plans/straight.json --robot data/robots/robot.json --impulse 0:60:5 \\\n"
        "      --onset 0:0.8:5 --direction 0,90 --strategy combined,feedback -q -o map.csv\n"
        "  gait-sim sweep data/plans/straight.json --robot data/robots/robot.json --impulse 0:60:5 \\\n"
        "      --onset 0:0.8:5 --shard 0/2 -q -o part-0.csv    # shard 0 of 2, here or on another machine\n"
        "  gait-sim sweep data/plans/straight.json --robot data/robots/robot.json --impulse 0:60:5 \\\n"
        "      --onset 0:0.8:5 --shard 1/2 -q -o part-1.csv\n"
        "  gait-sim merge part-0.csv part-1.csv -o map.csv    # = the unsharded map\n"
        "Each command has its own --help.\n"};
    io::cli::setup(app, "gait-sim");
    app.require_subcommand(1);
    RunCommand run;
    SweepCommand sweep;
    MergeCommand merge;
    CLI::App* run_app = app.add_subcommand("run", "simulate one walk with an optional push");
    run_app->footer(
        "Example:\n"
        "  gait-sim run data/plans/straight.json --robot data/robots/robot.json --push data/pushes/forward.json \\\n"
        "      --strategy combined -o log.csv --summary summary.json\n"
        "The log's sidecar log.csv.meta.json is written beside it; the summary goes to stdout without --summary.");
    run.add(run_app);
    CLI::App* sweep_app = app.add_subcommand("sweep", "recovery map over a grid of pushes (or one shard of it)");
    sweep_app->footer(
        "Example:\n"
        "  gait-sim sweep data/plans/straight.json --robot data/robots/robot.json --impulse 0:60:5 \\\n"
        "      --onset 0:0.8:5 --direction 0,90 --strategy combined,feedback -q -o map.csv\n"
        "  scripts/plot-map map.csv map.png\n"
        "  gait-sim sweep data/plans/straight.json --robot data/robots/robot.json --impulse 0:60:5 \\\n"
        "      --onset 0:0.8:5 --direction 0,90 --strategy combined,feedback --capturability -q -o map.csv\n"
        "  scripts/plot-map map.csv map.png    # with the capturability envelope's boundary");
    sweep.add(sweep_app);
    CLI::App* merge_app = app.add_subcommand("merge", "the map of a sharded sweep from its parts");
    merge_app->footer(
        "Example:\n"
        "  gait-sim sweep data/plans/straight.json --robot data/robots/robot.json --impulse 0:60:5 \\\n"
        "      --onset 0:0.8:5 --shard 0/2 -q -o part-0.csv\n"
        "  gait-sim sweep data/plans/straight.json --robot data/robots/robot.json --impulse 0:60:5 \\\n"
        "      --onset 0:0.8:5 --shard 1/2 -q -o part-1.csv\n"
        "  gait-sim merge part-0.csv part-1.csv -o map.csv");
    merge.add(merge_app);
    if (auto rc = io::cli::parse(app, argc, argv)) return *rc;
    return *run_app ? run() : *sweep_app ? sweep() : merge();
  });
}
