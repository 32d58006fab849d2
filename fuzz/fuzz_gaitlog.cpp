// libFuzzer harness: gait-log over a log (gait-sim's CSV) and its sidecar.
//   fit::parse_log(gait-sim columns) -> log::analyse_pushes (the detector on any finite
//   data) -> pushes_to_json, push_document; the sidecar's controller block
//   (log::replay_setup: poles in every form, strategy, window, reach) -> log::replay_log
//   (the closed loop over the rows, off the control period refused).
//
// Input: the log CSV, optionally followed by a NUL byte and the sidecar JSON. The robot and
// the walk are fixed (a hand-written robot, a short rest walk), so the replay is short.
#include "fuzz_common.h"
#include "gaitkit/fit/log.h"
#include "gaitkit/io/json.h"
#include "gaitkit/log/pushes.h"
#include "gaitkit/log/replay.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot_json.h"

namespace {

constexpr const char* kRobot =
    R"({"schema":"gaitkit.robot/1","mass":58,"com_height":0.8,"sole":{"length":0.24,"width":0.14}})";

const gaitkit::plan::Footsteps& fixed_walk() {
  static const gaitkit::plan::Footsteps w = gaitkit::fuzz::small_rest_walk(
      R"({"single_support": 0.1, "double_support": 0.02, "rest_start": 0.04, "rest_end": 0.04})");
  return w;
}
const gaitkit::robot::Robot& fixed_robot() {
  static const gaitkit::robot::Robot r =
      gaitkit::robot::robot_from_document(gaitkit::io::parse_document(kRobot, "robot.json", "robot"));
  return r;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)fixed_walk();
  (void)fixed_robot();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gaitkit;
  std::string_view side_text;
  const std::string_view csv = fuzz::split_at_nul(fuzz::as_text(data, size), &side_text);
  fit::Log lg;
  if (!fuzz::expected_errors_only([&] { lg = fit::parse_log(std::string(csv), "log.csv", fit::gait_sim_map()); }))
    return 0;
  lg.robot = fixed_robot();
  lg.walk = fixed_walk();
  fuzz::expected_errors_only([&] {
    const log::LogPushes p = log::analyse_pushes(lg, {});
    (void)log::pushes_to_json({p}, {}).dump();
    for (const auto& push : p.pushes) (void)log::push_document(push).dump();
  });
  std::optional<io::Document> side;
  if (!side_text.empty() &&
      !fuzz::expected_errors_only([&] { side = io::parse_document(side_text, "log.csv.meta.json", ""); }))
    return 0;
  fuzz::expected_errors_only([&] {
    const log::ReplaySetup s = log::replay_setup(lg, side ? &*side : nullptr, {});
    if (lg.rows > 2000) return;  // the replay of a long log: slow, not more coverage
    const log::Replay r = log::replay_log(lg, s.cfg);
    (void)log::replay_summary_json(r, lg, s).dump();
  });
  return 0;
}
