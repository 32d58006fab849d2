// libFuzzer harness: push documents (gaitkit.push/1), both forms.
//   io::parse_document(schema "push")
//     -> react::estimated_push_from_document(doc, t) at a few times (gait-react --push)
//     -> sim::sim_push_from_document(doc, path, plan) (gait-sim --push), then applied_force(k, dt),
//        impulse() and sim_push_to_json.
//
// Input: the JSON document, optionally followed by a NUL byte and the text of a profile
// CSV. A document with "profile": "csv" gets its "profile_csv" replaced by a file in a
// private temporary directory holding that text (so the CSV reader is fuzzed too, and no
// input can make the harness open other files). The plan that resolves {"step": k}
// onsets is built once from a fixed small rest walk.
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "fuzz_common.h"
#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/plan.h"
#include "gaitkit/react/push_reaction.h"
#include "gaitkit/sim/push_profile.h"

namespace {

const gaitkit::plan::Plan& walk_plan() {
  static const gaitkit::plan::Plan plan = gaitkit::plan::plan_analytic(gaitkit::fuzz::small_rest_walk(
      R"({"single_support": 0.7, "double_support": 0.1, "rest_start": 1.0, "rest_end": 1.0})"));
  return plan;
}

std::filesystem::path& temp_dir() {
  static std::filesystem::path dir;
  return dir;
}

void remove_temp_dir() {
  std::error_code ec;
  if (!temp_dir().empty()) std::filesystem::remove_all(temp_dir(), ec);
}

// A private directory for the profile CSV, removed at exit.
const std::filesystem::path& private_dir() {
  if (temp_dir().empty()) {
    std::string tmpl = (std::filesystem::temp_directory_path() / "gaitkit-fuzz-push-XXXXXX").string();
    if (!mkdtemp(tmpl.data())) {
      std::perror("fuzz_push: mkdtemp");
      std::abort();
    }
    temp_dir() = tmpl;
    std::atexit(remove_temp_dir);
  }
  return temp_dir();
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)walk_plan();
  (void)private_dir();
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gaitkit;
  std::string_view csv;
  const std::string_view text = fuzz::split_at_nul(fuzz::as_text(data, size), &csv);
  io::Document doc;
  if (!fuzz::expected_errors_only([&] { doc = io::parse_document(text, "push.json", "push"); })) return 0;

  fuzz::expected_errors_only([&] {
    for (double t : {-1.0, 0.0, 0.35, 1.0, 1e3}) {
      const react::EstimatedPush p = react::estimated_push_from_document(doc, t);
      (void)p;
    }
  });

  std::string path = "push.json";
  if (doc.root.contains("profile") && doc.root["profile"] == "csv" && doc.root.contains("profile_csv")) {
    const std::filesystem::path dir = private_dir();
    {
      std::ofstream out(dir / "profile.csv", std::ios::binary | std::ios::trunc);
      out.write(csv.data(), static_cast<std::streamsize>(csv.size()));
    }
    doc.root["profile_csv"] = "profile.csv";
    path = (dir / "push.json").string();
  }
  fuzz::expected_errors_only([&] {
    const sim::SimPush p = sim::sim_push_from_document(doc, path, walk_plan());
    constexpr double dt = 0.001;  // the periods holding these times (the onset is in the walk: t >= 0)
    for (double t : {p.onset, p.onset + 0.5 * p.duration, p.onset + p.duration})
      if (t >= 0 && t < 1e9) (void)p.applied_force(std::size_t(t / dt), dt);
    (void)p.impulse();
    (void)sim::sim_push_to_json(p).dump();
  });
  return 0;
}
