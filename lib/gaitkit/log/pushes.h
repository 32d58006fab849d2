#pragma once
// The pushes of recorded experiments (gait-log pushes): each log (a gait-sim log with its
// sidecar, or a user's CSV with a column map, read by fit::read_log) -> the raw external
// force (24), ERRATA E10, rebuilt from the ankle wrenches and the IMU (fit::raw_external_force;
// never a ground-truth column) -> pushes (push_detect.h) placed in the walk's step cycle
// (step_cycle.h) -> the gaitkit.pushes/1 document (schemas/pushes.schema.json), one CSV
// row per push, and a gaitkit.push/1 simulation document per push (gait-sim run --push).
//
// Application height. The force (24) does not say where it acts. The height reported is
// the walk's COG height above the support at the onset (the robot's com_height without a
// walk), with height_source "assumed: COG height": the height gait-sim's LIPM plant
// applies a push at.
#include <optional>
#include <string>
#include <vector>

#include "gaitkit/fit/log.h"
#include "gaitkit/io/csv.h"
#include "gaitkit/io/json.h"
#include "gaitkit/log/push_detect.h"
#include "gaitkit/log/step_cycle.h"

namespace gaitkit::log {

struct LogPush {
  DetectedPush force;
  std::optional<StepCycle> cycle;  ///< empty without a walk
  double height = 0;               ///< m
  std::string height_source;
};

struct LogPushes {
  std::string source;
  std::size_t samples = 0;
  double duration = 0, dt = 0;  ///< s
  double mass = 0;              ///< kg, of (24)
  std::string model_source;     ///< robot (and walk) and where they came from
  NoiseLevel noise;
  int rejected = 0;
  std::vector<LogPush> pushes;
};

/// The pushes of one log; InputError when it has no robot (the mass of (24)) or lacks a
/// sensor column ("... needed by gait-log pushes (raw F_ext (24) from the sensors)").
LogPushes analyse_pushes(const fit::Log& log, const DetectorOptions& opt);

/// gaitkit.pushes/1 over several logs.
io::Json pushes_to_json(const std::vector<LogPushes>& logs, const DetectorOptions& opt);

/// The CSV table: one row per push, units in the header.
const std::string& pushes_csv_header();
void write_pushes_csv(io::CsvWriter& csv, const LogPushes& log);

/// The push as a gaitkit.push/1 simulation document: a rectangle of the detected duration
/// delivering the detected impulse in the detected direction, at the height reported.
/// It starts at the first pushed sample and ends with the period of the last one, so that a
/// simulation on the log's control period applies it on the same ticks (each of which
/// holds the push's mean over its period, SimPush::applied_force).
io::Json push_document(const LogPush& p);

}  // namespace gaitkit::log
