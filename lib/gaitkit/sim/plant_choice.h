#pragma once
// Which plant a run or a sweep uses (`--plant lipm|mujoco --model FILE`): one place that
// checks the pair, builds the plant and says what identifies it (a sweep's fingerprint, the
// log's sidecar).
#include <memory>
#include <string>

#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/sim/plant.h"
#include "gaitkit/sim/sensors.h"

namespace gaitkit::sim {

struct PlantChoice {
  std::string name = "lipm";  ///< "lipm" or "mujoco"
  std::string model;          ///< the MuJoCo model (MJCF) with "mujoco", empty otherwise
  /// The multibody plant's ground-reaction stabiliser and angular-momentum compensation
  /// (mujoco_plant.h); off: the plant as it was without them, for comparison.
  bool stabilizer = true;
};

/// InputError for a model without --plant mujoco or --plant mujoco without a model, naming
/// the flags, for --stabilizer off on the LIPM plant, or for an unknown plant name.
void check_plant_choice(const PlantChoice& c);

/// The plant for `walk` (the MuJoCo plant adds terrain under its elevated steps); the push
/// acts at `push_height` above the soles on the multibody robot (0: at the root body's COM).
std::unique_ptr<Plant> make_plant(const PlantChoice& c, const robot::Robot& robot, const plan::Footsteps& walk,
                                  double dt, const SensorSetup& sensors, double push_height = 0);

/// "lipm", or {"name": "mujoco", "model": FILE, "model_fnv1a64": hash of the file's bytes,
/// "stabilizer": bool}.
io::Json plant_identity(const PlantChoice& c);

}  // namespace gaitkit::sim
