#pragma once
// Push logs for gait-fit: gait-sim's CSV (sim/log_format.h, units in the
// column names) or a user's CSV with a column map, read into canonical signals in SI
// units, plus the robot and the walk (from the sidecar LOG.meta.json, or given).
//
// Column maps. A gaitkit.logmap/1 document (schemas/logmap.schema.json)
//   {"schema": "gaitkit.logmap/1", "delimiter": ",",
//    "columns": {"time": {"column": "t", "unit": "ms"}, "rf_fx": "RF_Fx", ...}}
// or the command-line form  time=t:ms,rf_fx=RF_Fx:kN,imu_ax=acc_x:g0*-1
// (signal=column[:unit][*scale]; the value read is column * unit factor * scale, so a
// sensor with the opposite sign convention takes *-1). Signals left out of a map are
// absent; when no map is given the gait-sim column names are used.
//
// Validation. Only the signals a problem uses are checked, when it asks for them
// (Log::require): a missing column, or a value that is not a finite number, is an
// InputError naming the file, the line, the column and the signal:
//   "log.csv: line 58 (data row 57), column 'com_x_m' (signal com_x): not a finite number: 'nan'".
// Time must be strictly increasing (checked on reading, same message form).
//
// The sidecar (gait-sim's LOG.meta.json, "gaitkit.simlog/1") is read for "robot", "walk"
// and "executed" (the walk as executed, with every reactive step, and the re-plan times:
// sim::execution_json) only; its "controller" block (the parameters gait-fit estimates)
// is never read.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot.h"

namespace gaitkit::sim {
struct Tick;
}

namespace gaitkit::fit {

enum class Quantity { Time, Length, Velocity, Acceleration, Force, Torque };

/// Canonical signals, SI units. Forces/torques: ankle F/T wrenches in the world frame at
/// the sensor (the ground reaction on the foot); imu: base linear acceleration (without
/// gravity); com*: the COG (or base) position/velocity estimate; ideal_*: the plan;
/// zmp_cmd: the commanded ZMP; zmp: the measured ZMP; fext: the filtered external force
/// (25); pdis: its ZMP equivalent (26)-(27); xdis/xdotdis: the disturbance state.
enum class Sig : int {
  time,
  rf_fx, rf_fy, rf_fz, rf_tx, rf_ty, rf_tz,
  lf_fx, lf_fy, lf_fz, lf_tx, lf_ty, lf_tz,
  imu_ax, imu_ay, imu_az,
  com_x, com_y, com_vx, com_vy,
  ideal_com_x, ideal_com_y, ideal_com_vx, ideal_com_vy, ideal_zmp_x, ideal_zmp_y,
  zmp_cmd_x, zmp_cmd_y, zmp_x, zmp_y,
  fext_x, fext_y, fext_z, pdis_x, pdis_y,
  xdis_x, xdis_y, xdotdis_x, xdotdis_y,
  count
};
inline constexpr int kSignalCount = static_cast<int>(Sig::count);

struct SignalInfo {
  const char* name;         ///< map key, e.g. "rf_fx"
  Quantity quantity;
  const char* sim_column;   ///< gait-sim log column
  const char* description;
};
const SignalInfo& signal_info(Sig s);
std::optional<Sig> signal_from_name(const std::string& name);
/// Factor to SI of a unit of a quantity ("ms" -> 1e-3); nullopt when unknown.
std::optional<double> unit_factor(Quantity q, const std::string& unit);
/// The accepted unit names of a quantity, for messages.
std::string unit_names(Quantity q);

struct ColumnSpec {
  std::string column;
  double factor = 1.0;  ///< unit factor * scale
};

struct LogMap {
  std::array<std::optional<ColumnSpec>, kSignalCount> columns;
  char delimiter = ',';
  std::string source = "gait-sim columns";  ///< where the map came from, for messages
};

/// The map of gait-sim's log columns (sim::log_columns).
LogMap gait_sim_map();
/// "signal=column[:unit][*scale],..." (InputError naming the entry).
LogMap parse_map_option(const std::string& text);
/// A gaitkit.logmap/1 document (validated against schemas/logmap.schema.json).
LogMap map_from_document(const io::Document& doc);
/// A file name (gaitkit.logmap/1) or the inline form, told apart by '='.
LogMap load_map(const std::string& file_or_inline);

/// Why the contacts of a log may be wrong: it does not say which walk was executed.
inline constexpr const char* kNoExecutedWalk =
    "the log does not say which walk was executed (no \"executed\" block in its sidecar, e.g. a user's log): "
    "the contacts of the given walk are assumed; after a reactive step the measured ZMP and its saturation are "
    "then wrong (give the executed walk with --walk, or log with gait-sim)";

struct Log {
  std::string source;                ///< file name for messages
  std::size_t rows = 0;
  std::array<std::vector<double>, kSignalCount> data;  ///< SI; empty when absent
  /// First non-finite value per signal (row index), for require().
  std::array<std::optional<std::size_t>, kSignalCount> bad_row;
  std::array<std::string, kSignalCount> bad_text;
  std::array<std::string, kSignalCount> column;  ///< column name, "" when not mapped
  std::vector<std::size_t> line;     ///< file line of each data row (1-based)
  std::optional<robot::Robot> robot;
  std::optional<plan::Footsteps> walk;
  std::string robot_source, walk_source;  ///< "sidecar", a file name, or ""
  /// The walk as executed (the sidecar's "executed" block): the contacts of every tick
  /// after reactive steps; empty when the log does not say (a user's log, an older sidecar).
  std::optional<plan::Footsteps> executed_walk;
  std::vector<double> replan_times;  ///< s (the executed block's), empty without one

