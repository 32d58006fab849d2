// The multibody plant (sim/mujoco_plant.h) on the HRP-2-class model: standing, sensors
// consistent with the contacts, the COG estimate, determinism, and gait-sim --plant mujoco.
#include <gtest/gtest.h>

#include <mujoco/mujoco.h>

#include <cmath>
#include <filesystem>
#include <set>
#include <sstream>

#include "gaitkit/control/estimator.h"
#include "gaitkit/io/json.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/mujoco_plant.h"
#include "support/sim_runs.h"

using namespace gaitkit;
namespace fs = std::filesystem;

namespace {

std::string model_path() { return (test::source_dir() / "data/robots/hrp2class.xml").string(); }

// Stands `seconds` on the walk's initial feet in the closed loop (feedback strategy: the
// plant realises the ZMP command, and without the controller's feedback the robot is the
// unstable pendulum it models) and returns the largest deviation of the true COG from the
// plan, with the sensors' consistency.
struct Standing {
  double drift = 0, force_error = 0, estimate_error = 0, fext = 0;
};
Standing stand(double seconds) {
  const robot::Robot robot = test::default_robot();
  plan::Footsteps still = test::walk(4);
  still.timing.rest_start = seconds + 1.0;  // no step within the test
  sim::SimConfig cfg;
  cfg.strategy = sim::Strategy::Feedback;
  sim::ClosedLoop loop(still, robot, cfg);
  sim::MujocoPlant plant(robot, model_path(), still, cfg.dt, cfg.sensors);
  Standing s;
  sim::RunOptions ro;
  ro.tick_limit = std::size_t(std::llround(seconds / cfg.dt));
  const sim::SimResult r = loop.run(plant, std::nullopt, [&](const sim::Tick& t) {
    if (t.t >= 0.5) {  // after the first 0.5 s of settling on the contacts
      s.fext = std::max(s.fext, t.fext_raw.head<2>().norm());
      s.force_error = std::max(s.force_error, std::abs(t.right.force.z() + t.left.force.z() - robot.mass * 9.81) / (robot.mass * 9.81));
    }
    for (int a = 0; a < 2; ++a) {
      s.drift = std::max(s.drift, std::abs(t.x[a] - t.ideal_x[a]));
      s.estimate_error = std::max(s.estimate_error, std::abs(t.ideal_x[a] + t.x_dis[a] - t.x[a]));
    }
  }, ro);
  EXPECT_FALSE(r.fall_time.has_value()) << r.fall_reason;
  EXPECT_EQ(r.ticks, ro.tick_limit);
  return s;
}

}  // namespace

// Standing 3 s on the walk's initial feet in the closed loop: the true COG stays within
// 5 mm of the plan (README: 10 s with gait-sim), the F/T sensors carry the weight (the soles are massless below them) within 2 %
// after 0.5 s of settling, the horizontal F_ext (24) stays small, and the COG estimate
// from the encoders and the IMU is the true COG within 1 mm.
TEST(MujocoPlant, StandsWithConsistentSensors) {
  const Standing s = stand(3.0);
  EXPECT_LT(s.drift, 0.005);
  EXPECT_LT(s.force_error, 0.02);
  EXPECT_LT(s.estimate_error, 1e-3);
  EXPECT_LT(s.fext, 15.0) << "N: settling transients only";
}

