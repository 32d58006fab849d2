// Regression tests for what the libFuzzer harnesses (fuzz/, scripts/fuzz) found: each
// input goes through the same code path as its harness and must end in an InputError
// (or succeed), not in a crash, undefined behaviour or an unexpected exception type.
#include <gtest/gtest.h>

#include <string>

#include "../fuzz/fuzz_common.h"
#include "gaitkit/io/error.h"
#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/plan/plan_io.h"
#include "gaitkit/robot/describe.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/robot/urdf.h"
#include "gaitkit/sim/mujoco_model.h"
#include "gaitkit/sim/push_profile.h"
#include "gaitkit/sim/sweep_part.h"

using namespace gaitkit;

namespace {

// Expects `f` to throw InputError whose message contains `part`.
template <class F>
void expect_input_error(F&& f, const std::string& part) {
  try {
    f();
    FAIL() << "expected InputError containing \"" << part << "\"";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
  }
}

// fuzz_urdf's code path: parse_urdf -> describe (default options) -> robot_to_json -> dump.
std::string urdf_to_document(const std::string& xml) {
  const robot::Model m = robot::parse_urdf(xml, "fuzz.urdf");
  return robot::robot_to_json(robot::describe(m, robot::DescribeOptions{})).dump();
}

// A small biped that describe() accepts with the default options (fuzz/seeds/urdf/biped.urdf,
// shortened); NAME, LINK and JOINT are replaced by the tests.
std::string biped(const std::string& name, const std::string& foot_link = "r_foot",
                  const std::string& ft_joint = "r_ft_joint") {
  const std::string inertia = R"(<inertia ixx="0.1" ixy="0" ixz="0" iyy="0.1" iyz="0" izz="0.1"/>)";
  const std::string sole = R"(<collision><origin xyz="0.02 0 -0.08"/><geometry><box size="0.2 0.1 0.02"/></geometry></collision>)";
  return "<robot name=\"" + name + "\">"
         "<link name=\"torso\"><inertial><origin xyz=\"0 0 0.2\"/><mass value=\"10\"/>" + inertia + "</inertial></link>"
         "<link name=\"" + foot_link + "\"><inertial><mass value=\"1\"/>" + inertia + "</inertial>" + sole + "</link>"
         "<link name=\"l_foot\"><inertial><mass value=\"1\"/>" + inertia + "</inertial>" + sole + "</link>"
         "<link name=\"r_ft_sensor\"/>"
         "<joint name=\"r_hip\" type=\"fixed\"><parent link=\"torso\"/><child link=\"" + foot_link + "\"/>"
         "<origin xyz=\"0 -0.1 -0.5\"/></joint>"
         "<joint name=\"l_hip\" type=\"fixed\"><parent link=\"torso\"/><child link=\"l_foot\"/>"
         "<origin xyz=\"0 0.1 -0.5\"/></joint>"
         "<joint name=\"" + ft_joint + "\" type=\"fixed\"><parent link=\"" + foot_link + "\"/>"
         "<child link=\"r_ft_sensor\"/><origin xyz=\"0.02 0 -0.06\"/></joint>"
         "</robot>";
}

// A one-segment gaitkit.plan/1 document with the given "step" value.
std::string plan_document(const std::string& step) {
  const std::string axis = R"({"zmp": [0, 0, 0, 0, 0], "V": 0, "W": 0, "com": [0, 0]})";
  return R"({"schema": "gaitkit.plan/1", "gravity": 9.81, "start_phase": "single", "t_end": 1,
    "segments": [{"t_start": 0, "duration": 1, "phase": "SS", "step": )" +
         step + R"(, "height": 0.8, "omega": 3.5, "com_z": [0.8, 0.8], "zmp_z": [0, 0],
      "axes": {"x": )" + axis + R"(, "y": )" + axis + R"(}}],
    "terminal": {"x": [0, 0], "y": [0, 0]}})";
}

