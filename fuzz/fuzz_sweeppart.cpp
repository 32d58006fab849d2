// libFuzzer harness: the sweep part reader (gaitkit.sweeppart/1, lib/gaitkit/sim/sweep_part.h),
// which gait-sim merge and gait-sim sweep --resume read.
//
// Input: the text of a part (or of a resume state). A part that reads must write back to a
// text that reads to the same part (numbers in round-trip form), and a complete one must
// merge on its own when it is the only shard (N = 1).
#include <cmath>
#include <cstring>

#include "fuzz_common.h"
#include "gaitkit/sim/sweep_part.h"

namespace {

bool same_number(double a, double b) { return a == b || (std::isnan(a) && std::isnan(b)); }

bool same_cell(const gaitkit::sim::SweepCell& a, const gaitkit::sim::SweepCell& b) {
  bool poles = true;
  for (std::size_t k = 0; k < 3; ++k) poles = poles && same_number(a.poles[k].real(), b.poles[k].real());
  return a.index == b.index && same_number(a.impulse, b.impulse) && same_number(a.onset, b.onset) &&
         same_number(a.direction_deg, b.direction_deg) && same_number(a.duration, b.duration) &&
         same_number(a.lpf_cutoff, b.lpf_cutoff) && poles && a.strategy == b.strategy && a.recovered == b.recovered &&
         a.fall_time.has_value() == b.fall_time.has_value() && (!a.fall_time || same_number(*a.fall_time, *b.fall_time)) &&
         same_number(a.peak_zmp_deviation, b.peak_zmp_deviation) && a.modified_steps == b.modified_steps &&
         a.replans == b.replans && a.capturable_steps == b.capturable_steps;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gaitkit;
  const std::string_view in = fuzz::as_text(data, size);
  fuzz::expected_errors_only([&] {
    const sim::SweepPart part = sim::parse_sweep_part(in, "fuzz.csv");
    const std::string text = sim::sweep_part_text(part);
    sim::SweepPart again;
    if (!fuzz::expected_errors_only([&] { again = sim::parse_sweep_part(text, "again.csv"); }))
      fuzz::property_failed("a part written back does not read", text.substr(0, 300));
    bool same = again.fingerprint == part.fingerprint && again.cells == part.cells && again.shard == part.shard &&
                again.complete == part.complete && again.rows.size() == part.rows.size() &&
                again.columns.capturability == part.columns.capturability;
    for (std::size_t k = 0; same && k < part.rows.size(); ++k) same = same_cell(part.rows[k], again.rows[k]);
    if (!same) fuzz::property_failed("a part written back reads differently", text.substr(0, 300));
    if (part.complete && part.shard.count == 1 && sim::merge_sweep_parts({part}).size() != part.cells)
      fuzz::property_failed("a complete single shard does not merge to every cell", text.substr(0, 300));
  });
  return 0;
}