// The closed loop on the multibody robot walks a 6-step walk to the end without falling,
// the estimated COG on the plan within 1 cm RMS and 2 cm at most, the measured ZMP inside
// the support polygon in 98 % of the ticks (README states what this is against the targets),
// the legs never touching each other; two runs are byte-identical.
TEST(MujocoPlant, WalksDeterministically) {
  const robot::Robot robot = test::default_robot();
  const plan::Footsteps walk = test::walk(6);
  sim::SimConfig cfg;
  sim::ClosedLoop loop(walk, robot, cfg);
  int self_contacts = 0;  // the most robot-robot contacts in a tick (the legs never touch)
  auto once = [&](std::vector<double>& trace) {
    sim::MujocoPlant plant(robot, model_path(), walk, cfg.dt, cfg.sensors);
    const sim::MujocoIndex index = sim::index_mujoco_model(plant.model(), model_path());
    return loop.run(plant, std::nullopt, [&](const sim::Tick& t) {
      trace.push_back(t.x[0] + t.p[1] + t.right.force.z());
      self_contacts = std::max(self_contacts, sim::floor_contacts(plant.model(), plant.data(), index).self_points);
    });
  };
  std::vector<double> a, b;
  const sim::SimResult r1 = once(a), r2 = once(b);
  EXPECT_EQ(a, b);
  EXPECT_EQ(self_contacts, 0);
  EXPECT_EQ(r1.plant, "mujoco");
  std::printf("[ measured ] 6-step walk: recovered %d, COG tracking RMS %.4f m, max %.4f m, ZMP inside %.4f\n",
              int(r1.recovered), r1.com_tracking_rms, r1.com_tracking_max, r1.zmp_inside_support_fraction);
  EXPECT_TRUE(r1.recovered) << r1.fall_reason << " at " << r1.fall_time.value_or(-1);
  EXPECT_LT(r1.com_tracking_rms, 0.006);  // 0.29 cm measured (README: multibody status; the target is 1 cm)
  EXPECT_LT(r1.com_tracking_max, 0.012);  // 0.74 cm measured (target 3 cm)
  EXPECT_GT(r1.zmp_inside_support_fraction, 0.98);
}

// The estimator's acceleration (sim::ComAcceleration) on the multibody robot: the 6-step
// walk, feedback strategy, a 20 N s forward push (200 N for 0.1 s) 0.2 s into the single
// support of step 2. The chest IMU's acceleration is not the COG's (the legs swing under
// it): (24) with it reads the gait as force. The kinematic one (the IMU's plus the second
// difference of the COG's offset from the IMU, from the encoders and the IMU orientation)
// is the true COG acceleration: (24) then gives the applied push, and its impulse is the
// push's within 15 % (the ground truth is the log's push column, never read by the controller).
TEST(MujocoPlant, KinematicComAccelerationSeesThePushNotTheGait) {
  const robot::Robot robot = test::default_robot();
  const plan::Footsteps walk = test::walk(6);
  const double onset = test::ss_start(walk, 2) + 0.2;
  const sim::SimPush push = sim::SimPush::with_impulse(20.0, onset, 0.1, 0.0, sim::Profile::Rectangle);
  struct Measured {
    double quiet_rms = 0, acc_error_rms = 0, impulse = 0, applied = 0;
  };
  auto measure = [&](sim::ComAcceleration acc) {
    sim::SimConfig cfg;
    cfg.strategy = sim::Strategy::Feedback;
    cfg.sensors.com_acceleration = acc;
    sim::ClosedLoop loop(walk, robot, cfg);
    sim::MujocoPlant plant(robot, model_path(), walk, cfg.dt, cfg.sensors);
    Measured m;
    double ss = 0, ea = 0;
    int n = 0, na = 0;
    loop.run(plant, push, [&](const sim::Tick& t) {
      if (t.t >= 0.5 && t.t < onset - 0.05) {  // walking, before the push
        ss += t.fext_raw.head<2>().squaredNorm();
        ++n;
      }
      if (t.t >= 0.5 && t.t < onset + 0.3) {
        ea += (t.imu.head<2>() - Eigen::Vector2d(t.a[0], t.a[1])).squaredNorm();
        ++na;
      }
      if (t.t >= onset - 0.02 && t.t < onset + 0.12) {
        m.impulse += t.fext_raw.x() * cfg.dt;
        m.applied += t.push.x() * cfg.dt;
      }
    });
    m.quiet_rms = std::sqrt(ss / std::max(1, n));
    m.acc_error_rms = std::sqrt(ea / std::max(1, na));
    return m;
  };
  const Measured imu = measure(sim::ComAcceleration::Imu), kin = measure(sim::ComAcceleration::Kinematic);
  std::printf("[ measured ] F_ext (24) while walking, RMS: IMU %.2f N, kinematic %.2f N; acceleration error RMS "
              "%.3f / %.3f m/s^2; impulse %.2f / %.2f N s (applied %.2f N s)\n",
              imu.quiet_rms, kin.quiet_rms, imu.acc_error_rms, kin.acc_error_rms, imu.impulse, kin.impulse, kin.applied);
  EXPECT_NEAR(kin.applied, 20.0, 1e-6);
  EXPECT_LT(kin.quiet_rms, 0.25 * imu.quiet_rms);
  EXPECT_LT(kin.acc_error_rms, 0.25 * imu.acc_error_rms);
  EXPECT_NEAR(kin.impulse, kin.applied, 0.15 * kin.applied);
}

