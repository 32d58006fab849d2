// gait-plan: ideal COG/ZMP trajectory of a footstep plan (analytic LIPM or preview control).
#include <CLI/CLI.hpp>
#include <cstdio>

#include "gaitkit/io/cli.h"
#include "gaitkit/io/output.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/plan/plan_io.h"
#include "gaitkit/plan/preview.h"

int main(int argc, char** argv) {
  return gaitkit::io::run_tool("gait-plan", [&]() -> int {
    CLI::App app{
        "gait-plan: ideal COG/ZMP trajectory of a footstep plan (gaitkit.footsteps/1).\n\n"
        "Example:\n"
        "  gait-plan data/plans/straight.json --dt 0.005 -o traj.csv --json plan.json\n"
        "  gait-plan - < walk.json | head\n"};
    std::string input, output = "-", json_out, method = "analytic";
    double dt = 0.005;
    app.add_option("FILE", input, "footstep document, or - for stdin")->required();
    app.add_option("--dt", dt, "sampling period of the trajectory CSV, s")->check(CLI::PositiveNumber);
    app.add_option("--method", method, "analytic (closed form, default) or preview (Kajita preview control)")
        ->check(CLI::IsMember({"analytic", "preview"}));
    app.add_option("-o,--output", output, "trajectory CSV, or - for stdout (default)");
    app.add_option("--json", json_out, "also write the plan document gaitkit.plan/1 here");
    try {
      app.parse(argc, argv);
    } catch (const CLI::ParseError& e) {
      return app.exit(e) == 0 ? 0 : gaitkit::io::kExitInput;
    }
    using namespace gaitkit;
    const plan::FootstepsDocument doc = plan::load_footsteps_document(input);
    const plan::Footsteps& steps = doc.walk;
    const plan::Plan analytic = plan::plan_analytic(steps);
    if (!json_out.empty() && json_out == output) throw InputError("--json and -o name the same file");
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
