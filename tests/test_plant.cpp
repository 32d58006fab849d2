// The plant interface (sim/plant.h) and the LIPM plant (sim/lipm_plant.h): exact
// integration against RK4, what its sensors read, the saturation to the support polygon,
// and a controller that sees only the readings (a test plant that lies about the COG); the
// ground-reaction stabiliser of the multibody plant (sim/stabilizer.h) on linear foot models.
#include <gtest/gtest.h>

#include <cmath>

#include "gaitkit/control/estimator.h"
#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/contact.h"
#include "gaitkit/sim/lipm_plant.h"
#include "gaitkit/sim/stabilizer.h"
#include "support/ode.h"
#include "support/sim_runs.h"

using namespace gaitkit;

namespace {

struct Fixture {
  robot::Robot robot = test::default_robot();
  plan::Footsteps walk = test::walk(6);
  plan::Plan plan = plan::plan_analytic(walk);
};

// The ZMP command over one period as a ramp p0 + p1 tau.
sim::ZmpCommand ramp(double px, double py, double sx, double sy) {
  sim::ZmpCommand c;
  c.p = {px, py};
  c.over_period[0].c[0] = px, c.over_period[0].c[1] = sx;
  c.over_period[1].c[0] = py, c.over_period[1].c[1] = sy;
  return c;
}

}  // namespace

// Unsaturated, one period of the plant is the LIPM with the commanded ZMP ramp and the
// push as an effective ZMP shift: RK4 with 2000 steps agrees to 1e-12 m.
TEST(LipmPlant, AdvanceIsTheLipmUnderTheCommandAndThePush) {
  Fixture f;
  const double dt = 0.005;
  sim::LipmPlant plant(f.robot, dt, {});
  plant.reset(f.walk, f.plan);
  const Eigen::Vector3d push(40, -25, 0);
  (void)plant.measure(push);
  const auto x0 = plant.truth().x, v0 = plant.truth().v;
  const double w = f.plan.segments()[0].spec.omega, M = f.robot.mass;
  const sim::ZmpCommand cmd = ramp(x0[0] + 0.01, x0[1] - 0.005, 0.3, -0.2);  // inside the rest support
  plant.advance(cmd, push);
  for (int a = 0; a < 2; ++a) {
    const auto& zp = cmd.over_period[a];
    const auto p = [&](double tau) { return zp.c[0] + zp.c[1] * tau - push(a) / (M * w * w); };
    const test::OdeState e = test::integrate_lipm(w, p, {x0[a], v0[a]}, dt, 2000);
    EXPECT_NEAR(plant.truth().x[a], e.x, 1e-12) << "axis " << a;
    EXPECT_NEAR(plant.truth().v[a], e.v, 1e-10) << "axis " << a;
    EXPECT_EQ(plant.truth().zmp[a], cmd.p[a]) << "unsaturated: the command is realised";
  }
}

// A command outside the support polygon is held at its closest point for the period.
TEST(LipmPlant, CommandOutsideTheSupportIsSaturatedAndHeld) {
  Fixture f;
  const double dt = 0.005;
  sim::LipmPlant plant(f.robot, dt, {});
  plant.reset(f.walk, f.plan);
  (void)plant.measure(Eigen::Vector3d::Zero());
  const auto x0 = plant.truth().x, v0 = plant.truth().v;
  plant.advance(ramp(x0[0] + 1.0, x0[1], 0, 0), Eigen::Vector3d::Zero());
  const sim::Polygon support = sim::support_polygon(f.robot, f.walk, {0, 1});
  const Eigen::Vector2d held(plant.truth().zmp[0], plant.truth().zmp[1]);
  EXPECT_NEAR(support.signed_distance(held), 0.0, 1e-12) << "on the boundary";
  EXPECT_LT(held.x(), x0[0] + 1.0);
  const double w = f.plan.segments()[0].spec.omega;
  const test::OdeState e = test::integrate_lipm(w, [&](double) { return held.x(); }, {x0[0], v0[0]}, dt, 2000);
  EXPECT_NEAR(plant.truth().x[0], e.x, 1e-12);
}

