// gait-fit: identify the estimator LPF cut-off and the feedback poles from push logs.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <array>
#include <cstdio>
#include <functional>
#include <memory>

#include "gaitkit/fit/fit_json.h"
#include "gaitkit/fit/log.h"
#include "gaitkit/fit/problems.h"
#include "gaitkit/io/cli.h"
#include "gaitkit/io/cli11.h"
#include "gaitkit/io/output.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot_json.h"

using namespace gaitkit;

namespace {

using fit::ProblemKind;

struct Args {
  std::vector<std::string> logs;
  std::string robot_file, walk_file, map_arg, out = "-", residuals, loss = "huber", target = "auto", shape = "auto";
  std::string time_window, zmp_source = "auto", gains = "sampled", cmd_timing = "before";
  bool no_sidecar = false, delay = false, no_push_check = false, quiet = false;
  double max_delay = 0.05, push_threshold = 0, max_rel = 0.5, shooting = 0.5;
  int max_iter = 100, zmp_lag = 1;
};

const ProblemKind kProblems[] = {ProblemKind::Lpf, ProblemKind::Poles, ProblemKind::Joint};

struct Problem {
  const char* summary;  ///< one line for the list of problems
  const char* help;     ///< the subcommand's description and example (the footer of its --help)
};

Problem problem_text(ProblemKind kind) {
  switch (kind) {
    case ProblemKind::Lpf:
      return {"estimator LPF cut-off g_LPF of (25) (and a pure delay with --delay)",
              "Cut-off g_LPF of the estimator's low-pass filter (25) (and a pure delay with --delay): the exact\n"
              "discrete filter applied to the raw F_ext (24) rebuilt from the logged sensors, fitted to the logged\n"
              "filtered F_ext (or p_dis).\n\n"
              "Example:\n"
              "  gait-sim run data/plans/straight.json --robot data/robots/robot.json --push data/pushes/forward.json \\\n"
              "      --strategy feedback --force-noise 3 --imu-noise 0.05 -o log.csv\n"
              "  gait-fit lpf log.csv -o lpf.json"};
    case ProblemKind::Poles:
      return {"feedback poles from x_dis, xdot_dis, p_dis and the commanded ZMP",
              "Feedback poles (gains (6)-(9)) from the logged x_dis, xdot_dis, p_dis and the commanded ZMP.\n\n"
              "Example:\n"
              "  gait-sim run data/plans/straight.json --robot data/robots/robot.json --push data/pushes/forward.json \\\n"
              "      --strategy feedback --force-noise 3 --imu-noise 0.05 -o log.csv\n"
              "  gait-fit poles log.csv -o poles.json"};
    default:
      return {"output error: estimator + feedback (+ LIPM) simulated from the logged sensors",
              "Output error: estimator + feedback (+ LIPM) simulated from the logged sensors, fitted to the ZMP\n"
              "command (zmp_cmd), the measured ZMP (zmp) or the COG (com); several logs share the parameters.\n\n"
              "Example:\n"
              "  gait-sim run data/plans/straight.json --robot data/robots/robot.json --push data/pushes/forward.json \\\n"
              "      --strategy feedback --force-noise 3 --imu-noise 0.05 -o log.csv\n"
              "  gait-fit joint log.csv -o fit.json --residuals res.csv\n"
              "  scripts/plot-fit res.csv --fit fit.json -o fit.png"};
  }
}

using Subcommands = std::array<CLI::App*, 3>;  // by ProblemKind, in kProblems' order

// Options of every problem.
void declare_common(CLI::App& app, Args& a) {
  using io::cli::non_negative, io::cli::positive;
  app.add_option("LOG", a.logs, "log CSV files (several logs share the parameters)")->required()->default_str("");
  app.add_option("--robot", a.robot_file, "robot document (gaitkit.robot/1); default: the sidecar's");
  app.add_option("--walk", a.walk_file, "the walk (gaitkit.footsteps/1): COG heights, omega, gravity; default: the sidecar's");
  app.add_option("--map", a.map_arg, "column map: gaitkit.logmap/1 file, or signal=column[:unit][*scale],...");
  app.add_flag("--no-sidecar", a.no_sidecar, "ignore LOG.meta.json");
  app.add_option("-o,--output", a.out, "fit document (gaitkit.fit/1), or - for stdout");
  app.add_option("--residuals", a.residuals, "residual CSV: measured, fitted and residual per channel");
  app.add_option("--loss", a.loss, "robust loss: huber[:k] (default k 1.345), cauchy[:k] (2.385) or none; k in robust sigmas");
  app.add_option("--time-window", a.time_window, "fit only samples with a <= t <= b: a:b (s, either may be empty)");
  app.add_option("--push-threshold", a.push_threshold, "push detection threshold on the 50 ms mean of F_ext, N (0: auto)")
      ->check(non_negative());
  app.add_option("--max-rel-std", a.max_rel, "a parameter whose std exceeds this fraction of its value is not identified")
      ->check(positive());
  app.add_option("--max-iterations", a.max_iter, "Ceres iterations per solve")->check(io::cli::integer_at_least(1));
  app.add_flag("-q,--quiet", a.quiet, "no progress on stderr");
}

// The options of some problems only, on those problems' subcommands.
void declare_scoped(const Subcommands& sub, Args& a) {
  using io::cli::non_negative;
  CLI::App *lpf = sub[0], *poles = sub[1], *joint = sub[2];
  lpf->add_option("--target", a.target, "auto, fext (the filtered F_ext) or pdis (its ZMP equivalent p_dis)");
  joint->add_option("--target", a.target,
                    "auto (zmp_cmd if logged, else zmp, else com) or a list of zmp_cmd|zmp, com; zmp and com: the "
                    "command saturated to the support polygon of the executed walk (the sidecar's, else --walk)");
  joint->add_option("--zmp-lag", a.zmp_lag, "--target zmp: samples from a ZMP command to its measurement (gait-sim: 1)")
      ->check(io::cli::integer_at_least(0));
  joint->add_option("--zmp-source", a.zmp_source,
                    "--target zmp: measured ZMP from the ankle wrenches and the executed walk's contacts (wrenches), the log's "
                    "zmp columns (log), or auto (wrenches when the walk is known)")
      ->check(CLI::IsMember({"auto", "wrenches", "log"}));
  joint->add_option("--shooting", a.shooting,
                    "--target com: restart the simulated COG from the logged state every so many s (0: never)")
      ->check(non_negative());
  for (CLI::App* s : {poles, joint}) {
    s->add_option("--gains", a.gains,
                  "poles -> gains of the controller: sampled (sampled-data gains placing the poles exactly at the "
                  "control period, as gait-sim) or continuous (formula (9))")
        ->check(CLI::IsMember({"sampled", "continuous"}));
    s->add_option("--cmd-timing", a.cmd_timing,
                  "the logged ZMP command is p_ideal + pd before (gait-sim) or after the tick's update pd += u dt")
        ->check(CLI::IsMember({"before", "after"}));
    s->add_option("--shape", a.shape, "real, complex (one conjugate pair) or auto (both, lower cost)")
        ->check(CLI::IsMember({"auto", "real", "complex"}));
    s->add_flag("--no-push-check", a.no_push_check, "report the poles even when no push is detected");
  }
  lpf->add_flag("--delay", a.delay, "also fit a pure delay (whole samples, 0..--max-delay)");
  lpf->add_option("--max-delay", a.max_delay, "longest delay scanned, s")->check(non_negative());
}

Subcommands declare(CLI::App& app, Args& a) {
  Subcommands sub{};
  for (std::size_t i = 0; i < 3; ++i) {
    const ProblemKind kind = kProblems[i];
    sub[i] = app.add_subcommand(fit::to_string(kind), problem_text(kind).summary);
    sub[i]->footer(problem_text(kind).help);
    sub[i]->allow_extras();  // an option of another problem: named by check_scope
    declare_common(*sub[i], a);
  }
  declare_scoped(sub, a);
  return sub;
}

// An option of another problem would be ignored: a usage error that says whose it is.
void check_scope(const Subcommands& sub, CLI::App* chosen, ProblemKind kind) {
  const std::vector<std::string> extra = chosen->remaining();
  if (extra.empty()) return;
  const std::string arg = extra.front(), name = arg.substr(0, arg.find('='));
  std::vector<ProblemKind> owners;
  for (std::size_t i = 0; i < 3; ++i)
    if (sub[i] != chosen && name.rfind("-", 0) == 0 && sub[i]->get_option_no_throw(name)) owners.push_back(kProblems[i]);
  if (owners.empty())
    throw InputError(std::string(fit::to_string(kind)) + ": unexpected argument " + arg +
                     (name == "--window" ? " (the samples fitted are chosen with --time-window a:b, in s)"
                                         : " (gait-fit " + std::string(fit::to_string(kind)) + " --help lists the options)"));
  throw InputError(std::string("gait-fit: ") + name + " is an option of the " + fit::to_string(owners[0]) +
                   (owners.size() > 1 ? std::string(" and ") + fit::to_string(owners[1]) + " problems"
                                      : std::string(" problem")) +
                   ", not of " + fit::to_string(kind));
}

fit::FitOptions options(const Args& a, ProblemKind kind) {
  fit::FitOptions opt;
  opt.common.loss = io::for_flag("--loss", [&] { return fit::loss_from_string(a.loss); });
  opt.common.push_threshold = a.push_threshold;
  opt.common.max_relative_std = a.max_rel;
  opt.common.max_iterations = a.max_iter;
  if (!a.time_window.empty()) io::for_flag("--time-window", [&] { fit::set_window(opt.common, a.time_window); });
  if (!a.quiet) opt.common.progress = [](const std::string& s) { std::fprintf(stderr, "gait-fit: %s\n", s.c_str()); };
  if (kind == ProblemKind::Lpf) opt.lpf.target = io::for_flag("--target", [&] { return fit::lpf_target_from_string(a.target); });
  opt.lpf.fit_delay = a.delay;
  opt.lpf.max_delay = a.max_delay;
  opt.feedback.sampled_gains = a.gains == "sampled";
  opt.feedback.cmd_before_update = a.cmd_timing == "before";
  if (a.shape == "real") opt.feedback.shape = fit::PoleShape::Real;
  if (a.shape == "complex") opt.feedback.shape = fit::PoleShape::Complex;
  opt.feedback.require_push = !a.no_push_check;
  if (kind == ProblemKind::Joint) opt.joint.targets = io::for_flag("--target", [&] { return fit::targets_from_string(a.target); });
  opt.joint.zmp_lag = a.zmp_lag;
  opt.joint.zmp_source = a.zmp_source == "wrenches" ? fit::ZmpSource::Wrenches
                         : a.zmp_source == "log"      ? fit::ZmpSource::Log
                                                      : fit::ZmpSource::Auto;
  opt.joint.shooting = a.shooting;
  return opt;
}

std::vector<fit::Log> read_logs(const Args& a, const std::function<void(const std::string&)>& progress) {
  fit::ReadOptions ro;
  ro.sidecar = !a.no_sidecar;
  std::unique_ptr<fit::LogMap> map;
  if (!a.map_arg.empty()) {
    map = std::make_unique<fit::LogMap>(fit::load_map(a.map_arg));
    ro.map = map.get();
  }
  if (!a.robot_file.empty()) ro.robot = robot::load_robot(a.robot_file), ro.robot_source = a.robot_file;
  if (!a.walk_file.empty()) ro.walk = plan::load_footsteps(a.walk_file), ro.walk_source = a.walk_file;
  std::vector<fit::Log> data;
  for (std::size_t i = 0; i < a.logs.size(); ++i) {
    if (progress && a.logs.size() > 2) progress("reading log " + std::to_string(i + 1) + "/" + std::to_string(a.logs.size()));
    data.push_back(fit::read_log(a.logs[i], ro));
    if (!data.back().robot)  // every problem needs the mass
      throw InputError(data.back().source + ": no robot model (" +
                       (a.no_sidecar ? "--no-sidecar ignores " + a.logs[i] + ".meta.json"
                                     : "no sidecar " + a.logs[i] + ".meta.json with a robot") +
                       "): give --robot");
  }
  return data;
}

}  // namespace