// fuzz_push's fixed walk (fuzz/fuzz_common.h), for sim_push_from_document's {"step": k} onsets.
plan::Plan small_rest_walk() {
  return plan::plan_analytic(
      fuzz::small_rest_walk(R"({"single_support": 0.7, "double_support": 0.1, "rest_start": 1.0, "rest_end": 1.0})"));
}

}  // namespace

// fuzz_urdf: a URDF whose robot name is not UTF-8 (0xA4, a Latin-1 byte) made
// robot_to_json(...).dump() throw nlohmann::json type_error 316 ("gait-robot: internal
// error", exit 1). parse_urdf now rejects names that are not UTF-8.
TEST(FuzzRegression, UrdfRobotNameNotUtf8) {
  const std::string name = "b\xA4"
                           "ped";
  expect_input_error([&] { urdf_to_document(biped(name)); }, "fuzz.urdf: malformed URDF: the robot name is not valid UTF-8");
}

TEST(FuzzRegression, UrdfLinkAndJointNamesNotUtf8) {
  expect_input_error([&] { urdf_to_document(biped("b", "r_\xFF"
                                                       "foot")); },
                     "malformed URDF: a link name is not valid UTF-8");
  expect_input_error([&] { urdf_to_document(biped("b", "r_foot", "r_ft_\xC3")); },  // truncated sequence
                     "malformed URDF: a joint name is not valid UTF-8");
  expect_input_error([&] { urdf_to_document(biped("b", "r_foot", "\xED\xA0\x80")); },  // UTF-16 surrogate
                     "malformed URDF: a joint name is not valid UTF-8");
  expect_input_error([&] { urdf_to_document(biped("\xC0\xAF")); },  // overlong '/'
                     "malformed URDF: the robot name is not valid UTF-8");
}

TEST(FuzzRegression, UrdfUtf8NamesAreKept) {
  const std::string doc = urdf_to_document(biped("b\xC3\xADpede \xE6\xAD\xA9\xE8\xA1\x8C \xF0\x9F\xA6\xBF"));
  const io::Json j = io::Json::parse(doc);
  EXPECT_EQ(j["name"], "b\xC3\xADpede \xE6\xAD\xA9\xE8\xA1\x8C \xF0\x9F\xA6\xBF");
  EXPECT_EQ(j["ft_sensors"].size(), 1u);
}

// fuzz_urdf: a joint whose limits exclude 0 and that the posture does not give (the
// default posture gives none) made joint_values() build its message from
// `jt.mimic->joint` of a joint without a mimic: an empty std::optional dereferenced
// (undefined behaviour; _GLIBCXX_ASSERTIONS aborts).
TEST(FuzzRegression, UrdfJointLimitsExcludeDefaultZero) {
  const char* xml = R"(<robot name="k"><link name="a"><inertial><mass value="1"/>
    <inertia ixx="1" ixy="0" ixz="0" iyy="1" iyz="0" izz="1"/></inertial></link><link name="b"/>
    <joint name="knee" type="revolute"><parent link="a"/><child link="b"/><axis xyz="0 1 0"/>
    <limit lower="0.1" upper="2" effort="1" velocity="1"/></joint></robot>)";
  expect_input_error([&] { urdf_to_document(xml); },
                     "<posture>: /joints/knee: joint 'knee' is not given (default 0), which is outside its limits [0.1, 2]");
}

// fuzz_plan: "step" is a non-negative integer for the schema, but 3000000000 does not fit
// the int it was converted to (UBSan: float-cast-overflow in plan_from_document).
TEST(FuzzRegression, PlanStepOutOfIntRange) {
  const auto read = [](const std::string& step) {
    return plan::plan_from_document(io::parse_document(plan_document(step), "fuzz.json", "plan"));
  };
  for (const char* step : {"3000000000", "2147483648", "9223372036854775807"}) {
    SCOPED_TRACE(step);
    expect_input_error([&] { read(step); }, "fuzz.json: /segments/0/step: expected a step index (0 to 2147483647)");
  }
  // (valijson reads an unsigned 64-bit value as signed: this one fails the schema's minimum.)
  expect_input_error([&] { read("18446744073709551615"); }, "fuzz.json: /segments/0/step: ");
  EXPECT_EQ(read("2147483647").segments()[0].spec.step, 2147483647);
  EXPECT_EQ(read("null").segments()[0].spec.step, -1);
}

