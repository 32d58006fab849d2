// gait-robot: robot parameters (mass, COM, LIPM height, soles, sensor frames) from a URDF.
#include <CLI/CLI.hpp>
#include <cstdio>

#include "gaitkit/io/cli.h"
#include "gaitkit/io/error.h"
#include "gaitkit/io/json.h"
#include "gaitkit/io/cli11.h"
#include "gaitkit/io/output.h"
#include "gaitkit/io/text.h"
#include "gaitkit/robot/describe.h"
#include "gaitkit/robot/posture_json.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/robot/urdf.h"
#include "gaitkit/sim/mjcf_export.h"

int main(int argc, char** argv) {
  return gaitkit::io::run_tool("gait-robot", [&]() -> int {
    CLI::App app{
        "gait-robot: robot parameters for the other tools (gaitkit.robot/1) from a URDF (read with urdfdom).\n\n"
        "Example:\n"
        "  gait-robot describe data/robots/hrp2class.urdf --posture data/robots/hrp2class-walk-posture.json \\\n"
        "      --foot r_foot --foot l_foot -o robot.json\n"
        "  gait-robot describe ../shared/robots/jvrc1/jvrc1.urdf --posture ../shared/robots/jvrc1/half-sitting.json \\\n"
        "      --sole-file ../shared/robots/jvrc1/R_ANKLE_P_S.rsdf --sole-file ../shared/robots/jvrc1/L_ANKLE_P_S.rsdf \\\n"
        "      --ft rfsensor --ft lfsensor -o jvrc1.json    # JVRC-1, in ../shared beside the repository\n"
        "  gait-robot describe data/robots/hrp2class.urdf --posture data/robots/hrp2class-walk-posture.json \\\n"
        "      --foot r_foot --foot l_foot --mjcf hrp2class.xml -o robot.json\n"
        "  gait-robot check robot.json\n"
        "The other tools take the document with --robot (a URDF itself is not a robot document).\n"};
    gaitkit::io::cli::setup(app, "gait-robot");
    app.require_subcommand(1);

    std::string urdf, posture_file, output = "-", imu, mjcf;
    std::vector<std::string> soles, sole_files, feet, ft, efforts;
    double gravity = 9.81, step_cycle = 0;
    CLI::App* describe = app.add_subcommand(
        "describe",
        "Mass, whole-body COM at a joint posture (robot levelled on its soles, z = 0), COM height and omega,\n"
        "sole rectangles and support bounds per foot, force/torque sensor and IMU frames.\n"
        "Soles: two of --sole / --sole-file / --foot; without any, the lowest box collision shapes.\n\n"
        "Example:\n"
        "  gait-robot describe data/robots/hrp2class.urdf --posture data/robots/hrp2class-walk-posture.json \\\n"
        "      --sole r_foot:0.01,0,-0.105:0.24x0.14 --sole l_foot:0.01,0,-0.105:0.24x0.14 \\\n"
        "      --ft r_foot_ft_sensor --ft l_foot_ft_sensor -o robot.json");
    describe->add_option("URDF", urdf, "robot URDF file, or - for stdin")->required();
    describe->add_option("--posture", posture_file, "joint posture (gaitkit.posture/1); default: every joint at 0");
    describe->add_option("--sole", soles, "LINK:x,y,z[:roll,pitch,yaw]:LENGTHxWIDTH, sole frame in the link (repeat per foot)");
    describe->add_option("--sole-file", sole_files, "rsdf-like file: <planar_surface link> with <origin> and 4 corner <point xy>");
    describe->add_option("--foot", feet, "LINK whose box collision shape is the sole (its bottom face)");
    describe->add_option("--ft", ft, "force/torque sensor frame (link); default: sensor-named links fixed to a foot");
    describe->add_option("--imu", imu, "IMU frame (link); default: gsensor, imu, imu_link, ... when present");
    describe->add_option("--gravity", gravity, "m/s^2")->check(gaitkit::io::cli::positive());
    describe->add_option("--step-cycle", step_cycle, "nominal step cycle to record, s (default: none)")
        ->check(gaitkit::io::cli::positive())
        ->default_str("");
    describe->add_option("-o,--output", output, "robot document, or - for stdout (default)");
    describe->add_option("--effort", efforts,
                         "JOINT=LIMIT: the MuJoCo model's actuator force limit for the joints matching JOINT (a name or a "
                         "glob, e.g. '*_KNEE=300'), N m (N for a prismatic joint), instead of the URDF's effort (repeat; "
                         "the last match wins; with --mjcf)");
    describe->add_option("--mjcf", mjcf,
                         "also write the MuJoCo model (MJCF) of the robot at the posture: free joint 'root', sole boxes,\n"
                         "F/T and IMU sites and sensors, position actuators (contract: lib/gaitkit/sim/mjcf_export.h)");

    std::string check_file;
    CLI::App* check = app.add_subcommand("check",
                                         "Validate a robot document (schema and consistency); prints a summary.\n\n"
                                         "Example:\n"
                                         "  gait-robot check data/robots/robot.json");
    check->add_option("FILE", check_file, "robot document, or - for stdin")->required();
    if (auto rc = gaitkit::io::cli::parse(app, argc, argv)) return *rc;
    using namespace gaitkit;

    if (check->parsed()) {
      const robot::Robot r = robot::load_robot(check_file);
      std::printf("%s: ok: gaitkit.robot/1%s%s, mass %.6g kg, COM height %.6g m, omega %.6g 1/s, soles %.6g x %.6g m\n",
                  io::source_name(check_file).c_str(), r.name.empty() ? "" : " ", r.name.c_str(), r.mass, r.com_height,
                  r.omega, r.foot(robot::Side::Right).length, r.foot(robot::Side::Right).width);
      return 0;
    }

    if (!efforts.empty() && mjcf.empty()) throw InputError("--effort: only with --mjcf (it sets the MuJoCo model's actuator limits)");
    std::vector<std::pair<std::string, double>> effort;
    for (const auto& e : efforts) effort.push_back(sim::parse_effort_override(e));
    const std::string urdf_text = io::read_text(urdf);
    const robot::Model model = robot::parse_urdf(urdf_text, io::source_name(urdf));
    robot::DescribeOptions opt;
    if (!posture_file.empty()) opt.posture = robot::load_posture(posture_file);
    for (const auto& s : soles) opt.soles.push_back(io::for_flag("--sole", [&] { return robot::parse_sole_spec(s); }));
    for (const auto& f : sole_files) opt.soles.push_back(robot::load_sole_file(f));
    opt.foot_links = feet;
    opt.ft_links = ft;
    if (!imu.empty()) opt.imu_link = imu;
    opt.gravity = gravity;
    if (step_cycle > 0) opt.step_cycle = step_cycle;
    const robot::Robot r = robot::describe(model, opt);
    const robot::Leveling& lev = *r.leveling;
    if (std::max(lev.sole_tilt[0], lev.sole_tilt[1]) > 1e-9 || std::abs(lev.sole_z[0] - lev.sole_z[1]) > 1e-9)
      std::fprintf(stderr,
                   "gait-robot: note: the soles are not coplanar at this posture: after leveling the right/left soles "
                   "are tilted by %.3g/%.3g rad and at z = %.3g/%.3g m\n",
                   lev.sole_tilt[0], lev.sole_tilt[1], lev.sole_z[0], lev.sole_z[1]);
    if (!mjcf.empty()) {
      // The command as recorded in the model: file names without directories, no outputs.
      std::string command = "gait-robot describe " + robot::base_name(urdf);
      auto arg = [&](const char* flag, const std::string& v) { command += std::string(" ") + flag + " " + v; };
      if (!posture_file.empty()) arg("--posture", robot::base_name(posture_file));
      for (const auto& s : soles) arg("--sole", s);
      for (const auto& f : sole_files) arg("--sole-file", robot::base_name(f));
      for (const auto& f : feet) arg("--foot", f);
      for (const auto& f : ft) arg("--ft", f);
      if (!imu.empty()) arg("--imu", imu);
      if (gravity != 9.81) arg("--gravity", io::format_number(gravity));
      if (step_cycle > 0) arg("--step-cycle", io::format_number(step_cycle));
      sim::MjcfOptions mo;
      for (const auto& e : efforts) arg("--effort", "'" + e + "'");
      mo.effort = effort;
      mo.command = command + " --mjcf " + robot::base_name(mjcf);
      const std::string xml = sim::mjcf_from_urdf(urdf_text, model, r, mo);
      io::OutputFile mj(mjcf);
      mj.write(xml);
      mj.commit();
    }
    io::OutputFile out(output);
    out.write(robot::robot_to_json(r).dump(2) + "\n");
    out.commit();
    return 0;
  });
}