// Perfect sensors: the wrenches carry the ground reaction M (w^2 (x - p), g) split over the
// feet in contact, so the estimator (24) returns the push exactly and the measured ZMP is
// the ZMP realised over the last period; a lifted foot reads nothing.
TEST(LipmPlant, ReadingsRebuildThePushAndTheRealisedZmp) {
  Fixture f;
  const double dt = 0.001;
  sim::LipmPlant plant(f.robot, dt, {});
  plant.reset(f.walk, f.plan);
  const Eigen::Vector3d push(35, 20, 0);
  const double t_ss = test::ss_start(f.walk, 2);
  std::size_t ss_ticks = 0;
  for (std::size_t k = 0; double(k) * dt < t_ss + 0.3; ++k) {
    const double t = double(k) * dt;
    const sim::SensorReadings& r = plant.measure(push);
    const Eigen::Vector3d fext = control::external_force(f.robot.mass, r.imu, f.walk.gravity, r.right.force, r.left.force);
    ASSERT_NEAR((fext - push).norm(), 0.0, 1e-9) << "t = " << t;
    const std::size_t seg = f.plan.segment_at(t);
    const auto feet = sim::feet_in_contact(f.plan.segments()[seg], seg, f.walk.steps.size());
    const auto on = sim::feet_by_side(f.walk, feet);
    Eigen::Vector2d zmp;
    ASSERT_TRUE(sim::measured_zmp(r.right, on[0] ? sim::sensor_position(f.robot, *on[0]) : Eigen::Vector3d::Zero(),
                                  r.left, on[1] ? sim::sensor_position(f.robot, *on[1]) : Eigen::Vector3d::Zero(),
                                  0.0, zmp, {on[0] != nullptr, on[1] != nullptr}));
    EXPECT_NEAR(zmp.x(), plant.truth().zmp[0], 1e-9);
    EXPECT_NEAR(zmp.y(), plant.truth().zmp[1], 1e-9);
    if (feet.size() == 1) {
      ++ss_ticks;
      const sim::Wrench& lifted = on[0] ? r.left : r.right;
      EXPECT_EQ(lifted.force.norm() + lifted.torque.norm(), 0.0);
    }
    const plan::PlanState ideal = f.plan.at(t);
    plant.advance(ramp(ideal.axis[0].p, ideal.axis[1].p, 0, 0), push);
  }
  EXPECT_GT(ss_ticks, 100u);
}

namespace {

// A plant whose COG estimate is off by a constant: the controller must act on the estimate
// (what a robot knows), the judge on the truth.
class BiasedEstimatePlant final : public sim::Plant {
 public:
  BiasedEstimatePlant(sim::LipmPlant& inner, double bias_x) : inner_(inner), bias_(bias_x) {}
  void reset(const plan::Footsteps& w, const plan::Plan& p) override { inner_.reset(w, p); }
  void follow(const plan::Footsteps& w, const plan::Plan& p) override { inner_.follow(w, p); }
  const sim::SensorReadings& measure(const Eigen::Vector3d& push) override {
    readings_ = inner_.measure(push);
    readings_.com[0] += bias_;
    return readings_;
  }
  void advance(const sim::ZmpCommand& c, const Eigen::Vector3d& push) override { inner_.advance(c, push); }
  const sim::GroundTruth& truth() const override { return inner_.truth(); }
  const char* name() const override { return "biased"; }
  std::unique_ptr<sim::Plant> clone() const override { return std::make_unique<BiasedEstimatePlant>(*this); }

 private:
  sim::LipmPlant& inner_;
  double bias_;
  sim::SensorReadings readings_;
};

}  // namespace

