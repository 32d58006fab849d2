#pragma once
// Recovery maps: a grid of pushes (impulse x onset within the step cycle x direction x
// push duration x LPF cut-off x poles x strategy), each cell one closed-loop simulation,
// run in parallel on std::threads. Deterministic: the cell's sensor seed is derived from
// the base seed and the cell index only, and results are stored by cell index, so the
// map does not depend on the thread count. Memory is one small record per cell.
//
// Cells are numbered: index i = (((((impulse * n_onset + onset) * n_direction + direction)
// * n_duration + duration) * n_lpf + lpf) * n_poles + poles) * n_strategy + strategy, the
// order of the map's rows. A shard i/N of a sweep is the cells i, i + N, i + 2N, ...
// (round robin: every shard gets cells of every impulse, so shards take about equally
// long); shards and resumed runs compute exactly the cells an unsharded run would, with
// the same seeds, so joined they give the same map (sweep_part.h).
// By default cells end early once their outcome is decided (early_stop.h); the map is the
// same as with every cell run to its end (`SweepOptions::early_stop = false`).
#include <atomic>
#include <functional>
#include <optional>
#include <vector>

#include "gaitkit/io/csv.h"
#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/plant_choice.h"

namespace gaitkit::sim {

struct SweepAxes {
  std::vector<double> impulse{20};         ///< N s
  std::vector<double> onset{0.0};          ///< s after the start of the reference single support
  std::vector<double> direction_deg{0};
  std::vector<double> duration{0.1};       ///< s
  std::vector<double> lpf_cutoff;          ///< rad/s; empty: the config's
  std::vector<control::Poles> poles;       ///< empty: the config's
  std::vector<Strategy> strategy{Strategy::Combined};
  int reference_step = 3;                  ///< onsets are relative to the SS on this step
  Profile profile = Profile::Rectangle;
  /// m above the soles where the multibody robot's pushes act (0: at its root body's COM, the
  /// pelvis); the LIPM plant applies every push at the COG. (Not an axis; part of the identity
  /// when non-zero.)
  double push_height = 0;
  /// N_max: every cell also reports capturable_steps, the smallest N <= N_max with which its
  /// push is N-step capturable under the controller's limits (capture/envelope.h; for the
  /// timing strategy with its bounds on the single supports' durations); empty: no
  /// such column. (Not an axis, but it changes the map, so it is part of the sweep's identity.)
  std::optional<int> capturability;
};

struct SweepCell {
  std::size_t index = 0;  ///< the cell's number (above)
  double impulse = 0, onset = 0, direction_deg = 0, duration = 0, lpf_cutoff = 0;
  control::Poles poles;
  Strategy strategy = Strategy::Combined;
  bool recovered = false;           ///< outcome == Recovered
  Outcome outcome = Outcome::Fell;  ///< closed_loop.h
  std::optional<double> fall_time;  ///< empty when none (an empty CSV field)
  double peak_zmp_deviation = 0;
  int modified_steps = 0;
  int replans = 0;
  std::optional<int> capturable_steps;  ///< with SweepAxes::capturability; empty: not capturable within N_max
};

/// Linearly spaced values "a:b:n" (n >= 1) or a comma list (InputError otherwise).
std::vector<double> parse_range(const std::string& text);

/// Three negative feedback poles "a,b,c" (InputError otherwise).
control::Poles parse_poles(const std::string& text);

/// Start of the single support on step `step` of the plan, which sweep onsets are relative
/// to (InputError when the walk has none).
double reference_onset(const plan::Plan& plan, int step);

/// InputError unless every onset puts its push inside the walk ("a push at 52.3 s (onset
/// 50 s) starts outside the walk [0, 9.5) s").
void check_sweep_onsets(const plan::Plan& plan, const SweepAxes& axes);

std::size_t sweep_size(const SweepAxes& axes);

/// A deterministic share of a sweep: cells index, index + count, index + 2 count, ...
struct Shard {
  std::size_t index = 0, count = 1;
  bool operator==(const Shard&) const = default;
};
/// "i/N" with 0 <= i < N (InputError otherwise).
Shard parse_shard(const std::string& text);
std::string to_string(const Shard& s);
/// The cells of the shard of a sweep of `total` cells, in increasing order.
std::vector<std::size_t> shard_cells(std::size_t total, const Shard& shard);
/// The number of cells of shard_cells(total, shard), without listing them.
std::size_t shard_size(std::size_t total, const Shard& shard);

struct SweepOptions {
  unsigned threads = 1;
  PlantChoice plant;       ///< what every cell runs on (the multibody robot: one model shared by the workers)
  bool early_stop = true;  ///< end each cell once its outcome is decided (early_stop.h)
  /// When set and non-zero (a signal number, io/interrupt.h), the workers take no new cell:
  /// run_sweep_cells returns the cells finished so far.
  const std::atomic<int>* interrupt = nullptr;
  /// Called after every finished cell with the number finished in this call (serialised).
  std::function<void(std::size_t)> progress;
};

/// Runs the cells `indices` (each once; any order) and returns those that finished, by
/// increasing index: all of them unless interrupted.
std::vector<SweepCell> run_sweep_cells(const plan::Footsteps& walk, const robot::Robot& robot, const SweepAxes& axes,
                                       const SimConfig& base, const std::vector<std::size_t>& indices,
                                       const SweepOptions& options);

/// Runs every cell (early stop on); `progress(done, total)` is called from the workers (serialised).
std::vector<SweepCell> run_sweep(const plan::Footsteps& walk, const robot::Robot& robot, const SweepAxes& axes,
                                 const SimConfig& base, unsigned threads,
                                 const std::function<void(std::size_t, std::size_t)>& progress = {});

/// Which columns a map has: the outcome of each run, and the envelope's capturable_steps
/// when the sweep was asked for it (SweepAxes::capturability).
struct SweepColumns {
  bool capturability = false;
  static SweepColumns of(const SweepAxes& a) { return {a.capturability.has_value()}; }
};
extern const char* const kSweepHeader;  ///< the outcome columns, which every map has
/// The map's header: kSweepHeader, then capturable_steps when the map has it.
std::string sweep_header(const SweepColumns& columns);
/// One map row (no newline), as write_sweep_csv writes it.
void write_sweep_row(io::CsvWriter& w, const SweepCell& c, const SweepColumns& columns);
void write_sweep_csv(const std::vector<SweepCell>& cells, io::OutputFile& out, const SweepColumns& columns);

}  // namespace gaitkit::sim
