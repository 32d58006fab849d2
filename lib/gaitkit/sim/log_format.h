#pragma once
// The closed-loop log: gait-sim's CSV (one row per control tick, units in the column
// names) and its sidecar LOG.meta.json (gaitkit.simlog/1). Every column is listed once,
// in log_columns(): its name, the canonical signal readers know it by (fit/log.h), and
// the Tick field it carries. The writer (write_log_row), the header, the sidecar and the
// readers (fit::gait_sim_map, fit::log_from_ticks) all walk that one list.
#include <optional>
#include <string>
#include <vector>

#include "gaitkit/io/csv.h"
#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/sim/push_profile.h"
#include "gaitkit/sim/tick.h"

namespace gaitkit::sim {

struct SimConfig;
struct SimResult;

struct LogColumn {
  enum class Kind { Number, Integer, Phase };
  std::string name;    ///< CSV header, unit in the name: "com_x_m"
  std::string signal;  ///< canonical signal name ("com_x"), "" for columns readers do not use
  Kind kind = Kind::Number;
  double (*number)(const Tick&) = nullptr;  ///< Kind::Number
  int (*integer)(const Tick&) = nullptr;    ///< Kind::Integer
};

/// Every column of the log, in order.
const std::vector<LogColumn>& log_columns();
/// The header row: the column names joined by commas.
const std::string& log_header();
/// The column carrying canonical signal `signal`, or nullptr.
const LogColumn* log_column_of_signal(const std::string& signal);
/// One row per tick, numbers in round-trip precision.
void write_log_row(io::CsvWriter& w, const Tick& t);
/// One cell of a row: column c of tick t (a row of chosen columns: gait-log's timeline).
void write_log_cell(io::CsvWriter& w, const LogColumn& c, const Tick& t);
/// The column named `name`, or nullptr.
const LogColumn* log_column_named(const std::string& name);

/// The walk the run actually executed: {"walk": the final walk (every reactive step in
/// it: the steps on the ground are never moved and the timing never changes, so its
/// contacts are the ones of every tick), "replan_times_s": the ticks whose re-plan moved
/// the walk}. The ideal trajectory of each tick (the re-planned one) is in the log's
/// ideal_* columns.
io::Json execution_json(const SimResult& r, const io::Json& walk_extra = io::Json::object());

/// The sidecar LOG.meta.json: what is needed to interpret the log (robot, walk with the
/// blocks of its document that gaitkit does not interpret, sensor setup, dt, controller
/// parameters, the executed walk: execution_json).
io::Json log_meta_json(const plan::Footsteps& walk, const robot::Robot& robot, const std::optional<SimPush>& push,
                       const SimConfig& cfg, const SimResult& r, const io::Json& walk_extra = io::Json::object());

}  // namespace gaitkit::sim
