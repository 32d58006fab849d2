#include "gaitkit/sim/plant_choice.h"

#include "gaitkit/io/error.h"
#include "gaitkit/sim/lipm_plant.h"
#include "gaitkit/sim/mujoco_plant.h"
#include "gaitkit/sim/sweep_part.h"

namespace gaitkit::sim {

void check_plant_choice(const PlantChoice& c) {
  if (c.name != "lipm" && c.name != "mujoco")
    throw InputError("--plant: \"" + c.name + "\" is not a plant (lipm or mujoco)");
  if ((c.name == "mujoco") != !c.model.empty())
    throw InputError(c.name == "mujoco" ? "--plant mujoco: give the robot's model with --model"
                                        : "--model: only with --plant mujoco");
  if (c.name != "mujoco" && !c.stabilizer) throw InputError("--stabilizer: only with --plant mujoco");
}

std::unique_ptr<Plant> make_plant(const PlantChoice& c, const robot::Robot& robot, const plan::Footsteps& walk,
                                  double dt, const SensorSetup& sensors, double push_height) {
  check_plant_choice(c);
  if (c.name == "lipm") return std::make_unique<LipmPlant>(robot, dt, sensors);
  MujocoPlantOptions mo;
  mo.push_height = push_height;
  if (!c.stabilizer) {
    mo.stabilizer = StabilizerGains{};
    mo.momentum_compensation = 0;
  }
  return std::make_unique<MujocoPlant>(robot, c.model, walk, dt, sensors, mo);
}

io::Json plant_identity(const PlantChoice& c) {
  check_plant_choice(c);
  if (c.name == "lipm") return "lipm";
  return {{"name", c.name}, {"model", c.model}, {"model_fnv1a64", fnv1a64_hex(io::read_text(c.model))},
          {"stabilizer", c.stabilizer}};
}

}  // namespace gaitkit::sim
