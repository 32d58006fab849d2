// libFuzzer harness: plan documents (gaitkit.plan/1).
//   io::parse_document(schema "plan") -> plan::plan_from_document -> Plan::at at a few
//   times (ends, middle, outside, segment bounds) -> plan_to_json.
#include <algorithm>

#include "fuzz_common.h"
#include "gaitkit/io/json.h"
#include "gaitkit/plan/plan_io.h"

namespace {
constexpr std::size_t kMaxBoundsEvaluated = 64;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gaitkit;
  const std::string_view text = fuzz::as_text(data, size);
  fuzz::expected_errors_only([&] {
    const io::Document doc = io::parse_document(text, "fuzz.json", "plan");
    const plan::Plan p = plan::plan_from_document(doc);
    if (p.segments().empty()) fuzz::property_failed("plan_from_document returned no segments", std::string(text));
    const double t0 = p.t_begin(), t1 = p.t_end();
    for (double t : {t0, 0.5 * (t0 + t1), t1, t0 - 1.0, t1 + 1.0}) (void)p.at(t);
    const std::size_t n = std::min(p.segments().size(), kMaxBoundsEvaluated);
    for (std::size_t i = 0; i < n; ++i) (void)p.at(p.segments()[i].t_start);
    (void)p.terminal();
    (void)plan::plan_to_json(p, nullptr).dump();
  });
  return 0;
}
