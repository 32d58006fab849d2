// libFuzzer harness: the MuJoCo model loader (sim/mujoco_model.h), the MJCF input of the
// MuJoCo plant.
//   sim::with_terrain(text, one box) (TinyXML) -> sim::compile_mujoco_text (MuJoCo's MJCF
//   compiler, through its virtual file system) -> sim::index_mujoco_model (the contract's
//   names) -> mjData at the keyframe "init", 5 steps.
// MuJoCo is a system library (not instrumented): libFuzzer sees coverage of gaitkit's code
// only, ASan still checks the heap it uses. Seeds: fuzz/seeds/mjcf/ (a copy of
// data/robots/hrp2class.xml and a minimal model).
#include <mujoco/mujoco.h>

#include "fuzz_common.h"
#include "gaitkit/sim/mujoco_model.h"

namespace {
// MuJoCo's compiler cost grows with the model; a robot model is some tens of kB.
constexpr size_t kMaxSize = 64 * 1024;
}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gaitkit;
  if (size > kMaxSize) return 0;
  const std::string text(fuzz::as_text(data, size));
  fuzz::expected_errors_only([&] {
    const std::string mjcf = sim::with_terrain(text, "fuzz.xml", {sim::TerrainBox{"step_1", {0.3, 0, 0.05}, {0.15, 0.1, 0.05}, 0.2}});
    const sim::MjModelPtr m = sim::compile_mujoco_text(mjcf, "fuzz.xml");
    const sim::MujocoIndex index = sim::index_mujoco_model(m.get(), "fuzz.xml");
    sim::MjDataPtr d(mj_makeData(m.get()));
    if (!d) return;
    sim::reset_to_init(m.get(), d.get(), index);
    for (int i = 0; i < 5; ++i) mj_step(m.get(), d.get());
    (void)sim::floor_contacts(m.get(), d.get(), index);
    (void)sim::ft_wrench(m.get(), d.get(), index, robot::Side::Right);
  });
  return 0;
}
