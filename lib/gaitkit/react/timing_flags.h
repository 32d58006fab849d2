#pragma once
// The timing strategy's command-line flags, one definition for gait-sim and gait-react
// (header-only over io/cli11.h: only the tools include it).
#include "gaitkit/io/cli11.h"
#include "gaitkit/io/error.h"
#include "gaitkit/react/step_timing.h"

namespace gaitkit::react {

/// --min-swing-time, --max-step-time, --timing-weight into `limits` (its values are the defaults shown).
inline void add_timing_flags(CLI::App* app, TimingLimits& limits, const std::string& prefix = "timing strategy: ") {
  using io::cli::non_negative, io::cli::positive;
  app->add_option("--min-swing-time", limits.min_single_support,
                  prefix + "the shortest single support of a step (the swing's minimum time), s")
      ->check(positive());
  app->add_option("--max-step-time", limits.max_single_support, prefix + "the longest single support of a step, s")
      ->check(positive());
  app->add_option("--timing-weight", limits.weight,
                  prefix + "cost of a timing change against the step change, m^2/s^2 (0: always the soonest landing)")
      ->check(non_negative());
}

/// InputError naming the flag when the bounds are inverted.
inline void check_timing_flags(const TimingLimits& limits) {
  if (!(limits.min_single_support <= limits.max_single_support))
    throw InputError("--min-swing-time: longer than --max-step-time");
}

}  // namespace gaitkit::react
