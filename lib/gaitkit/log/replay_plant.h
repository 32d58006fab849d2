#pragma once
// A recorded log as the plant of the closed loop (sim/plant.h): measure() returns what the
// robot's sensors read at that row (the ankle wrenches, the IMU, its COG estimate), advance()
// moves to the next row, whatever the command. The controller (sim::ClosedLoop) then runs
// over the recorded experiment exactly as it ran on the robot: the same code, so with the
// recorded parameters it computes the recorded values again.
//
// The COG estimate is the controller's own: x_dis + the ideal COG and xdot_dis + the ideal
// velocity when the log has them (gait-sim's log: its com columns are the ground truth),
// else the com and com_v signals (a user's CSV: the robot's estimate). The truth (for the
// log and the judge) is the com signals when present, else the estimate.
//
// follow(): every walk the controller hands over after a reactive step is kept, with the
// row it was decided at: the decisions of the replay.
#include <vector>

#include "gaitkit/fit/log.h"
#include "gaitkit/sim/plant.h"

namespace gaitkit::log {

struct ReplanRecord {
  std::size_t row = 0;
  plan::Footsteps walk;  ///< the walk after the re-plan
};

class ReplayPlant : public sim::Plant {
 public:
  /// InputError naming the missing or non-finite column (`who` needs it).
  ReplayPlant(const fit::Log& log, const std::string& who);
  void reset(const plan::Footsteps& walk, const plan::Plan& plan) override;
  void follow(const plan::Footsteps& walk, const plan::Plan& plan) override;
  const sim::SensorReadings& measure(const Eigen::Vector3d& push) override;
  void advance(const sim::ZmpCommand& cmd, const Eigen::Vector3d& push) override;
  const sim::GroundTruth& truth() const override { return truth_; }
  const char* name() const override { return "replay"; }
  /// A copy at the same row of the same log (the log is shared, not copied).
  std::unique_ptr<sim::Plant> clone() const override { return std::make_unique<ReplayPlant>(*this); }

  const std::vector<ReplanRecord>& replans() const { return replans_; }
  std::size_t row() const { return row_; }

 private:
  void load(std::size_t row);
  const fit::Log& log_;
  std::array<std::array<const std::vector<double>*, 6>, 2> wrench_{};  ///< right, left: f xyz, t xyz
  std::array<const std::vector<double>*, 3> imu_{};
  std::array<std::vector<double>, 2> x_, v_, truth_x_, truth_v_;  ///< per axis, per row
  const std::vector<double>* zmp_[2] = {nullptr, nullptr};
  std::size_t row_ = 0;
  sim::SensorReadings readings_;
  sim::GroundTruth truth_;
  std::vector<ReplanRecord> replans_;
};

}  // namespace gaitkit::log