TEST(ClosedLoopPlant, ControllerSeesOnlyTheReadings) {
  Fixture f;
  sim::SimConfig cfg;
  cfg.strategy = sim::Strategy::Feedback;
  sim::ClosedLoop loop(f.walk, f.robot, cfg);
  sim::LipmPlant inner(f.robot, cfg.dt, cfg.sensors);
  BiasedEstimatePlant biased(inner, 0.004);
  std::vector<sim::Tick> ticks;
  loop.run(biased, std::nullopt, [&](const sim::Tick& t) { ticks.push_back(t); });
  ASSERT_FALSE(ticks.empty());
  // the controller's disturbance is the estimate's, the log's COG the truth
  for (const auto& t : ticks) ASSERT_NEAR(t.x_dis[0], t.x[0] - t.ideal_x[0] + 0.004, 1e-12) << "t = " << t.t;
  EXPECT_NEAR(ticks[0].x[0] - ticks[0].ideal_x[0], 0.0, 1e-12) << "the truth starts on the plan";
  // and it acts on it: the truth leaves the plan where the unbiased run stays on it
  sim::LipmPlant plain(f.robot, cfg.dt, cfg.sensors);
  std::vector<sim::Tick> ref;
  loop.run(plain, std::nullopt, [&](const sim::Tick& t) { ref.push_back(t); });
  ASSERT_EQ(ref.size(), ticks.size());
  double moved = 0, off_plan = 0;
  for (std::size_t k = 0; k < ref.size(); ++k) {
    moved = std::max(moved, std::abs(ticks[k].x[0] - ref[k].x[0]));
    off_plan = std::max(off_plan, std::abs(ref[k].x[0] - ref[k].ideal_x[0]));
  }
  EXPECT_LT(off_plan, 1e-9) << "no bias: on the plan";
  EXPECT_GT(moved, 2e-3) << "biased: the controller moved the robot";
}

// A loop is reusable: a second run on the same plant gives the same ticks (the state of a
// run is reset, the set-up kept).
TEST(ClosedLoopPlant, RunsAreIndependent) {
  Fixture f;
  sim::SimConfig cfg;
  cfg.sensors.force = {2.0, 0, 0};
  const auto push = sim::SimPush::with_impulse(25, test::ss_start(f.walk, 2) + 0.1, 0.1, 0.3, sim::Profile::Rectangle);
  sim::ClosedLoop loop(f.walk, f.robot, cfg);
  sim::LipmPlant plant(f.robot, cfg.dt, cfg.sensors);
  std::vector<double> a, b;
  const auto r1 = loop.run(plant, push, [&](const sim::Tick& t) { a.push_back(t.x[0] + t.p_cmd[1] + t.right.force.z()); });
  const auto r2 = loop.run(plant, push, [&](const sim::Tick& t) { b.push_back(t.x[0] + t.p_cmd[1] + t.right.force.z()); });
  EXPECT_EQ(a, b);
  EXPECT_EQ(r1.replans, r2.replans);
  const auto r3 = sim::simulate(f.walk, f.robot, push, cfg);
  EXPECT_EQ(r1.peak_zmp_deviation, r3.peak_zmp_deviation);
}

// The measured ZMP (the standard formula on the two ankle wrenches) recovers the ZMP the
// plant applied over the last tick exactly when the sensors are perfect, in single and
// double support and during a push (the wrench is the state at t, the ZMP of [t - dt, t)).
TEST(Sensors, MeasuredZmpIsTheAppliedZmpWithPerfectSensors) {
  const auto f = test::walk(6);
  sim::SimConfig cfg;
  const auto push = sim::SimPush::with_impulse(20, test::ss_start(f, 2) + 0.1, 0.1, 0.5, sim::Profile::Rectangle);
  const auto log = test::run(f, push, cfg);
  ASSERT_GT(log.size(), 1000u);
  double worst = 0;
  for (std::size_t k = 1; k < log.size(); ++k)
    for (int a = 0; a < 2; ++a) worst = std::max(worst, std::abs(log[k].p_meas[a] - log[k - 1].p[a]));
  EXPECT_LE(worst, 1e-9);
}