// fuzz_push: the same for the simulation form's {"onset": {"step": k}} (sim_push_from_document).
TEST(FuzzRegression, PushOnsetStepOutOfIntRange) {
  const plan::Plan walk = small_rest_walk();
  const auto push = [&](const std::string& step) {
    return sim::sim_push_from_document(
        io::parse_document(R"({"schema":"gaitkit.push/1","onset":{"step":)" + step +
                               R"(},"duration":0.1,"magnitude":50,"direction_deg":0})",
                           "push.json", "push"),
        "push.json", walk);
  };
  expect_input_error([&] { push("3000000000"); }, "push.json: /onset/step: expected a step index (0 to 2147483647)");
  expect_input_error([&] { push("2147483647"); }, "push.json: /onset/step: the walk has no single-support phase on step 2147483647");
  EXPECT_GT(push("2").onset, 0.0);
}

// The same upstream leak must not fail `scripts/test --sanitize` (LeakSanitizer reads this
// hook only in sanitizer builds; elsewhere it is an unused function).
extern "C" const char* __lsan_default_suppressions() { return "leak:liburdfdom_model.so\n"; }

// fuzz_urdf (LeakSanitizer): a joint from a link to itself. urdfdom 3.0 leaks the links and
// joints it has read when the joints form a loop (a cycle of shared_ptrs; upstream, not
// gaitkit: fuzz_urdf suppresses leaks inside liburdfdom_model). gaitkit must still answer
// with an InputError, for this loop and a longer one.
TEST(FuzzRegression, UrdfJointLoop) {
  expect_input_error([] { urdf_to_document(R"(<robot name=""><link name="l_thigh"></link>)"
                                           R"(<joint name="" type="floating"><parent link="l_thigh"/>)"
                                           R"(<child link="l_thigh"/></joint></robot>)"); },
                     "fuzz.urdf: malformed URDF: ");
  expect_input_error([] { urdf_to_document(R"(<robot name="r"><link name="a"/><link name="b"/>)"
                                           R"(<joint name="j1" type="fixed"><parent link="a"/><child link="b"/></joint>)"
                                           R"(<joint name="j2" type="fixed"><parent link="b"/><child link="a"/></joint></robot>)"); },
                     "fuzz.urdf: ");
}

// fuzz_urdf (AddressSanitizer, heap-buffer-overflow in TiXmlBase::ReadName): TinyXML 2.6.2
// steps over the terminating NUL when the text ends inside a multi-byte UTF-8 sequence
// (here an attribute value ending in the lead byte 0xDF, after an XML declaration, which
// selects UTF-8) and reads past the buffer. parse_urdf pads the text with NULs.
TEST(FuzzRegression, UrdfEndsInsideUtf8Sequence) {
  for (const char* xml : {"<?xml><k e=\"\xDF", "<?xml version=\"1.0\"?><robot name=\"r\xF0",
                          "<?xml version=\"1.0\"?><robot name=\"r\"><link name=\"a\xE2\x82"}) {
    SCOPED_TRACE(xml);
    expect_input_error([&] { urdf_to_document(xml); }, "fuzz.urdf: malformed URDF: ");
  }
}

// fuzz_robot (read-back property): com_height 5.81e-315 (a denormal) passed the "positive"
// check, but omega = sqrt(gravity / com_height) overflowed to inf; the robot was accepted
// and robot_to_json wrote "omega": null, which does not read back.
TEST(FuzzRegression, RobotComHeightTooSmallForOmega) {
  const auto read = [](const std::string& h) {
    return robot::robot_from_document(io::parse_document(
        R"({"schema":"gaitkit.robot/1","name":"hand","mass":50,"com_height":)" + h +
            R"(,"gravity":9.81,"sole":{"length":43223,"width":5.14},"ankle_height":101,"ft_height":1.05,"step_cycle":5.8})",
        "fuzz.json", "robot"));
  };
  expect_input_error([&] { read("5.81e-315"); },
                     "fuzz.json: /com_height: too small: omega = sqrt(gravity / com_height) is not finite");
  const robot::Robot r = read("1e-300");  // small, but omega is finite: accepted, and reads back
  const std::string written = robot::robot_to_json(r).dump();
  EXPECT_EQ(robot::robot_from_document(io::parse_document(written, "written.json", "robot")).omega, r.omega);
}

