#pragma once
// gait-log replay: the paper's estimator (24)-(25) (ERRATA E10), p_dis (26)-(27) (E11), the
// selector and alpha (28) (E12) and the reactive step (react/, through sim::ClosedLoop) run
// again over a recorded log (replay_plant.h), with the parameters the log was recorded with
// (its sidecar's "controller" block and dt_s) or others. The timeline has the controller's
// columns for every row; the decisions are the re-plans: when a step would have been
// triggered and how far each step would have moved.
//
// The replay is open loop over the recording: the controller sees the recorded sensors and
// COG state whatever it decides. Up to the first decision that differs from the recorded
// one, the replay is what the controller would have computed on the robot; after it, the
// recorded motion no longer follows from the decisions.
#include <optional>
#include <string>
#include <vector>

#include "gaitkit/fit/log.h"
#include "gaitkit/io/csv.h"
#include "gaitkit/io/json.h"
#include "gaitkit/sim/closed_loop.h"

namespace gaitkit::log {

/// Parameters given on the command line; empty ones come from the sidecar, else are
/// gait-sim's defaults.
struct ReplayOverrides {
  std::optional<double> lpf_cutoff, lock, max_deviation, support_margin, replan_period;
  std::optional<control::Poles> poles;
  bool limit_poles = false;
  std::optional<sim::Strategy> strategy;
  std::optional<int> window;
};

struct ReplaySetup {
  sim::SimConfig cfg;
  io::Json from = io::Json::object();  ///< parameter -> "sidecar", "option" or "default"
};

/// The replay's parameters: the overrides, else the sidecar's controller block (a
/// gaitkit.simlog/1 document; InputError "<sidecar>: /controller/lpf_cutoff_radps: ..."),
/// else the defaults. dt: the sidecar's dt_s, else the log's sampling period.
ReplaySetup replay_setup(const fit::Log& log, const io::Document* sidecar, const ReplayOverrides& o);

struct ReplayDecision {
  std::size_t row = 0;
  double t = 0;
  std::array<double, 2> selector{}, alpha{};
  std::vector<sim::StepDelta> moved;  ///< the steps this re-plan moved, and by how much
};

struct Replay {
  std::vector<sim::Tick> ticks;
  std::vector<ReplayDecision> decisions;
  sim::SimResult result;
  std::size_t rows_replayed = 0, rows = 0;
};

/// Replays the log: it needs the walk and the robot (sidecar or --walk/--robot), rows one
/// control period apart starting at the walk's t = 0 (InputError otherwise).
Replay replay_log(const fit::Log& log, const sim::SimConfig& cfg);

/// The timeline CSV: these columns of the gait-sim log (sim/log_format.h), same names.
const std::string& timeline_header();
void write_timeline_row(io::CsvWriter& csv, const sim::Tick& t);

/// The summary (gaitkit.replay/1, schemas/replay.schema.json).
io::Json replay_summary_json(const Replay& r, const fit::Log& log, const ReplaySetup& setup);

}  // namespace gaitkit::log