// A lifted foot's sensor reads only noise: it must not enter the measured ZMP even when
// its f_z is positive.
TEST(Sensors, LiftedFootDoesNotCountInTheMeasuredZmp) {
  sim::Wrench right, lifted;
  right.force = {12, -3, 560};
  right.torque = {4.2, -7.5, 0.3};
  lifted.force = {0.4, -0.2, 2.5};  // noise on an unloaded sensor
  lifted.torque = {0.9, 0.6, 0};
  const Eigen::Vector3d sr(0.2, -0.09, 0.105), sl(0.4, 0.09, 0.105);
  Eigen::Vector2d alone, both, stance;
  ASSERT_TRUE(sim::foot_zmp(right, sr, 0.0, stance));
  ASSERT_TRUE(sim::measured_zmp(right, sr, lifted, sl, 0.0, alone, {true, false}));
  ASSERT_TRUE(sim::measured_zmp(right, sr, lifted, sl, 0.0, both));
  EXPECT_EQ(alone, stance);
  EXPECT_GT((both - stance).norm(), 1e-4) << "the lifted foot's noise would have moved it";
  Eigen::Vector2d none;
  EXPECT_FALSE(sim::measured_zmp(right, sr, lifted, sl, 0.0, none, {false, false}));
}


// --- the ground-reaction stabiliser (sim/stabilizer.h)

namespace {
const sim::Polygon kRightSole = sim::Polygon::rectangle({0.0, -0.1}, 0.0, -0.1, 0.13, -0.06, 0.07);
const sim::Polygon kLeftSole = sim::Polygon::rectangle({0.2, 0.1}, 0.0, -0.1, 0.13, -0.07, 0.06);
constexpr double kSoleZ = 0.0;
const Eigen::Vector3d kSensorR(0.0, -0.1, 0.1), kSensorL(0.2, 0.1, 0.1);

// A foot pressed with f_z at `cop`, as its F/T sensor reads it.
sim::Wrench pressed(double fz, const Eigen::Vector2d& cop, const Eigen::Vector3d& sensor) {
  return sim::wrench_at_sensor(Eigen::Vector3d(0, 0, fz), Eigen::Vector3d(cop.x(), cop.y(), kSoleZ), sensor);
}
}  // namespace

TEST(Stabilizer, DistributionSplitsTheZmpBetweenTheSoles) {
  // single support: the stance foot takes the whole ZMP, at its closest point
  sim::ZmpDistribution z = sim::distribute_zmp({0.05, -0.08}, {&kRightSole, nullptr});
  EXPECT_EQ(z.alpha, 1.0);
  EXPECT_LT((z.cop[0] - Eigen::Vector2d(0.05, -0.08)).norm(), 1e-15);
  z = sim::distribute_zmp({0.5, 0.1}, {nullptr, &kLeftSole});
  EXPECT_EQ(z.alpha, 0.0);
  EXPECT_NEAR(z.cop[1].x(), 0.33, 1e-15) << "saturated to the toe";
  // inside one sole: that foot carries everything
  z = sim::distribute_zmp({0.0, -0.1}, {&kRightSole, &kLeftSole});
  EXPECT_EQ(z.alpha, 1.0);
  // between the soles on the line joining the closest points: alpha p_R + (1 - alpha) p_L = p_d
  const Eigen::Vector2d p_d(0.1, 0.0);
  z = sim::distribute_zmp(p_d, {&kRightSole, &kLeftSole});
  EXPECT_GT(z.alpha, 0.0);
  EXPECT_LT(z.alpha, 1.0);
  EXPECT_LT((z.alpha * z.cop[0] + (1 - z.alpha) * z.cop[1] - p_d).norm(), 1e-12);
  EXPECT_NEAR(z.alpha, (p_d - z.cop[1]).norm() / (z.cop[0] - z.cop[1]).norm(), 1e-12);
}

