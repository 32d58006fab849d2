// gait-react: modified footsteps and trajectory after a disturbance (Morisawa et al. 2010).
#include <CLI/CLI.hpp>
#include <memory>
#include <sstream>

#include "gaitkit/io/cli.h"
#include "gaitkit/io/cli11.h"
#include "gaitkit/io/output.h"
#include "gaitkit/io/text.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/plan/plan_io.h"
#include "gaitkit/plan/sampler.h"
#include "gaitkit/react/placement.h"
#include "gaitkit/react/push_reaction.h"
#include "gaitkit/react/timing_flags.h"
#include "gaitkit/react/replan.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/contact.h"
#include "gaitkit/sim/feasibility.h"
#include "gaitkit/sim/reach.h"
#include "gaitkit/sim/timed_step.h"

namespace {

std::vector<double> parse_list(const std::string& text, const char* flag) {
  std::vector<double> out;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    std::size_t used = 0;
    double v = 0;
    try {
      v = std::stod(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used != item.size() || item.empty() || !std::isfinite(v))
      throw gaitkit::InputError(std::string(flag) + ": '" + item + "' is not a number");
    out.push_back(v);
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  return gaitkit::io::run_tool("gait-react", [&]() -> int {
    using namespace gaitkit;
    CLI::App app{
        "gait-react: modified footsteps and trajectory after a disturbance.\n\n"
        "Examples:\n"
        "  # foot placement by the QP (21) for the current state of a single/double start, x re-planned\n"
        "  gait-react data/plans/single-start.json --weights 1,1,2,4 --axes x -o moved.json --trajectory traj.csv\n"
        "  # both axes: the COG at rest over the last foot pulls the last two feet together, and the step\n"
        "  # limits hold them apart (\"step_limits\" of \"reaction\"; --no-step-limits: their soles overlap)\n"
        "  gait-react data/plans/single-start.json --robot data/robots/robot.json -o both.json\n"
        "  # immediate modification of step 4 at t = 2.5 s (Fig. 2)\n"
        "  gait-react data/plans/straight.json --at 2.5 --change 4:x=0.7,y=0.12 --trajectory traj.csv -o changed.json\n"
        "  # a push: ZMP disturbance, selector, reactive step on the next 3 steps\n"
        "  gait-react data/plans/straight.json --at 3.1 --push data/pushes/estimated.json -o walk.json\n"
        "  # the same push, the current step's timing adapted too (the \"timing\" block of \"reaction\")\n"
        "  gait-react data/plans/straight.json --at 3.1 --push data/pushes/estimated.json --timing -o timed.json\n\n"
        "Feasibility: the new walk's ZMP is checked against the soles (of --robot, else a default 0.24 x 0.14 m\n"
        "sole), its steps for crossing, overlapping soles and (with --max-step or the robot's max_step) reach;\n"
        "violations are warnings and go into the \"feasibility\" block of -o; --strict makes them exit 3.\n"
        "Step limits: the moved steps keep the kinematic step limits of --robot (else of the default sole) as\n"
        "constraints of the QP: no crossing, no overlapping soles, max step length and width (robot document:\n"
        "min_step_width, max_step_length, max_step_width, max_step). With --push, when no placement meets\n"
        "them (or --max-deviation) for the whole shift, the step takes the largest share that has one, as\n"
        "gait-sim's controller does (\"step_share\" of \"reaction\"; 0: no step, the feedback keeps it all).\n"
        "(With --method preview the ZMP checked is the analytic solution's, not the preview controller's.)\n"};
    io::cli::setup(app, "gait-react");
    std::string input, output = "-", trajectory, terminal = "foot", weights, axes = "x,y", method = "analytic";
    std::string change, push_file, robot_file;
    double dt = 0.005, at = NAN;
    int window = 3;
    std::optional<double> max_dev;
    app.add_option("FILE", input, "footsteps document (gaitkit.footsteps/1), or - for stdin")->required();
    app.add_option("-o,--output", output, "modified footsteps document, or - for stdout");
    app.add_option("--trajectory", trajectory, "also write the new trajectory (gait-plan's CSV)");
    app.add_option("--dt", dt, "trajectory sampling period, s (must divide the walk)")->check(io::cli::positive());
    app.add_option("--terminal", terminal, "foot: COG at rest over the last foot (paper); zmp: over the last ZMP point")
        ->check(CLI::IsMember({"foot", "zmp"}));
    app.add_option("--weights", weights, "diagonal of Q, one per free step (default: qp.weights or 1)");
    app.add_option("--axes", axes, "axes to re-plan: x, y or x,y");
    app.add_option("--max-deviation", max_dev, "bound |x_f - x_ref| per free step and axis, m (0: no movement; default: unbounded)")
        ->check(io::cli::non_negative());
    app.add_option("--at", at, "time of the modification or push, s")->check(io::cli::number())->default_str("");
    app.add_option("--change", change, "immediate modification K:x=..,y=..[,z=..][,yaw=..] (with --at; yaw in rad)");
    app.add_option("--method", method, "with --change: analytic (reference [9]) or preview")
        ->check(CLI::IsMember({"analytic", "preview"}));
    app.add_option("--push", push_file, "estimated push document gaitkit.push/1 (with --at)");
    app.add_option("--robot", robot_file, "robot document (mass, support polygon, soles for the feasibility check)");
    app.add_option("--window", window, "free steps of the reactive window (--push)")
        ->check(io::cli::integer_at_least(2, "the QP needs at least two free steps"));
    std::optional<double> max_step;
    bool strict = false, timing = false, no_step_limits = false;
    double lock = 0.2;
    react::TimingLimits limits;
    app.add_option("--max-step", max_step, "reach checked: longest step, m (default: the robot's max_step)")
        ->check(io::cli::positive());
    app.add_flag("--strict", strict, "an infeasible result is an error (exit 3, no output)");
    app.add_flag("--no-step-limits", no_step_limits, "the paper's QP: moved steps may cross or overlap the stance foot");
    app.add_option("--lock", lock, "--push: steps landing sooner than this after --at keep their position, s (gait-sim's)")
        ->check(io::cli::non_negative());
    app.add_flag("--timing", timing,
                 "--push in single support: the remaining single-support time chosen with the step (gait-sim's timing "
                 "strategy; a whole number of --dt)");
    react::add_timing_flags(&app, limits, "--timing: ");
    if (auto rc = io::cli::parse(app, argc, argv)) return *rc;
    io::check_outputs({{"-o", output}, {"--trajectory", trajectory}}, {{"FILE", input}, {"--push", push_file}, {"--robot", robot_file}});
    if (!change.empty() && !push_file.empty()) throw InputError("--change and --push are exclusive");
    if ((!change.empty() || !push_file.empty()) && std::isnan(at)) throw InputError("--change and --push need --at");
    if (timing && push_file.empty()) throw InputError("--timing needs --push");
    react::check_timing_flags(limits);

    react::PlacementOptions popt;
    popt.terminal = terminal == "foot" ? react::Terminal::Foot : react::Terminal::Zmp;
    if (!weights.empty()) popt.weights = parse_list(weights, "--weights");
    for (double w : popt.weights)
      if (!(w > 0)) throw InputError("--weights: weights must be positive, got " + io::format_number(w));
    popt.axes = {axes.find('x') != std::string::npos, axes.find('y') != std::string::npos};
    if (axes != "x" && axes != "y" && axes != "x,y" && axes != "y,x") throw InputError("--axes: expected x, y or x,y");
    popt.max_deviation = max_dev;

    const plan::FootstepsDocument source = plan::load_footsteps_document(input);
    const plan::Footsteps& steps = source.walk;
    std::optional<robot::Robot> rob;
    if (!robot_file.empty()) rob = robot::load_robot(robot_file);
    if (!no_step_limits) {
      robot::Robot limits_of = rob ? *rob : sim::default_sole_robot();
      if (max_step) limits_of.max_step = *max_step;  // the reach checked (fopt) is also kept
      popt.limits = react::step_limits(limits_of);
    }
    const sim::FeasibilityOptions fopt = sim::feasibility_options(rob ? &*rob : nullptr, robot_file, max_step);
    io::Json doc;
    std::unique_ptr<io::OutputFile> traj;
    if (!trajectory.empty()) traj = std::make_unique<io::OutputFile>(trajectory);

    if (!change.empty()) {  // Sec. II, Fig. 2
      if (steps.phase != plan::StartPhase::Rest)
        io::fail(steps.source, io::Json::json_pointer("/start/phase"), "--change needs a \"rest\" walk");
      const plan::Plan current = plan::plan_analytic(steps);
      const plan::Footsteps changed =
          io::for_flag("--change", [&] { return react::apply_change(steps, react::parse_step_change(change)); });
      const plan::PlanState now = current.at(at);
      const plan::ComState x_at{Eigen::Vector2d(now.axis[0].x, now.axis[0].v), Eigen::Vector2d(now.axis[1].x, now.axis[1].v)};
      const plan::Plan replanned =  // validates --at too
          io::for_flag("--at", [&] { return react::replan_from(changed, steps, current, at, x_at); });
      const plan::Plan spliced = react::splice(current, at, replanned);
      doc = plan::footsteps_to_json(changed, source.extra);
      // (the analytic solution's ZMP; preview control's differs and is not checked)
      doc["feasibility"] = sim::checked_feasibility(changed, &spliced, fopt, strict);
      if (traj) {
        io::for_flag("--dt", [&] { plan::check_sampling_period(current, dt); });
        if (method == "analytic")
          plan::write_trajectory_csv(spliced, dt, *traj);
        else
          react::write_preview_modification_csv(steps, changed, at, dt, *traj);
      }
    } else if (!push_file.empty()) {  // Sec. V
      if (steps.phase != plan::StartPhase::Rest)
        io::fail(steps.source, io::Json::json_pointer("/start/phase"), "--push needs a \"rest\" walk");
      const plan::Plan current = plan::plan_analytic(steps);
      const react::EstimatedPush push = react::estimated_push_from_document(io::load_document(push_file, "push"), at);
      react::PushReactionOptions ropt;
      ropt.window = window;
      ropt.placement = popt;
      if (push.mass) ropt.mass = *push.mass;
      else if (rob) ropt.mass = rob->mass;
      else throw InputError(io::source_name(push_file) + ": /: no \"mass\" and no --robot: the total mass is needed by (26)-(27)");
      if (push.support) {
        ropt.support = *push.support;
      } else if (rob) {
        io::for_flag("--at", [&] { react::check_walking_at(current, at); });
        ropt.support = io::for_flag("--robot", [&] { return react::support_about_zmp(*rob, steps, current, at); });
      } else {
        throw InputError(io::source_name(push_file) + ": /: no \"support\" and no --robot: the support bounds are needed by (28)");
      }
      ropt.locked = sim::locked_steps(sim::landing_times(current, steps.steps.size()), at, lock);
      const sim::StepTimingContext ctx{dt, lock, window, sim::single_support_durations(current, steps.steps.size()), limits};
      const react::PushReaction r = io::for_flag("--at", [&] {  // --weights: the window's free steps
        return io::for_flag<react::WeightsError>("--weights", [&] {
          return timing ? sim::react_to_push_timed(steps, current, at, push, ropt, ctx)
                        : sim::react_to_push_within_reach(steps, current, at, push, ropt);
        });
      });
      doc = plan::footsteps_to_json(r.walk, source.extra);
      doc["reaction"] = react::push_reaction_to_json(r, steps);
      doc["feasibility"] = sim::checked_feasibility(r.walk, &r.trajectory, fopt, strict);
      if (traj) {
        io::for_flag("--dt", [&] { plan::check_sampling_period(r.trajectory, dt); });
        plan::write_trajectory_csv(r.trajectory, dt, *traj);
      }
    } else {  // Sec. IV: the QP for the current state
      if (!std::isnan(at)) throw InputError("--at needs --change or --push");
      const react::Placement pl =
          io::for_flag<react::WeightsError>("--weights", [&] { return react::place_footsteps(steps, popt); });
      doc = plan::footsteps_to_json(pl.result, source.extra);
      doc["reaction"] = react::placement_to_json(pl, steps);
      const plan::Plan moved = plan::plan_analytic(pl.result);
      doc["feasibility"] = sim::checked_feasibility(pl.result, &moved, fopt, strict);
      if (traj) {
        io::for_flag("--dt", [&] { plan::check_sampling_period(moved, dt); });
        plan::write_trajectory_csv(moved, dt, *traj);
      }
    }
    io::OutputFile out(output);
    out.write(doc.dump(2) + "\n");
    if (traj) traj->commit();
    out.commit();
    return 0;
  });
}
