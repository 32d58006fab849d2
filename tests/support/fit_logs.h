#pragma once
// Logs for the gait-fit tests: the simulator (sim::simulate) run with known parameters
// and realistic sensor noise (3 N on the forces, 0.05 m/s^2 on the IMU), in memory
// (simulate) or through the gait-sim tool into a CSV with its sidecar (gait_sim_log).
#include <gtest/gtest.h>

#include <cmath>
#include <complex>
#include <filesystem>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "gaitkit/fit/log.h"
#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/closed_loop.h"
#include "support/test_support.h"

namespace gaitkit::test {

using cd = std::complex<double>;

inline const robot::Robot& test_robot() {
  static const robot::Robot r = robot::load_robot((source_dir() / "data/robots/robot.json").string());
  return r;
}

/// A short rest walk (4.5 s with the settle time): 3 steps of 0.2 m.
inline plan::Footsteps short_walk() {
  const std::string js = R"({"schema":"gaitkit.footsteps/1","gravity":9.81,"com_height":0.8,
    "timing":{"single_support":0.7,"double_support":0.1,"rest_start":0.5,"rest_end":0.5},
    "start":{"phase":"rest"},"steps":[
      {"side":"left","position":[0.0,0.095,0.0]},{"side":"right","position":[0.0,-0.095,0.0]},
      {"side":"left","position":[0.2,0.095,0.0]},{"side":"right","position":[0.4,-0.095,0.0]},
      {"side":"left","position":[0.4,0.095,0.0]}]})";
  return plan::footsteps_from_document(io::parse_document(js, "short.json", "footsteps"));
}

inline plan::Footsteps straight_walk() { return plan::load_footsteps((source_dir() / "data/plans/straight.json").string()); }

struct SimLog {
  std::vector<sim::Tick> ticks;
  fit::Log log;
  sim::SimResult result;
};

struct SimSpec {
  double g = 20;
  std::vector<cd> poles;
  double magnitude = 60, direction_deg = 30;  // push; magnitude 0: none
  int step = 2;
  double force_noise = 3, imu_noise = 0.05, torque_noise = 0;
  std::uint64_t seed = 1;
  bool long_walk = false;
  std::string walk_file;  ///< a walk of data/plans (wins over long_walk)
  sim::Strategy strategy = sim::Strategy::Feedback;
  double fraction = 0.1, height = 0.8;  ///< push onset in the step, push height
};

inline SimLog simulate(const SimSpec& s) {
  const plan::Footsteps walk = !s.walk_file.empty() ? plan::load_footsteps((source_dir() / s.walk_file).string())
                               : s.long_walk       ? straight_walk()
                                                   : short_walk();
  sim::SimConfig cfg;
  cfg.strategy = s.strategy;
  cfg.lpf_cutoff = s.g;
  if (!s.poles.empty()) cfg.poles = control::Poles{s.poles[0], s.poles[1], s.poles[2]};
  cfg.sensors.force = {s.force_noise, 0, 0};
  cfg.sensors.torque = {s.torque_noise, 0, 0};
  cfg.sensors.imu = {s.imu_noise, 0, 0};
  cfg.sensors.seed = s.seed;
  std::optional<sim::SimPush> push;
  if (s.magnitude > 0) {
    std::ostringstream js;
    js << R"({"schema":"gaitkit.push/1","onset":{"step":)" << s.step << R"(,"fraction":)" << s.fraction
       << R"(},"duration":0.1,"profile":"rectangle","magnitude":)" << s.magnitude << R"(,"direction_deg":)"
       << s.direction_deg << R"(,"height":)" << s.height << "}";
    push = sim::sim_push_from_document(io::parse_document(js.str(), "push.json", "push"), "push.json",
                                       plan::plan_analytic(walk));
  }
  SimLog out;
  out.result = sim::simulate(walk, test_robot(), push, cfg, [&](const sim::Tick& t) { out.ticks.push_back(t); });
  out.log = fit::log_from_ticks(out.ticks, test_robot(), walk, "sim", &out.result.final_walk, out.result.replan_times);
  return out;
}

inline const double kOmega = std::sqrt(9.81 / 0.8);

// ----- logs on disk, through the tools ----------------------------------------------------

inline std::string q(const std::filesystem::path& p) { return "'" + p.string() + "'"; }

inline void write_push(const std::filesystem::path& p, double magnitude = 60) {
  write_file(p, R"({"schema":"gaitkit.push/1","onset":{"step":3,"fraction":0.1},"duration":0.1,)"
                R"("profile":"rectangle","magnitude":)" +
                    std::to_string(magnitude) + R"(,"direction_deg":20,"height":0.8})");
}

/// A gait-sim log of the straight walk with a 60 N push (and its sidecar) in dir.
inline std::filesystem::path gait_sim_log(const TempDir& dir, const std::string& name, const std::string& extra = "") {
  write_push(dir / "push.json");
  const std::filesystem::path log = dir / name;
  const auto r = run(q(tool("gait-sim")) + " run " + q(source_dir() / "data/plans/straight.json") + " --robot " +
                     q(source_dir() / "data/robots/robot.json") + " --push " + q(dir / "push.json") +
                     " --strategy feedback --force-noise 3 --imu-noise 0.05 " + extra + " -o " + q(log) +
                     " --summary " + q(dir / (name + ".summary.json")));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return log;
}

}  // namespace gaitkit::test