  /// The walk whose contacts the robot had: the executed one when known, else the planned.
  const std::optional<plan::Footsteps>& contact_walk() const { return executed_walk ? executed_walk : walk; }

  bool has(Sig s) const { return !data[static_cast<int>(s)].empty(); }
  /// The values of a signal; InputError when missing or not finite ("needed by `who`").
  const std::vector<double>& require(Sig s, const std::string& who) const;
  /// Whether the signal is present and all finite (a present signal with a bad value
  /// still throws through require()).
  bool usable(Sig s) const { return has(s) && !bad_row[static_cast<int>(s)]; }
  const std::vector<double>& operator[](Sig s) const { return data[static_cast<int>(s)]; }
  double t(std::size_t k) const { return data[0][k]; }
};

struct ReadOptions {
  const LogMap* map = nullptr;       ///< nullptr: gait-sim columns
  bool sidecar = true;               ///< read LOG.meta.json when present
  std::optional<robot::Robot> robot; ///< --robot (wins over the sidecar)
  std::string robot_source;
  std::optional<plan::Footsteps> walk;
  std::string walk_source;
};

/// Parses CSV text (header line, then one row per sample; '#' lines and blank lines are
/// skipped). Time must be present and strictly increasing.
Log parse_log(const std::string& text, const std::string& source, const LogMap& map);
/// Reads a log file and, when asked, its sidecar.
Log read_log(const std::string& path, const ReadOptions& opt);
/// Reads the robot and the walk of a gait-sim sidecar (the controller block is ignored).
void read_sidecar(const std::string& path, Log& log);
/// The same from a parsed sidecar document (its source names it in messages).
void read_sidecar(const io::Document& doc, Log& log);

/// A log built in memory from simulator ticks (tests, benchmarks): the same signals
/// gait-sim's CSV carries.
/// `executed`: the walk the run executed (SimResult::final_walk) and its re-plan times.
Log log_from_ticks(const std::vector<sim::Tick>& ticks, const robot::Robot& robot, const plan::Footsteps& walk,
                   const std::string& source = "<ticks>", const plan::Footsteps* executed = nullptr,
                   const std::vector<double>& replan_times = {});

/// Writes a log (the signals present) as CSV with the gait-sim column names of the
/// canonical signals: for tests of the reader.
std::string log_to_csv(const Log& log);

}  // namespace gaitkit::fit
