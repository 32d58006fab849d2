#pragma once
// Recovery maps: a grid of pushes (impulse x onset within the step cycle x direction x
// push duration x LPF cut-off x poles x strategy), each cell one closed-loop simulation,
// run in parallel on std::threads. Deterministic: the cell's sensor seed is derived from
// the base seed and the cell index only, and results are stored by cell index, so the
// map does not depend on the thread count. Memory is one small record per cell.
#include <functional>
#include <vector>

#include "gaitkit/sim/closed_loop.h"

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
};

struct SweepCell {
  double impulse = 0, onset = 0, direction_deg = 0, duration = 0, lpf_cutoff = 0;
  control::Poles poles;
  Strategy strategy = Strategy::Combined;
  bool recovered = false;
  double fall_time = -1;  ///< -1 when none
  double peak_zmp_deviation = 0;
  int modified_steps = 0;
  int replans = 0;
};

/// Linearly spaced values "a:b:n" (n >= 1) or a comma list (InputError otherwise).
std::vector<double> parse_range(const std::string& text);

/// Start of the single support on step `step` of the plan, which sweep onsets are relative
/// to (InputError when the walk has none).
double reference_onset(const plan::Plan& plan, int step);

std::size_t sweep_size(const SweepAxes& axes);

/// Runs every cell; `progress(done, total)` is called from the workers (serialised).
std::vector<SweepCell> run_sweep(const plan::Footsteps& walk, const robot::Robot& robot, const SweepAxes& axes,
                                 const SimConfig& base, unsigned threads,
                                 const std::function<void(std::size_t, std::size_t)>& progress = {});

extern const char* const kSweepHeader;
void write_sweep_csv(const std::vector<SweepCell>& cells, io::OutputFile& out);

}  // namespace gaitkit::sim