// The ground-reaction stabiliser and the angular-momentum compensation (mujoco_plant.h,
// stabilizer.h) make the measured ZMP follow the command: on the 6-step walk its RMS distance
// from the command, over the whole walk and over the single supports (where the swinging leg's
// angular momentum moved it 4-5 cm), is well below the plant's without them (MujocoPlantOptions
// with both off, as `gait-sim --stabilizer off`), the walk still recovered.
TEST(MujocoPlant, StabilizerMakesTheMeasuredZmpFollowTheCommand) {
  const robot::Robot robot = test::default_robot();
  const plan::Footsteps walk = test::walk(6);
  sim::SimConfig cfg;
  cfg.sensors.com_acceleration = sim::ComAcceleration::Kinematic;
  sim::ClosedLoop loop(walk, robot, cfg);
  struct Rms {
    double all = 0, ss = 0;
    bool recovered = false;
  };
  auto run = [&](const sim::MujocoPlantOptions& opt) {
    sim::MujocoPlant plant(robot, model_path(), walk, cfg.dt, cfg.sensors, opt);
    double all = 0, ss = 0;
    int n = 0, ns = 0;
    const sim::SimResult r = loop.run(plant, std::nullopt, [&](const sim::Tick& t) {
      const double e2 = std::pow(t.p_meas[0] - t.p_cmd[0], 2) + std::pow(t.p_meas[1] - t.p_cmd[1], 2);
      all += e2, ++n;
      if (t.phase == plan::Phase::SS) ss += e2, ++ns;
    });
    return Rms{std::sqrt(all / n), std::sqrt(ss / ns), r.recovered};
  };
  sim::MujocoPlantOptions off;
  off.stabilizer = sim::StabilizerGains{};
  off.momentum_compensation = 0;
  const Rms with = run(sim::MujocoPlantOptions{}), without = run(off);
  std::printf("[ measured ] measured ZMP vs command, RMS: %.2f cm (single supports %.2f cm) with the stabiliser, "
              "%.2f cm (%.2f cm) without\n",
              100 * with.all, 100 * with.ss, 100 * without.all, 100 * without.ss);
  EXPECT_TRUE(with.recovered);
  EXPECT_TRUE(without.recovered);
  EXPECT_LT(with.all, 0.8 * without.all);
  EXPECT_LT(with.ss, 0.6 * without.ss);
}

// The stabiliser's admittances are for ankle servos of 30000 N m/rad (gait-robot's export):
// on a model with servos twice as stiff the plant halves them, so that the moment and force
// loops keep their bandwidth; on the shipped model they are the documented ones exactly.
TEST(MujocoPlant, StabilizerGainsFollowTheAnkleServos) {
  const robot::Robot robot = test::default_robot();
  const plan::Footsteps walk = test::walk(6);
  const sim::SensorSetup sensors;
  const sim::StabilizerGains doc = sim::MujocoPlantOptions::default_stabilizer();
  const sim::MujocoPlant shipped(robot, model_path(), walk, 1e-3, sensors);
  EXPECT_EQ(shipped.stabilizer_gains().ankle_admittance, doc.ankle_admittance);
  EXPECT_EQ(shipped.stabilizer_gains().force_admittance, doc.force_admittance);
  std::string text = test::read_file(model_path());
  std::size_t n = 0;
  for (std::size_t at = text.find("gainprm=\"30000\""); at != std::string::npos; at = text.find("gainprm=\"30000\"", at))
    text.replace(at, 15, "gainprm=\"60000\""), ++n;
  for (std::size_t at = text.find("biasprm=\"0 -30000 "); at != std::string::npos; at = text.find("biasprm=\"0 -30000 ", at))
    text.replace(at, 18, "biasprm=\"0 -60000 ");
  ASSERT_GT(n, 12u) << "the model's servos";
  test::TempDir tmp;
  test::write_file(tmp / "stiff.xml", text);
  const sim::MujocoPlant stiff(robot, (tmp / "stiff.xml").string(), walk, 1e-3, sensors);
  EXPECT_DOUBLE_EQ(stiff.stabilizer_gains().ankle_admittance, 0.5 * doc.ankle_admittance);
  EXPECT_DOUBLE_EQ(stiff.stabilizer_gains().force_admittance, 0.5 * doc.force_admittance);
}