// A stance foot whose ankle servo (stiffness k) turns a tilt of its target into a moment:
// the centre of pressure moves by k theta / f_z (toe-down pitch forward, roll about +x to
// the right). The foot damping control then brings the centre of pressure to the desired
// point at the rate K_a k + 1 / T_a, up to the share the leak keeps: the first-order response
// of Kajita's damping control, in the sign convention of the servo.
TEST(Stabilizer, FootDampingBringsTheCentreOfPressureToTheDesiredPoint) {
  sim::StabilizerGains g;
  g.ankle_admittance = 1e-3;
  g.ankle_leak = 2.0;
  const double dt = 1e-3, k = 30000.0, fz = 550.0;
  sim::GroundReactionStabilizer st(g, dt);
  const Eigen::Vector2d c0(0.0, -0.1), target(0.04, -0.12);
  Eigen::Vector2d cop = c0;
  const double rate = g.ankle_admittance * k + 1 / g.ankle_leak;
  const Eigen::Vector2d final_cop = c0 + (target - c0) * (g.ankle_admittance * k / rate);
  for (int n = 1; n <= 200; ++n) {
    st.update(target, {&kRightSole, nullptr}, {kSensorR, kSensorL},
              {pressed(fz, cop, kSensorR), sim::Wrench{}}, kSoleZ);
    cop = c0 + k / fz * Eigen::Vector2d(st.tilt(0).y(), -st.tilt(0).x());
    const Eigen::Vector2d expected = final_cop + (c0 - final_cop) * std::exp(-rate * n * dt);
    ASSERT_LT((cop - expected).norm(), 0.01 * (target - c0).norm()) << "tick " << n << ": " << cop.transpose() << " vs " << expected.transpose();
  }
  EXPECT_LT((cop - target).norm(), 0.03 * (target - c0).norm());
  EXPECT_GT(st.tilt(0).y(), 0) << "toe down for a centre of pressure ahead";
  EXPECT_GT(st.tilt(0).x(), 0) << "rolled about +x for one to the right";
  // lifted, the foot's tilt decays with T_a / 10 (it lands flat)
  const double lifted = st.tilt(0).norm();
  for (int n = 0; n < 2000; ++n)
    st.update(target, {nullptr, &kLeftSole}, {kSensorR, kSensorL}, {sim::Wrench{}, pressed(fz, {0.2, 0.1}, kSensorL)},
              kSoleZ);
  EXPECT_LT(st.tilt(0).norm(), 1e-3 * lifted);
}

// Two feet whose normal forces part by k_v delta when the right one is lowered by delta / 2
// and the left raised as much: the force difference control brings the right foot's share to
// the distribution's alpha, up to the share the leak keeps.
TEST(Stabilizer, ForceDifferenceControlGivesEachFootItsShare) {
  sim::StabilizerGains g;
  g.force_admittance = 3e-5;
  g.force_leak = 2.0;
  const double dt = 1e-3, kv = 2e5, F = 550.0;
  sim::GroundReactionStabilizer st(g, dt);
  const Eigen::Vector2d p_d(0.1, -0.02);
  const double alpha = sim::distribute_zmp(p_d, {&kRightSole, &kLeftSole}).alpha;
  ASSERT_GT(alpha, 0.55);
  double fr = F / 2;
  for (int n = 0; n < 3000; ++n) {
    st.update(p_d, {&kRightSole, &kLeftSole}, {kSensorR, kSensorL},
              {pressed(fr, {0.0, -0.1}, kSensorR), pressed(F - fr, {0.2, 0.1}, kSensorL)}, kSoleZ);
    const double delta = st.height_offset(1) - st.height_offset(0);
    fr = F / 2 + 0.5 * kv * delta;
  }
  const double loop = 2 * g.force_admittance * 0.5 * kv;  // d(f_R - f_L)/dt per unit error
  const double expected = 0.5 + (alpha - 0.5) * loop / (loop + 1 / g.force_leak);
  EXPECT_NEAR(fr / F, expected, 1e-3);
  EXPECT_LT(st.height_offset(0), 0) << "the foot that must carry more is lowered";
  // single support: the offset decays with T_f
  const double before = st.height_offset(1);
  for (int n = 0; n < 2000; ++n)
    st.update(p_d, {&kRightSole, nullptr}, {kSensorR, kSensorL}, {pressed(F, {0.0, -0.1}, kSensorR), sim::Wrench{}},
              kSoleZ);
  EXPECT_NEAR(st.height_offset(1), before * std::exp(-2000 * dt / g.force_leak), 0.01 * before);
}
