#pragma once
// Closed-loop runs shared by the simulator tests: the default robot, a straight rest walk,
// the single support of a step, and a run that keeps every tick.
#include <optional>
#include <vector>

#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/closed_loop.h"
#include "support/plans.h"
#include "support/test_support.h"

namespace gaitkit::test {

inline robot::Robot default_robot() { return robot::load_robot((source_dir() / "data/robots/robot.json").string()); }

inline plan::Footsteps walk(int n = 10) {
  io::Json j = walk_json(n, "rest");
  j["com_height"] = 0.81;
  return footsteps(j);
}

// Time of the single support on step k.
inline double ss_start(const plan::Footsteps& f, int k) {
  const plan::Plan p = plan::plan_analytic(f);  // (a range-for over a temporary's member dangles)
  for (const auto& s : p.segments())
    if (s.spec.phase == plan::Phase::SS && s.spec.step == k) return s.t_start;
  return -1;
}

inline std::vector<sim::Tick> run(const plan::Footsteps& f, const std::optional<sim::SimPush>& push, const sim::SimConfig& cfg,
                           sim::SimResult* out = nullptr) {
  std::vector<sim::Tick> log;
  const auto res = sim::simulate(f, default_robot(), push, cfg, [&](const sim::Tick& t) { log.push_back(t); });
  if (out) *out = res;
  return log;
}


}  // namespace gaitkit::test
