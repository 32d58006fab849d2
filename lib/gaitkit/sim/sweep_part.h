#pragma once
// Sweep parts: the cells of one shard of a sweep (or of an interrupted run: a resume
// state), marked with the fingerprint of the sweep they belong to, and the merge of the
// parts of a sweep into its map.
//
// Format gaitkit.sweeppart/1: a CSV (readable as it is; fit/log.cpp's reader and
// scripts/plot-map skip the '#' line) with one comment line on top:
//
//   # gaitkit.sweeppart/1 fingerprint=<16 hex digits> cells=<cells of the sweep> shard=<i>/<N> state=<complete|partial>
//   cell,impulse_ns,onset_s,...,replans        the map's header, the cell index first (and
//                                               capturable_steps last when the sweep has it)
//   <cell>,<the map's row of that cell>        one row per cell held, by increasing cell
//
// state=complete: the rows are exactly the cells of shard i/N (i, i + N, i + 2N, ... below
// `cells`); state=partial: some of them (a resume state). Numbers are in round-trip form,
// so the merge writes the same bytes as the unsharded run.
//
// The fingerprint is FNV-1a (64 bit) of the canonical JSON of sweep_identity(): the walk
// and the robot (as documents), the plant model, the axes, the simulation parameters
// (every SimConfig field; the per-cell seeds follow from the base seed) and the build
// (project version and the git revision at configure time). Thread count, early stop and
// the shard are not part of it: they do not change the map.
#include <string>
#include <string_view>
#include <vector>

#include "gaitkit/io/json.h"
#include "gaitkit/io/output.h"
#include "gaitkit/sim/sweep.h"

namespace gaitkit::sim {

inline constexpr const char* kSweepPartSchema = "gaitkit.sweeppart/1";

struct SweepPart {
  std::string fingerprint;  ///< 16 lower-case hex digits
  std::size_t cells = 0;    ///< cells of the whole sweep
  Shard shard;
  bool complete = false;
  SweepColumns columns;         ///< from the header line
  std::vector<SweepCell> rows;  ///< by increasing index, each in the shard
  std::string source = "<part>";
};

/// The project version and the build id compiled in ("0.1.0"; "5ced468abcde", the git
/// revision at configure time, or the version). Generated from cmake/build_info.cpp.in.
std::string build_version();
std::string build_id();

/// What the fingerprint is computed over (canonical: keys sorted, numbers in round-trip form).
io::Json sweep_identity(const plan::Footsteps& walk, const robot::Robot& robot, const SweepAxes& axes,
                        const SimConfig& base, const io::Json& plant = "lipm");
/// `plant`: plant_identity() of the plant the cells run on.
std::string sweep_fingerprint(const plan::Footsteps& walk, const robot::Robot& robot, const SweepAxes& axes,
                              const SimConfig& base, const io::Json& plant = "lipm");
/// FNV-1a 64 of the bytes, as 16 hex digits.
std::string fnv1a64_hex(std::string_view bytes);

std::string sweep_part_text(const SweepPart& part);
void write_sweep_part(const SweepPart& part, io::OutputFile& out);
/// InputError "<source>: line <n>: <what>" for anything that is not a well-formed part.
SweepPart parse_sweep_part(std::string_view text, const std::string& source);
SweepPart load_sweep_part(const std::string& path);

/// The map of the parts of one sweep, every cell by index. InputError (one line) when a
/// part belongs to another sweep, is partial, repeats a shard or the shards differ in
/// number, or shards are missing (naming them and their first cells).
std::vector<SweepCell> merge_sweep_parts(const std::vector<SweepPart>& parts);

/// The cells a resume state holds, after checking that it is the state of this sweep
/// (`fingerprint`, `cells`) and shard (InputError naming the state file otherwise).
std::vector<SweepCell> resumed_cells(const SweepPart& state, const std::string& fingerprint, std::size_t cells,
                                     const Shard& shard);

}  // namespace gaitkit::sim
