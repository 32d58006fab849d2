// gait-fit: identify the estimator LPF cut-off and the feedback poles from push logs.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <cstdio>
#include <memory>

#include "gaitkit/fit/fit_json.h"
#include "gaitkit/fit/log.h"
#include "gaitkit/fit/problems.h"
#include "gaitkit/io/cli.h"
#include "gaitkit/io/output.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot_json.h"

using namespace gaitkit;

int main(int argc, char** argv) {
  return io::run_tool("gait-fit", [&]() -> int {
    CLI::App app{
        "Example:\n"
        "  gait-sim run data/plans/straight.json --robot data/robots/robot.json --push push.json \\\n"
        "      --strategy feedback --force-noise 3 --imu-noise 0.05 -o log.csv\n"
        "  gait-fit joint log.csv -o fit.json --residuals res.csv && scripts/plot-fit res.csv -o fit.png\n\n"
        "gait-fit: identify the parameters of the estimator and the disturbance feedback of Morisawa et al.\n"
        "2010 (corrected, ERRATA E1, E10, E11) from recorded pushes, with Ceres.\n"
        "  lpf    cut-off g_LPF of (25) (and a pure delay with --delay) from the raw F_ext (24) rebuilt from\n"
        "         the logged sensors and the logged filtered F_ext (or p_dis)\n"
        "  poles  feedback poles from x_dis, xdot_dis, p_dis and the commanded ZMP (gains (6)-(9))\n"
        "  joint  output error: estimator + feedback (+ LIPM) simulated from the logged sensors, fitted to\n"
        "         the ZMP command (zmp_cmd), the measured ZMP (zmp) or the COG (com); logs share parameters\n"
        "Logs: gait-sim CSVs (robot and walk from the sidecar LOG.meta.json; its controller block is never\n"
        "read) or any CSV with --map (signal=column[:unit][*scale],... or a gaitkit.logmap/1 file).\n"
        "Exit codes: 0 ok, 2 bad input, 3 the fit did not converge (fit.json is still written).\n"};
    std::string problem;
    std::vector<std::string> logs;
    std::string robot_file, walk_file, map_arg, out = "-", residuals, loss = "huber", target = "auto", shape = "auto";
    std::string window, zmp_source = "auto", gains = "sampled", cmd_timing = "before";
    bool no_sidecar = false, delay = false, no_push_check = false, quiet = false;
    double max_delay = 0.05, push_threshold = 0, max_rel = 0.5, shooting = 0.5;
    int max_iter = 100, zmp_lag = 1;
    using fit::ProblemKind;
    // the options of some problems only (the others apply to every problem)
    std::vector<std::pair<CLI::Option*, std::vector<ProblemKind>>> scoped;
    auto only = [&](CLI::Option* o, std::vector<ProblemKind> problems) { scoped.push_back({o, std::move(problems)}); };
    const std::vector<ProblemKind> lpf{ProblemKind::Lpf}, joint{ProblemKind::Joint};
    const std::vector<ProblemKind> feedback{ProblemKind::Poles, ProblemKind::Joint};
    app.add_option("PROBLEM", problem, "lpf, poles or joint")->required()->check(CLI::IsMember({"lpf", "poles", "joint"}));
    app.add_option("LOG", logs, "log CSV files (several logs share the parameters)")->required();
    app.add_option("--robot", robot_file, "robot document (gaitkit.robot/1); default: the sidecar's");
    app.add_option("--walk", walk_file, "the walk (gaitkit.footsteps/1): COG heights, omega, gravity; default: the sidecar's");
    app.add_option("--map", map_arg, "column map: gaitkit.logmap/1 file, or signal=column[:unit][*scale],...");
    app.add_flag("--no-sidecar", no_sidecar, "ignore LOG.meta.json");
    app.add_option("-o,--output", out, "fit document (gaitkit.fit/1), or - for stdout (default)");
    app.add_option("--residuals", residuals, "residual CSV: measured, fitted and residual per channel");
    app.add_option("--loss", loss, "robust loss: huber[:k] (default k 1.345), cauchy[:k] (2.385) or none; k in robust sigmas");
    only(app.add_option("--target", target,
                        "lpf: auto, fext or pdis; joint: auto (zmp_cmd if logged, else zmp, else com) or a list of "
                        "zmp_cmd|zmp, com"),
         {ProblemKind::Lpf, ProblemKind::Joint});
    only(app.add_option("--zmp-lag", zmp_lag, "joint --target zmp: samples from a ZMP command to its measurement (gait-sim: 1)")
             ->check(CLI::NonNegativeNumber),
         joint);
    only(app.add_option("--zmp-source", zmp_source,
                        "joint --target zmp: measured ZMP from the ankle wrenches and the walk's contacts (wrenches), "
                        "the log's zmp columns (log), or auto (wrenches when the walk is known)")
             ->check(CLI::IsMember({"auto", "wrenches", "log"})),
         joint);
    only(app.add_option("--shooting", shooting,
                        "joint --target com: restart the simulated COG from the logged state every so many s (0: never)")
             ->check(CLI::NonNegativeNumber),
         joint);
    only(app.add_option("--gains", gains,
                        "poles, joint: poles -> gains of the controller: sampled (sampled-data gains placing the poles "
                        "exactly at the control period, as gait-sim) or continuous (formula (9))")
             ->check(CLI::IsMember({"sampled", "continuous"})),
         feedback);
    only(app.add_option("--cmd-timing", cmd_timing,
                        "poles, joint: the logged ZMP command is p_ideal + pd before (gait-sim) or after the tick's "
                        "update pd += u dt")
             ->check(CLI::IsMember({"before", "after"})),
         feedback);
    only(app.add_flag("--delay", delay, "lpf: also fit a pure delay (whole samples, 0..--max-delay)"), lpf);
    only(app.add_option("--max-delay", max_delay, "lpf: longest delay scanned, s")->check(CLI::NonNegativeNumber), lpf);
    only(app.add_option("--shape", shape, "poles, joint: real, complex (one conjugate pair) or auto (both, lower cost)")
             ->check(CLI::IsMember({"auto", "real", "complex"})),
         feedback);
    app.add_option("--window", window, "fit only samples with a <= t <= b: a:b (s)");
    only(app.add_flag("--no-push-check", no_push_check, "poles, joint: report the poles even when no push is detected"),
         feedback);
    app.add_option("--push-threshold", push_threshold, "push detection threshold on the 50 ms mean of F_ext, N (0: auto)")
        ->check(CLI::NonNegativeNumber);
    app.add_option("--max-rel-std", max_rel, "a parameter whose std exceeds this fraction of its value is not identified")
        ->check(CLI::PositiveNumber);
    app.add_option("--max-iterations", max_iter, "Ceres iterations per solve")->check(CLI::PositiveNumber);
    app.add_flag("-q,--quiet", quiet, "no progress on stderr");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e) == 0 ? 0 : io::kExitInput;
    }

    const ProblemKind kind = fit::problem_from_string(problem);
    for (const auto& [option, problems] : scoped)
      if (option->count() > 0 && std::find(problems.begin(), problems.end(), kind) == problems.end())
        throw InputError(std::string("gait-fit: ") + option->get_name() + " is an option of the " +
                         fit::to_string(problems[0]) +
                         (problems.size() > 1 ? std::string(" and ") + fit::to_string(problems[1]) + " problems"
                                              : std::string(" problem")) +
                         ", not of " + fit::to_string(kind));
    fit::FitOptions opt;
    opt.common.loss = io::for_flag("--loss", [&] { return fit::loss_from_string(loss); });
    opt.common.push_threshold = push_threshold;
    opt.common.max_relative_std = max_rel;
    opt.common.max_iterations = max_iter;
    if (!window.empty()) io::for_flag("--window", [&] { fit::set_window(opt.common, window); });
    if (!quiet) opt.common.progress = [](const std::string& s) { std::fprintf(stderr, "gait-fit: %s\n", s.c_str()); };
    if (kind == ProblemKind::Lpf) opt.lpf.target = io::for_flag("--target", [&] { return fit::lpf_target_from_string(target); });
    opt.lpf.fit_delay = delay;
    opt.lpf.max_delay = max_delay;
    opt.feedback.sampled_gains = gains == "sampled";
    opt.feedback.cmd_before_update = cmd_timing == "before";
    if (shape == "real") opt.feedback.shape = fit::PoleShape::Real;
    if (shape == "complex") opt.feedback.shape = fit::PoleShape::Complex;
    opt.feedback.require_push = !no_push_check;
    if (kind == ProblemKind::Joint) opt.joint.targets = io::for_flag("--target", [&] { return fit::targets_from_string(target); });
    opt.joint.zmp_lag = zmp_lag;
    opt.joint.zmp_source = zmp_source == "wrenches" ? fit::ZmpSource::Wrenches
                           : zmp_source == "log"    ? fit::ZmpSource::Log
                                                    : fit::ZmpSource::Auto;
    opt.joint.shooting = shooting;
    const auto& progress = opt.common.progress;

    fit::ReadOptions ro;
    ro.sidecar = !no_sidecar;
    std::unique_ptr<fit::LogMap> map;
    if (!map_arg.empty()) {
      map = std::make_unique<fit::LogMap>(fit::load_map(map_arg));
      ro.map = map.get();
    }
    if (!robot_file.empty()) ro.robot = robot::load_robot(robot_file), ro.robot_source = robot_file;
    if (!walk_file.empty()) ro.walk = plan::load_footsteps(walk_file), ro.walk_source = walk_file;
    std::vector<fit::Log> data;
    for (std::size_t i = 0; i < logs.size(); ++i) {
      if (progress && logs.size() > 2) progress("reading log " + std::to_string(i + 1) + "/" + std::to_string(logs.size()));
      data.push_back(fit::read_log(logs[i], ro));
      if (!data.back().robot)  // every problem needs the mass
        throw InputError(data.back().source + ": no robot model (" +
                         (no_sidecar ? "--no-sidecar ignores " + logs[i] + ".meta.json"
                                     : "no sidecar " + logs[i] + ".meta.json with a robot") +
                         "): give --robot");
    }
    const fit::FitResult res = fit::fit(kind, data, opt);

    io::OutputFile doc(out);
    doc.write(fit::fit_to_json(res, opt).dump(2) + "\n");
    std::unique_ptr<io::OutputFile> res_out;
    if (!residuals.empty()) {
      res_out = std::make_unique<io::OutputFile>(residuals);
      fit::write_residual_csv(res, *res_out);
    }
    doc.commit();
    if (res_out) res_out->commit();
    if (!res.converged)
      throw NumericalError(std::string(fit::to_string(kind)) + " fit did not converge (" + res.termination + ": " +
                           res.message + ")");
    return 0;
  });
}
