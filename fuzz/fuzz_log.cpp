// libFuzzer harness: gait-fit's log reader, CSV + column map (lib/gaitkit/fit/log.h).
//
// Input: the first line is the column map, the rest is the CSV text.
//   empty first line      -> the gait-sim columns (fit::gait_sim_map)
//   first line "{..."     -> a gaitkit.logmap/1 document (fit::map_from_document); only
//                            when the library embeds schemas/logmap.schema.json, else the
//                            gait-sim columns are used
//   anything else         -> the --map option form (fit::parse_map_option)
// Then fit::parse_log, Log::require on every signal, and fit::log_to_csv.
#include <algorithm>

#include "fuzz_common.h"
#include "gaitkit/fit/log.h"
#include "gaitkit/io/json.h"
#include "gaitkit/io/schemas.h"

namespace {

bool have_logmap_schema() {
  static const bool have = [] {
    const auto& all = gaitkit::io::embedded_schemas();
    return std::any_of(all.begin(), all.end(), [](const auto& s) { return std::string_view(s.name) == "logmap"; });
  }();
  return have;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gaitkit;
  const std::string_view in = fuzz::as_text(data, size);
  const auto nl = in.find('\n');
  const std::string_view map_text = nl == std::string_view::npos ? in : in.substr(0, nl);
  const std::string csv(nl == std::string_view::npos ? std::string_view() : in.substr(nl + 1));

  fuzz::expected_errors_only([&] {
    fit::LogMap map;
    if (map_text.empty() || (map_text.front() == '{' && !have_logmap_schema()))
      map = fit::gait_sim_map();
    else if (map_text.front() == '{')
      map = fit::map_from_document(io::parse_document(map_text, "map.json", "logmap"));
    else
      map = fit::parse_map_option(std::string(map_text));

    const fit::Log log = fit::parse_log(csv, "fuzz.csv", map);
    for (int s = 0; s < fit::kSignalCount; ++s)
      fuzz::expected_errors_only([&] { (void)log.require(static_cast<fit::Sig>(s), "fuzz"); });
    (void)fit::log_to_csv(log);
  });
  return 0;
}