// A sweep's pushes act on the multibody robot where --push-height says, as a run's push
// document's height: a one-cell sweep at 0.81 m gives the run's outcome and peak ZMP
// deviation exactly, and the default (the root body's COM) another one.
TEST(MujocoPlantCli, SweepPushHeightActsAsARunsPush) {
  test::TempDir tmp;
  const std::string sim = test::tool("gait-sim").string();
  const std::string walk = (test::source_dir() / "data/plans/straight.json").string() + " --robot " +
                           (test::source_dir() / "data/robots/robot.json").string();
  const std::string mb = " --plant mujoco --model " + model_path() + " --com-acceleration kinematic --strategy feedback";
  test::write_file(tmp / "push.json", R"({"schema":"gaitkit.push/1","onset":{"step":3,"fraction":0.5},"duration":0.1,)"
                                      R"("profile":"rectangle","magnitude":250,"direction_deg":0,"height":0.81})");
  const auto run = test::run(sim + " run " + walk + mb + " --push " + (tmp / "push.json").string() + " -o " +
                             (tmp / "log.csv").string() + " --summary " + (tmp / "run.json").string());
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const io::Json summary = io::Json::parse(test::read_file(tmp / "run.json"));
  auto cell = [&](const std::string& extra) {
    const auto r = test::run(sim + " sweep " + walk + mb + " --impulse 25 --onset 0.35 --direction 0 -q" + extra +
                             " -o " + (tmp / "map.csv").string());
    EXPECT_EQ(r.exit_code, 0) << r.err;
    std::istringstream in(test::read_file(tmp / "map.csv"));
    std::string header, row;
    std::getline(in, header);
    std::getline(in, row);
    std::vector<std::string> f;
    std::stringstream rs(row);
    for (std::string v; std::getline(rs, v, ',');) f.push_back(v);
    EXPECT_EQ(header.substr(0, 9), "impulse_n") << header;
    return f;  // ...,strategy,recovered,fall_time_s,peak_zmp_deviation_m,modified_steps,replans
  };
  const auto at_height = cell(" --push-height 0.81"), at_root = cell("");
  ASSERT_GE(at_height.size(), 14u);
  ASSERT_GE(at_root.size(), 14u);
  EXPECT_EQ(at_height[9], summary["recovered"].get<bool>() ? "1" : "0");
  EXPECT_NEAR(std::stod(at_height[11]), summary["peak_zmp_deviation_m"].get<double>(), 1e-12);
  EXPECT_NE(at_root[11], at_height[11]) << "the push height changes what the robot does";
  const auto lipm = test::run(sim + " sweep " + walk + " --impulse 25 --push-height 0.81 -q -o " + (tmp / "lipm.csv").string());
  EXPECT_EQ(lipm.exit_code, 2);
  EXPECT_NE(lipm.err.find("--push-height: only with --plant mujoco"), std::string::npos) << lipm.err;
  EXPECT_FALSE(std::filesystem::exists(tmp / "lipm.csv"));
}