// fuzz_mjcf (out of memory, malloc(2275300992) inside mj_loadXML): <size njmax="7506"> in
// a robot model. Without nstack MuJoCo 2.2 sizes mjData's stack to 5 njmax^2 + 40 numbers
// and allocates one while it compiles. compile_mujoco_text and load_mujoco_model refuse
// <size> beyond gaitkit's bounds (njmax and nconmax 2000, nstack and nuserdata 25e6).
TEST(FuzzRegression, MjcfSizeBeyondBounds) {
  const auto compile = [](const std::string& size) {
    const std::string mjcf = "<mujoco><size " + size + R"(/><worldbody>
      <geom name="floor" type="plane" size="1 1 1"/></worldbody></mujoco>)";
    return sim::compile_mujoco_text(sim::with_terrain(mjcf, "fuzz.xml", {}), "fuzz.xml");
  };
  expect_input_error([&] { compile(R"(njmax="7506" nconmax="200")"); },
                     "fuzz.xml: <size njmax=\"7506\">: more than gaitkit's bound 2000");
  expect_input_error([&] { compile(R"(nstack="300000000")"); }, "<size nstack=\"300000000\">");
  EXPECT_NE(compile(R"(njmax="1000" nconmax="200")"), nullptr);  // gait-robot describe --mjcf's sizes
}

// fuzz_mjcf (timeout: mj_forward did not return in 5 minutes, inside libccd's MPR): a box of
// half size 1.1e75 m ("0111...1.125") in a robot model whose geoms collide with each other.
// compile_mujoco_text refuses geom sizes and positions, body positions and joint values that
// are not finite or beyond 1000 (m, rad) before anything runs MuJoCo's collision.
TEST(FuzzRegression, MjcfShapeBeyondBounds) {
  const auto compile = [](const std::string& box) {
    const std::string mjcf = R"(<mujoco><worldbody><geom name="floor" type="plane" size="1 1 1"/>
      <body name="b" pos="0 0 1"><freejoint/><geom name="huge" type="box" size=")" + box + R"("/></body>
      </worldbody></mujoco>)";
    return sim::compile_mujoco_text(mjcf, "fuzz.xml");
  };
  expect_input_error([&] { compile("0.1 0.09 0111111111111111111111111111111111111111111111111111111111111111111111111111.125"); },
                     "fuzz.xml: MuJoCo model: size of geom 'huge': 1.1111111111111112e+74 is beyond gaitkit's bound 1000 (m, rad): not a robot model");
  EXPECT_NE(compile("0.1 0.09 0.125"), nullptr);
}

// fuzz_sweeppart (out of memory, malloc(2147483648) in shard_cells): a part that claims
// 42,949,672,967 cells, state=complete, with one row. Naming the missing cells listed every
// cell of the shard first; now they are counted and the first few named without the list.
TEST(FuzzRegression, SweepPartClaimingBillionsOfCells) {
  const std::string text =
      "# gaitkit.sweeppart/1 fingerprint=889bb8cd09820917 cells=42949672967 shard=0/2 state=complete\n"
      "cell,impulse_ns,onset_s,direction_deg,duration_s,lpf_cutoff_radps,pole1_re,pole2_re,pole3_re,strategy,recovered,"
      "fall_time_s,peak_zmp_deviation_m,modified_steps,replans,feasible,outcome,capturable_steps\n"
      "0,0,0,0,0.1,20,-0.5,-3.5017852589786256,-20,combined,0,3.855,0.13000000000000012,5,2,1,fell,\n";
  expect_input_error([&] { sim::parse_sweep_part(text, "part.csv"); },
                     "part.csv: state=complete, but 21474836483 cells of shard 0/2 are missing (2, 4, 6, 8, 10, ...)");
}
