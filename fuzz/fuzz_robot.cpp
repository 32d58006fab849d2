// libFuzzer harness: robot documents (gaitkit.robot/1).
//   io::parse_document(schema "robot") -> robot::robot_from_document
//   -> robot_to_json must read back (robot_json.h: "a document written by robot_to_json
//   reads back to identical numbers").
// The read-back property is checked for documents of physical magnitudes only (every
// number within +-1e6): the consistency checks compare derived values with a relative
// tolerance of 1e-9, which rounding breaks when, say, an ankle 1e20 m away is subtracted
// from a sole centre (center = offset + ankle, then offset = center - ankle).
#include <cmath>

#include "fuzz_common.h"
#include "gaitkit/io/json.h"
#include "gaitkit/robot/robot_json.h"

namespace {

bool numbers_within(const gaitkit::io::Json& j, double bound) {
  if (j.is_number()) return std::abs(j.get<double>()) <= bound;
  if (j.is_structured())
    for (const auto& v : j)
      if (!numbers_within(v, bound)) return false;
  return true;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gaitkit;
  const std::string_view text = fuzz::as_text(data, size);
  fuzz::expected_errors_only([&] {
    const io::Document doc = io::parse_document(text, "fuzz.json", "robot");
    const robot::Robot r = robot::robot_from_document(doc);
    const std::string written = robot::robot_to_json(r).dump();
    if (!numbers_within(doc.root, 1e6)) return;
    std::string why;
    try {
      const robot::Robot back = robot::robot_from_document(io::parse_document(written, "written.json", "robot"));
      (void)back;
    } catch (const InputError& e) {
      why = e.what();
    }
    if (!why.empty()) fuzz::property_failed("robot_to_json output does not read back", why + "\n  " + written);
  });
  return 0;
}
