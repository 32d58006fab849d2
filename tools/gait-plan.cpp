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

int main(int argc, char** argv) {
  return gaitkit::io::run_tool("gait-plan", [&]() -> int {
    CLI::App app{
        "gait-plan: ideal COG/ZMP trajectory of a footstep plan (gaitkit.footsteps/1).\n\n"
        "Example:\n"
        "  gait-plan data/plans/straight.json --dt 0.005 -o traj.csv --json plan.json\n"
        "  gait-plan data/plans/straight.json | head\n\n"
        "--dt must divide the duration of the walk: the last row is at its end, t = k dt.\n"};
    gaitkit::io::cli::setup(app, "gait-plan");
    std::string input, output = "-", json_out, method = "analytic";
    double dt = 0.005;
    app.add_option("FILE", input, "footstep document, or - for stdin")->required();
    app.add_option("--dt", dt, "sampling period of the trajectory CSV, s")->check(gaitkit::io::cli::positive());
    app.add_option("--method", method, "analytic (closed form) or preview (Kajita preview control)")
        ->check(CLI::IsMember({"analytic", "preview"}));
    app.add_option("-o,--output", output, "trajectory CSV, or - for stdout");
    app.add_option("--json", json_out, "also write the plan document gaitkit.plan/1 here");
    if (auto rc = gaitkit::io::cli::parse(app, argc, argv)) return *rc;
    using namespace gaitkit;
    io::check_outputs({{"-o", output}, {"--json", json_out}}, {{"FILE", input}});
    const plan::FootstepsDocument doc = plan::load_footsteps_document(input);
    const plan::Footsteps& steps = doc.walk;
    const plan::Plan analytic = plan::plan_analytic(steps);
    io::for_flag("--dt", [&] { plan::check_sampling_period(analytic, dt); });
    // Outputs are committed only once everything succeeded.
    std::unique_ptr<io::OutputFile> json_file;
    if (!json_out.empty()) {
      json_file = std::make_unique<io::OutputFile>(json_out);
      json_file->write(plan::plan_to_json(analytic, &steps, doc.extra).dump(2) + "\n");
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