TEST(MujocoPlantCli, ModelErrorsExit2) {
  test::TempDir tmp;
  const std::string sim = test::tool("gait-sim").string();
  const std::string base = sim + " run " + (test::source_dir() / "data/plans/straight.json").string() + " --robot " +
                           (test::source_dir() / "data/robots/robot.json").string();
  test::write_file(tmp / "bad.xml", "<mujoco><worldbody><geom type='box'/></worldbody>");
  struct Case {
    std::string extra, start;
  };
  for (const Case& c : {Case{" --plant mujoco", "--plant mujoco: give the robot's model with --model"},
                        Case{" --model x.xml", "--model: only with --plant mujoco"},
                        Case{" --stabilizer off", "--stabilizer: only with --plant mujoco"},
                        Case{" --plant mujoco --model " + (tmp / "none.xml").string(), (tmp / "none.xml").string() + ": MuJoCo: "},
                        Case{" --plant mujoco --model " + (tmp / "bad.xml").string(), (tmp / "bad.xml").string() + ": MuJoCo: "}}) {
    const auto r = test::run(base + c.extra + " -o " + (tmp / "log.csv").string());
    EXPECT_EQ(r.exit_code, 2) << c.extra << ": " << r.err;
    EXPECT_NE(r.err.find(c.start), std::string::npos) << r.err;
    EXPECT_FALSE(std::filesystem::exists(tmp / "log.csv"));
  }
}

// A step across the stance foot: the first swing (left, step 2) lands 0.2 m to the right of
// the right foot, the feedback strategy keeps the steps where they are. The swinging left leg
// meets the right leg in that single support: robot-robot contacts between the two legs, the
// plant's fall "self-contact" (fallen()), which is gait-sim's summary fall_reason.
TEST(MujocoPlant, StepAcrossTheStanceFootIsASelfContact) {
  const robot::Robot robot = test::default_robot();
  io::Json doc = test::walk_json(4, "rest");
  doc["com_height"] = 0.81;
  doc["steps"][2]["position"] = {0.1, -0.29, 0.0};
  const plan::Footsteps walk = test::footsteps(doc);
  sim::SimConfig cfg;
  cfg.strategy = sim::Strategy::Feedback;
  sim::ClosedLoop loop(walk, robot, cfg);
  sim::MujocoPlant plant(robot, model_path(), walk, cfg.dt, cfg.sensors);
  const sim::MujocoIndex index = sim::index_mujoco_model(plant.model(), model_path());
  std::set<std::string> touching;  // "body / body" of the robot-robot contacts
  const sim::SimResult r = loop.run(plant, std::nullopt, [&](const sim::Tick&) {
    const mjModel* m = plant.model();
    const mjData* d = plant.data();
    for (int k = 0; k < d->ncon; ++k) {
      const int b1 = m->geom_bodyid[d->contact[k].geom1], b2 = m->geom_bodyid[d->contact[k].geom2];
      if (b1 != 0 && b2 != 0)
        touching.insert(std::string(mj_id2name(m, mjOBJ_BODY, b1)) + " / " + mj_id2name(m, mjOBJ_BODY, b2));
    }
  });
  const double ss = test::ss_start(walk, 1);  // standing on the right foot (step 1), swinging step 2
  std::string pairs;
  for (const std::string& pair : touching) pairs += (pairs.empty() ? "" : ", ") + pair;
  std::printf("[ measured ] step across the stance foot: %s at %.3f s (single support from %.3f s): %s\n",
              r.fall_reason.c_str(), r.fall_time.value_or(-1), ss, pairs.c_str());
  ASSERT_TRUE(r.fall_time.has_value());
  EXPECT_EQ(r.fall_reason, "self-contact");
  EXPECT_GT(*r.fall_time, ss);
  EXPECT_LT(*r.fall_time, ss + 0.7);
  EXPECT_EQ(plant.fallen().value_or(""), "self-contact");
  ASSERT_FALSE(touching.empty());
  for (const std::string& pair : touching)
    EXPECT_TRUE(pair.rfind("l_", 0) == 0 ? pair.find(" / r_") != std::string::npos : pair.find(" / l_") != std::string::npos)
        << pair;
  // gait-sim's summary says it
  test::TempDir tmp;
  test::write_file(tmp / "cross.json", doc.dump());
  const auto run = test::run(test::tool("gait-sim").string() + " run " + (tmp / "cross.json").string() + " --robot " +
                             (test::source_dir() / "data/robots/robot.json").string() +
                             " --strategy feedback --plant mujoco --model " + model_path() + " --summary -");
  ASSERT_EQ(run.exit_code, 0) << run.err;
  const io::Json summary = io::Json::parse(run.out);
  EXPECT_EQ(summary["fall_reason"], "self-contact");
  EXPECT_FALSE(summary["recovered"].get<bool>());
}

