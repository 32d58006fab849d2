// libFuzzer harness: the URDF front end (gait-robot describe).
//   robot::parse_urdf(text) (urdfdom + the copy into Model, finalize) -> robot::describe
//   with the default options (every joint at 0, soles detected from box collisions, F/T
//   and IMU frames detected by name) -> robot_to_json.
// urdfdom and tinyxml2 are system libraries (not instrumented): libFuzzer sees coverage of
// gaitkit's code only, ASan still checks the heap they use.
#include "fuzz_common.h"
#include "gaitkit/robot/describe.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/robot/urdf.h"

namespace {
// urdfdom's cost grows with the document; a robot description is a few tens of kB.
constexpr size_t kMaxSize = 64 * 1024;
}  // namespace

// urdfdom 3.0 (Debian bookworm) leaks the links and joints it has read when the joints form
// a loop (e.g. a joint whose parent and child are the same link): parseURDF links them into
// a cycle of shared_ptrs (Link::child_links / child_joints / parent_joint) before finding
// that there is no root, and returns null. gaitkit gets no model and throws InputError;
// the leak is upstream (cf. ros/urdfdom#154, no loop detection), so LeakSanitizer is told
// to ignore allocations made inside liburdfdom_model only.
extern "C" const char* __lsan_default_suppressions() { return "leak:liburdfdom_model.so\n"; }

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gaitkit;
  if (size > kMaxSize) return 0;
  const std::string_view text = fuzz::as_text(data, size);
  fuzz::expected_errors_only([&] {
    const robot::Model m = robot::parse_urdf(text, "fuzz.urdf");
    const robot::Robot r = robot::describe(m, robot::DescribeOptions{});
    (void)robot::robot_to_json(r).dump();
  });
  return 0;
}
