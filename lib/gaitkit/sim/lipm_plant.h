#pragma once
// The LIPM plant: the model the controller itself assumes, integrated exactly.
//
// Per axis M xdd = M w^2 (x - p) + F_ext, with w of the walk's COG height at t, over each
// control period exactly (13): unsaturated, p is the commanded ZMP polynomial; saturated
// (the command outside the support polygon: one sole in SS, the convex hull of both in DS
// and rest, contact.h), p is held at the closest point of the polygon. F_ext is held, a
// constant shift -F/(M w^2) of the effective ZMP.
// Sensors: the ground reaction M (w^2 (x - p), g) split between the feet in contact so that
// the ZMP is the convex combination of the foot origins (its share of each foot), as
// wrenches at the ankle F/T frames (sensor heights of the robot); the IMU reads the COG
// acceleration; noise, bias and delay per channel (sensors.h). The COG estimate is exact.
#include "gaitkit/lipm/segment.h"
#include "gaitkit/robot/robot.h"
#include "gaitkit/sim/plant.h"
#include "gaitkit/sim/support.h"

namespace gaitkit::sim {

class LipmPlant final : public Plant {
 public:
  LipmPlant(const robot::Robot& robot, double dt, const SensorSetup& sensors);
  void reset(const plan::Footsteps& walk, const plan::Plan& plan) override;
  void follow(const plan::Footsteps& walk, const plan::Plan& plan) override;
  const SensorReadings& measure(const Eigen::Vector3d& push) override;
  void advance(const ZmpCommand& cmd, const Eigen::Vector3d& push) override;
  const GroundTruth& truth() const override { return truth_; }
  const char* name() const override { return "lipm"; }
  std::unique_ptr<Plant> clone() const override { return std::make_unique<LipmPlant>(*this); }
  bool is_exact_lipm() const override { return true; }

 private:
  void update_support(std::size_t segment);

  const robot::Robot& robot_;
  double dt_, mass_;
  SensorSetup setup_;
  SensorNoise noise_;
  const plan::Footsteps* walk_ = nullptr;  ///< the walk being realised (see Plant::follow)
  const plan::Plan* plan_ = nullptr;
  std::size_t k_ = 0;  ///< tick: t = k dt
  // the support at the last measure(), held over the period
  std::size_t support_segment_ = std::size_t(-1);
  bool support_stale_ = true;
  std::array<const plan::Step*, 2> on_{};  ///< step in contact per side (right, left), nullptr in the air
  std::array<Eigen::Vector3d, 2> sensor_{};  ///< their F/T sensor positions
  double segment_end_ = -1;                  ///< start of the next segment: no search before it
  Polygon polygon_;
  double omega_ = 0;
  lipm::ExactStep step_;
  GroundTruth truth_;
  SensorReadings readings_;
};

}  // namespace gaitkit::sim
