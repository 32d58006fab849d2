// gait-plan: ideal COG/ZMP trajectory of a footstep plan (analytic LIPM or preview control).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "gaitkit/io/cli.h"
#include "gaitkit/io/cli11.h"
#include "gaitkit/io/output.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/plan/plan_io.h"
#include "gaitkit/plan/preview.h"
#include "gaitkit/plan/sampler.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/feasibility.h"

int main(int argc, char** argv) {
  return gaitkit::io::run_tool("gait-plan", [&]() -> int {
    CLI::App app{
        "gait-plan: ideal COG/ZMP trajectory of a footstep plan (gaitkit.footsteps/1).\n\n"
        "Example:\n"
        "  gait-plan data/plans/straight.json --dt 0.005 -o traj.csv --json plan.json\n"
        "  gait-plan data/plans/straight.json | head\n\n"
        "--dt must divide the duration of the walk: the last row is at its end, t = k dt.\n"
        "Feasibility: the plan's ZMP is checked against the soles (of --robot, else a default 0.24 x 0.14 m sole),\n"
        "and the steps for crossing, overlapping soles and (with --max-step or the robot's max_step) reach;\n"
        "violations are warnings and go into the \"feasibility\" block of --json; --strict makes them exit 3.\n"
        "(With --method preview the ZMP checked is the analytic plan's, not the preview controller's.)\n"};
    gaitkit::io::cli::setup(app, "gait-plan");
    std::string input, output = "-", json_out, method = "analytic";
    double dt = 0.005;
    app.add_option("FILE", input, "footstep document, or - for stdin")->required();
    app.add_option("--dt", dt, "sampling period of the trajectory CSV, s")->check(gaitkit::io::cli::positive());
    app.add_option("--method", method, "analytic (closed form) or preview (Kajita preview control)")
        ->check(CLI::IsMember({"analytic", "preview"}));
    app.add_option("-o,--output", output, "trajectory CSV, or - for stdout");
    app.add_option("--json", json_out, "also write the plan document gaitkit.plan/1 here");
    std::string robot_file;
    std::optional<double> max_step;
    bool strict = false;
    app.add_option("--robot", robot_file, "robot document: the soles of the feasibility check");
    app.add_option("--max-step", max_step, "reach checked: longest step, m (default: the robot's max_step)")
        ->check(gaitkit::io::cli::positive());
    app.add_flag("--strict", strict, "an infeasible plan is an error (exit 3, no output)");
    if (auto rc = gaitkit::io::cli::parse(app, argc, argv)) return *rc;
    using namespace gaitkit;
    io::check_outputs({{"-o", output}, {"--json", json_out}}, {{"FILE", input}, {"--robot", robot_file}});
    const plan::FootstepsDocument doc = plan::load_footsteps_document(input);
    const plan::Footsteps& steps = doc.walk;
    const plan::Plan analytic = plan::plan_analytic(steps);
    io::for_flag("--dt", [&] { plan::check_sampling_period(analytic, dt); });
    std::optional<robot::Robot> rob;
    if (!robot_file.empty()) rob = robot::load_robot(robot_file);
    const sim::FeasibilityOptions fopt = sim::feasibility_options(rob ? &*rob : nullptr, robot_file, max_step);
    const io::Json feasibility = sim::checked_feasibility(steps, &analytic, fopt, strict);
    // Outputs are committed only once everything succeeded.
    std::unique_ptr<io::OutputFile> json_file;
    if (!json_out.empty()) {
      json_file = std::make_unique<io::OutputFile>(json_out);
      io::Json j = plan::plan_to_json(analytic, &steps, doc.extra);
      j["feasibility"] = feasibility;
      json_file->write(j.dump(2) + "\n");
    }
    io::OutputFile out(output);
    if (method == "analytic") {
      plan::write_trajectory_csv(analytic, dt, out);
    } else {
      if (steps.phase != plan::StartPhase::Rest)
        io::fail(steps.source, io::Json::json_pointer("/start/phase"), "--method preview needs a \"rest\" plan");
      plan::write_preview_trajectory_csv(steps, analytic, dt, out);
    }
    if (json_file) json_file->commit();
    out.commit();
    return 0;
  });
}