int main(int argc, char** argv) {
  return io::run_tool("gait-fit", [&]() -> int {
    CLI::App app{
        "Example:\n"
        "  gait-sim run data/plans/straight.json --robot data/robots/robot.json --push data/pushes/forward.json \\\n"
        "      --strategy feedback --force-noise 3 --imu-noise 0.05 -o log.csv\n"
        "  gait-fit joint log.csv -o fit.json --residuals res.csv\n"
        "  scripts/plot-fit res.csv --fit fit.json -o fit.png\n\n"
        "gait-fit: identify the parameters of the estimator and the disturbance feedback of Morisawa et al.\n"
        "2010 (corrected, ERRATA E1, E10, E11) from recorded pushes, with Ceres. One problem per command\n"
        "(gait-fit lpf|poles|joint --help: its options).\n"
        "Logs: gait-sim CSVs (robot and walk from the sidecar LOG.meta.json; its controller block is never\n"
        "read) or any CSV with --map (signal=column[:unit][*scale],... or a gaitkit.logmap/1 file).\n"
        "Exit codes: 0 ok, 2 bad input, 3 the fit did not converge (fit.json is still written).\n"};
    io::cli::setup(app, "gait-fit");
    app.require_subcommand(1);
    Args a;
    const Subcommands sub = declare(app, a);
    if (auto rc = io::cli::parse(app, argc, argv)) return *rc;
    std::size_t chosen = 0;
    while (!sub[chosen]->parsed()) ++chosen;
    const ProblemKind kind = kProblems[chosen];
    check_scope(sub, sub[chosen], kind);
    std::vector<io::NamedPath> inputs{{"--robot", a.robot_file}, {"--walk", a.walk_file}};
    for (const std::string& log : a.logs) inputs.push_back({"LOG", log});
    io::check_outputs({{"-o", a.out}, {"--residuals", a.residuals}}, inputs);
    const fit::FitOptions opt = options(a, kind);
    const std::vector<fit::Log> data = read_logs(a, opt.common.progress);
    const fit::FitResult res = fit::fit(kind, data, opt);
    for (const std::string& w : res.warnings) std::fprintf(stderr, "gait-fit: note: %s\n", w.c_str());

    io::OutputFile doc(a.out);
    doc.write(fit::fit_to_json(res, opt).dump(2) + "\n");
    std::unique_ptr<io::OutputFile> res_out;
    if (!a.residuals.empty()) {
      res_out = std::make_unique<io::OutputFile>(a.residuals);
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
