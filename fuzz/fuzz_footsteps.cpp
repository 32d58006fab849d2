// libFuzzer harness: footstep documents (gaitkit.footsteps/1).
//   io::parse_document(schema "footsteps") -> plan::footsteps_document
//   -> footsteps_to_json must read back -> plan::layout -> plan::plan_analytic -> Plan::at.
#include <algorithm>
#include <cmath>

#include "fuzz_common.h"
#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/layout.h"
#include "gaitkit/plan/plan.h"

namespace {
// Bounded work per input: a plan of N steps is O(N) segments and a sparse solve of that size.
constexpr std::size_t kMaxSteps = 200;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gaitkit;
  const std::string_view text = fuzz::as_text(data, size);
  fuzz::expected_errors_only([&] {
    const io::Document doc = io::parse_document(text, "fuzz.json", "footsteps");
    const plan::FootstepsDocument source = plan::footsteps_document(doc);
    const plan::Footsteps& f = source.walk;

    // What the library writes, it reads back (gait-react / gait-plan write walks over the
    // blocks of their source, gait-sim without).
    for (const io::Json& extra : {source.extra, io::Json::object()}) {
      const std::string written = plan::footsteps_to_json(f, extra).dump();
      std::string why;
      try {
        (void)plan::footsteps_from_document(io::parse_document(written, "written.json", "footsteps"));
      } catch (const InputError& e) {
        why = e.what();
      }
      if (!why.empty()) fuzz::property_failed("footsteps_to_json output does not read back", why + "\n  " + written);
    }

    if (f.steps.size() > kMaxSteps) return;
    const std::vector<plan::SegmentSpec> specs = plan::layout(f);
    const plan::Plan p = plan::plan_analytic(f);
    if (p.segments().empty()) fuzz::property_failed("plan_analytic returned no segments", std::string(text));
    const double t0 = p.t_begin(), t1 = p.t_end();
    for (double t : {t0, 0.5 * (t0 + t1), t1, t0 - 1.0, t1 + 1.0}) (void)p.at(t);
    (void)p.terminal();
  });
  return 0;
}