// JVRC-1 (../shared, read-only) walks the 6-step walk on the multibody plant: its model from
// gait-robot describe at the half-sitting posture with the knees' force limit raised to
// 200 N m (the URDF gives 100 N m to every body joint, and the knees need 120-150 N m at a
// 0.81 m COG: with 100 N m it sags and falls, README), combined strategy, kinematic COG
// acceleration: recovered, the estimated COG on the plan within 1 cm RMS and 3 cm, the
// measured ZMP inside the support in 99 % of the ticks.
TEST(MujocoPlant, Jvrc1Walks) {
  GAITKIT_REQUIRE_SHARED();
  const fs::path jv = test::shared_dir() / "robots" / "jvrc1";
  if (!fs::exists(jv / "jvrc1.urdf")) GTEST_SKIP() << jv / "jvrc1.urdf" << " not found: JVRC-1 absent, test skipped";
  test::TempDir tmp;
  auto q = [](const fs::path& p) { return "'" + p.string() + "'"; };
  const auto res = test::run(q(test::tool("gait-robot")) + " describe " + q(jv / "jvrc1.urdf") + " --posture " +
                             q(jv / "half-sitting.json") + " --sole-file " + q(jv / "R_ANKLE_P_S.rsdf") + " --sole-file " +
                             q(jv / "L_ANKLE_P_S.rsdf") + " --ft rfsensor --ft lfsensor --effort '*_KNEE=200' --mjcf " +
                             q(tmp / "jvrc1.xml") + " -o " + q(tmp / "robot.json"));
  ASSERT_EQ(res.exit_code, 0) << res.err;
  const robot::Robot robot = robot::load_robot((tmp / "robot.json").string());
  const plan::Footsteps walk = test::walk(6);
  sim::SimConfig cfg;
  cfg.sensors.com_acceleration = sim::ComAcceleration::Kinematic;
  sim::ClosedLoop loop(walk, robot, cfg);
  sim::MujocoPlant plant(robot, (tmp / "jvrc1.xml").string(), walk, cfg.dt, cfg.sensors);
  const sim::SimResult r = loop.run(plant, std::nullopt);
  std::printf("[ measured ] JVRC-1, 6-step walk: recovered %d, COG tracking RMS %.4f m, max %.4f m, ZMP inside %.4f\n",
              int(r.recovered), r.com_tracking_rms, r.com_tracking_max, r.zmp_inside_support_fraction);
  EXPECT_TRUE(r.recovered) << r.fall_reason << " at " << r.fall_time.value_or(-1);
  EXPECT_LT(r.com_tracking_rms, 0.01);
  EXPECT_LT(r.com_tracking_max, 0.03);
  EXPECT_GT(r.zmp_inside_support_fraction, 0.99);
}

// gait-fit on a multibody log (issue 13): the robot walks straight.json under the feedback
// with g_LPF 25 rad/s and poles -12, -3.4, -1.3 (not the defaults), a 20 N s forward push 0.3
// into the single support of step 3, 3 N / 0.05 m/s^2 sensor noise. Against the controller's
// own output (the logged ZMP command, --target auto) the fit identifies the commanded values
// (the plant does not enter). Against what the robot did (--target zmp, the measured ZMP: the
// LIPM does not model the legs' angular momentum, 2 cm RMS) it may say the model does not
// explain the data, but whatever it reports lies within 3 reported std of the truth: never a
// confident wrong number.
TEST(MujocoPlantCli, FitOnAMultibodyLogIsExactOrSilent) {
  test::TempDir tmp;
  test::write_file(tmp / "push.json", R"({"schema":"gaitkit.push/1","onset":{"step":3,"fraction":0.3},"duration":0.1,)"
                                      R"("profile":"rectangle","magnitude":200,"direction_deg":0,"height":0.81})");
  const auto sim = test::run(test::tool("gait-sim").string() + " run " + (test::source_dir() / "data/plans/straight.json").string() +
                             " --robot " + (test::source_dir() / "data/robots/robot.json").string() + " --plant mujoco --model " +
                             model_path() + " --com-acceleration kinematic --strategy feedback --lpf-cutoff 25 --poles -12,-3.4,-1.3" +
                             " --force-noise 3 --imu-noise 0.05 --push " + (tmp / "push.json").string() + " -o " +
                             (tmp / "log.csv").string() + " --summary " + (tmp / "summary.json").string());
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  ASSERT_TRUE(io::Json::parse(test::read_file(tmp / "summary.json"))["recovered"].get<bool>());
  const std::array<double, 4> truth{25, -12, -3.4, -1.3};
  auto values = [](const io::Json& j) {
    std::array<io::Json, 4> v{j["lpf_cutoff_radps"], j["poles"][0], j["poles"][1], j["poles"][2]};
    return v;
  };
  for (const char* target : {"auto", "zmp"}) {
    const std::string out = (tmp / (std::string(target) + ".json")).string();
    const auto fit = test::run(test::tool("gait-fit").string() + " joint " + (tmp / "log.csv").string() + " --target " + target +
                               " -q -o " + out);
    ASSERT_EQ(fit.exit_code, 0) << target << ": " << fit.err;
    const io::Json j = io::Json::parse(test::read_file(out));
    const auto v = values(j);
    for (std::size_t i = 0; i < 4; ++i) {
      if (std::string(target) == "auto") {
        ASSERT_TRUE(v[i]["value"].is_number()) << j.dump();
        EXPECT_NEAR(v[i]["value"].get<double>(), truth[i], 1e-9 * std::abs(truth[i])) << "the command is the controller's own";
      } else if (v[i]["value"].is_number()) {
        EXPECT_LE(std::abs(v[i]["value"].get<double>() - truth[i]), 3 * v[i]["std"].get<double>())
            << "parameter " << i << ": a confident wrong number\n" << j.dump();
      }
    }
  }
}

// The paper's split on the multibody robot (combined strategy, the 6-step walk, forward
// pushes 0.81 m high): a push the selector (28) keeps inside the support (8 N s as 40 N for
// 0.2 s, the middle of the single support of step 2) is suppressed by the feedback alone:
// recovered, no re-plan, no step moved. A large early one (33 N s as 330 N for 0.1 s, 0.1 s
// into the same single support; feedback alone falls there: with the ground-reaction
// stabiliser it holds 30 N s) is recovered with a reactive
// step: the next free step lands further forward. The estimator takes the kinematic COG
// acceleration (the chest IMU's reads the gait as force, see above).
sim::SimResult push_run(double impulse, double into_ss, double duration, sim::Strategy strategy) {
  const robot::Robot robot = test::default_robot();
  const plan::Footsteps walk = test::walk(6);
  sim::SimConfig cfg;
  cfg.strategy = strategy;
  cfg.sensors.com_acceleration = sim::ComAcceleration::Kinematic;
  sim::ClosedLoop loop(walk, robot, cfg);
  sim::MujocoPlant plant(robot, model_path(), walk, cfg.dt, cfg.sensors);
  const double onset = test::ss_start(walk, 2) + into_ss;
  const sim::SimResult r =
      loop.run(plant, sim::SimPush::with_impulse(impulse, onset, duration, 0.0, sim::Profile::Rectangle));
  std::printf("[ measured ] %.0f N s at %.2f s into SS 2 (%s): recovered %d (%s), re-plans %d, COG tracking RMS %.4f m\n",
              impulse, into_ss, sim::to_string(strategy), int(r.recovered), r.fall_reason.c_str(), r.replans,
              r.com_tracking_rms);
  return r;
}

TEST(MujocoPlant, SmallPushIsSuppressedByTheFeedbackAlone) {
  const sim::SimResult r = push_run(8.0, 0.25, 0.2, sim::Strategy::Combined);
  EXPECT_TRUE(r.recovered) << r.fall_reason;
  EXPECT_EQ(r.replans, 0);
  EXPECT_TRUE(r.modified_steps.empty());
}

TEST(MujocoPlant, LargeEarlyPushChangesAStep) {
  const sim::SimResult r = push_run(33.0, 0.1, 0.1, sim::Strategy::Combined);
  EXPECT_TRUE(r.recovered) << r.fall_reason << " at " << r.fall_time.value_or(-1);
  ASSERT_GT(r.replans, 0);
  ASSERT_FALSE(r.modified_steps.empty());
  EXPECT_EQ(r.modified_steps.front().index, 3) << "the step the swing foot is moving to";
  EXPECT_GT(r.modified_steps.front().delta.x(), 0.02) << "m: forward, with the push";
  const sim::SimResult fb = push_run(33.0, 0.1, 0.1, sim::Strategy::Feedback);
  EXPECT_FALSE(fb.recovered) << "the feedback alone cannot hold this push (else the test shows nothing)";
}

// A sweep finishes copies of one undisturbed start (Plant::clone, ClosedLoop::rebind): on the
// multibody plant a copy taken before the push runs exactly as the run it was copied from.
TEST(MujocoPlant, CopyAtTheStartOfAPushRunsAsTheOriginal) {
  const robot::Robot robot = test::default_robot();
  const plan::Footsteps walk = test::walk(6);
  sim::SimConfig cfg;
  const double onset = test::ss_start(walk, 2) + 0.2;
  const sim::SimPush push = sim::SimPush::with_impulse(8.0, onset, 0.1, 0.0, sim::Profile::Rectangle);
  sim::ClosedLoop loop(walk, robot, cfg);
  sim::MujocoPlant plant(robot, model_path(), walk, cfg.dt, cfg.sensors);
  loop.start(plant);
  loop.run_undisturbed_to(plant, std::size_t(std::llround(onset / cfg.dt)) - 5);
  sim::ClosedLoop copy_loop = loop;
  const std::unique_ptr<sim::Plant> copy = plant.clone();
  copy_loop.rebind(*copy);
  std::vector<double> a, b;
  const sim::SimResult r1 = loop.finish(plant, push, [&](const sim::Tick& t) { a.push_back(t.x[0] + t.x[1] + t.p[0]); });
  const sim::SimResult r2 = copy_loop.finish(*copy, push, [&](const sim::Tick& t) { b.push_back(t.x[0] + t.x[1] + t.p[0]); });
  EXPECT_EQ(a, b);
  EXPECT_EQ(r1.recovered, r2.recovered);
  EXPECT_EQ(r1.peak_zmp_deviation, r2.peak_zmp_deviation);
  EXPECT_GT(a.size(), 1000u);
}

// gait-sim sweep --plant mujoco: the same map with 1 and 2 threads, the unpushed cell
// recovered; the fingerprint names the model (a part of a LIPM sweep does not merge with it).
TEST(MujocoPlantCli, SweepIsDeterministicAcrossThreads) {
  test::TempDir tmp;
  const std::string base = test::tool("gait-sim").string() + " sweep " +
                           (test::source_dir() / "data/plans/straight.json").string() + " --robot " +
                           (test::source_dir() / "data/robots/robot.json").string() + " --plant mujoco --model " +
                           model_path() + " --impulse 0,10 --onset 0.2 --strategy feedback -q";
  const auto one = test::run(base + " --threads 1 -o " + (tmp / "m1.csv").string());
  const auto two = test::run(base + " --threads 2 -o " + (tmp / "m2.csv").string());
  ASSERT_EQ(one.exit_code, 0) << one.err;
  ASSERT_EQ(two.exit_code, 0) << two.err;
  const std::string m1 = test::read_file(tmp / "m1.csv");
  EXPECT_EQ(m1, test::read_file(tmp / "m2.csv"));
  std::vector<std::string> rows;
  for (std::size_t a = 0, b; a < m1.size(); a = b + 1) rows.push_back(m1.substr(a, (b = m1.find('\n', a)) - a));
  ASSERT_EQ(rows.size(), 3u) << m1;
  EXPECT_EQ(rows[1].rfind("0,0.2,0,", 0), 0u) << rows[1];
  EXPECT_NE(rows[1].find(",feedback,1,"), std::string::npos) << rows[1];
  const auto no_model = test::run(base.substr(0, base.find(" --model")) + " -o " + (tmp / "m3.csv").string());
  EXPECT_EQ(no_model.exit_code, 2);
  EXPECT_EQ(no_model.err, "gait-sim: --plant mujoco: give the robot's model with --model\n");
}
