#include "gaitkit/sim/mujoco_plant.h"

#include <mujoco/mujoco.h>

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <optional>
#include <vector>

#include "gaitkit/io/error.h"
#include "gaitkit/sim/contact.h"
#include "gaitkit/sim/support.h"

namespace gaitkit::sim {

namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::array<const char*, 2> kFootSite{"rf_foot_origin", "lf_foot_origin"};  // by robot::index(Side)

Eigen::Vector3d vec3(const mjtNum* p) { return {p[0], p[1], p[2]}; }
Eigen::Matrix3d mat3(const mjtNum* p) {
  Eigen::Matrix3d r;
  r << p[0], p[1], p[2], p[3], p[4], p[5], p[6], p[7], p[8];
  return r;
}
// Orientation error (world axes) taking R to Rd: 1/2 sum_i r_i x rd_i (small-angle exact).
Eigen::Vector3d rotation_error(const Eigen::Matrix3d& R, const Eigen::Matrix3d& Rd) {
  Eigen::Vector3d e = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i) e += R.col(i).cross(Rd.col(i));
  return 0.5 * e;
}
Eigen::Matrix3d yaw_matrix(double yaw) { return Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()).toRotationMatrix(); }

// Smooth 0 -> 1 with zero velocity at both ends (cycloid profile).
double blend(double u) { return u - std::sin(2 * kPi * u) / (2 * kPi); }

// An mjData that copies with its state (mj_copyData), for the plant's copies.
class OwnedData {
 public:
  OwnedData(const mjModel* m, MjDataPtr d) : m_(m), d_(std::move(d)) {}
  OwnedData(const OwnedData& o) : m_(o.m_), d_(mj_makeData(o.m_)) {
    if (!d_) throw std::runtime_error("MuJoCo: cannot allocate mjData");
    mj_copyData(d_.get(), m_, o.d_.get());
  }
  OwnedData& operator=(const OwnedData&) = delete;
  mjData* get() const { return d_.get(); }
  mjData* operator->() const { return d_.get(); }

 private:
  const mjModel* m_;
  MjDataPtr d_;
};

}  // namespace

struct MujocoPlant::Impl {
  const robot::Robot& robot;
  std::shared_ptr<const MujocoModel> model_holder;  ///< shared by the copies
  const MujocoModel& mm;
  OwnedData d, ik, est;
  double dt;
  SensorSetup setup;
  SensorNoise noise;
  MujocoPlantOptions opt;
  const plan::Footsteps* walk = nullptr;
  const plan::Plan* plan = nullptr;
  std::size_t k = 0;
  std::array<int, 2> foot_site{-1, -1};
  std::vector<int> dofs;            ///< IK variables: the free joint and the leg joints' dofs
  struct Servo {
    int actuator = -1, qpos = -1, qvel = -1;
    bool leg = false;   ///< driven by the IK (else held at `hold`)
    double hold = 0;    ///< the posture's target (the model's initial control)
    double q_prev = 0;  ///< the previous target, for its velocity
  };
  std::vector<Servo> servo;         ///< every actuator
  // the reference COG (the LIPM under the commanded ZMP)
  std::array<double, 2> xr{}, vr{};
  double zf = 0, vz = 0;  ///< the realised COG height and its rate (com_height_step)
  lipm::ExactStep step;
  GroundReactionStabilizer stab;
  // the planned motion's angular momentum about the COG (the IK solutions, update_momentum_zmp)
  std::vector<mjtNum> ik_q_prev;
  Eigen::Vector2d momentum_zmp = Eigen::Vector2d::Zero();  ///< the shift of the last solution
  std::optional<Eigen::Vector3d> L_prev;  ///< of the last solution, once two solutions are known
  // swing state per side
  struct Swing {
    int target = -1;  ///< step being swung to, -1 in contact
    Eigen::Vector3d from = Eigen::Vector3d::Zero(), cmd = Eigen::Vector3d::Zero();
    double from_yaw = 0, cmd_yaw = 0, t0 = 0;
    Eigen::Vector3d goal = Eigen::Vector3d::Zero();  ///< the target step's position when last seen
    double goal_yaw = 0;
    bool restart = false;
  };
  std::array<Swing, 2> swing;
  double pelvis_z0 = 0;
  std::array<double, 2> est_prev{}, x_prev{}, v_prev{};
  int anchor = 0;                                     ///< foot the COG estimate is relative to
  Eigen::Vector3d anchor_pos = Eigen::Vector3d::Zero();  ///< its estimated world position
  bool first = true;
  /// The COG's offset from the IMU (world axes) from the encoders and the IMU orientation,
  /// newest first, and how many are known (ComAcceleration::Kinematic).
  std::array<Eigen::Vector3d, 3> com_from_imu{};
  int com_from_imu_known = 0;
  /// The IMU site's world velocity at the last state: the IMU reads the velocity change over
  /// the step (see imu_over_step).
  Eigen::Vector3d imu_vel_prev = Eigen::Vector3d::Zero();
  /// The IMU's acceleration: the site's velocity change over the step. MuJoCo's
  /// accelerometer reports the forward pass's qacc, which the implicit integrator does not
  /// realise with servos this stiff (kv 400 N m s/rad against link inertias of 0.1 kg m^2
  /// at 1 ms): it differed from the motion by 0.2 m/s^2 RMS while walking. A real IMU
  /// measures the motion. Needs the state's velocities (mj_comVel).
  void imu_over_step(bool first_state) {
    mjtNum v6[6];
    mj_objectVelocity(mm.model.get(), d.get(), mjOBJ_SITE, mm.index.imu_site, v6, 0);
    const Eigen::Vector3d v(v6[3], v6[4], v6[5]);
    if (!first_state) imu_acc = (v - imu_vel_prev) / dt;
    imu_vel_prev = v;
  }
  // What the sensors read over the last step: MuJoCo's sensors and contact forces of the
  // forward pass inside mj_step (the state before it, the controls that acted), latched
  // before the kinematics of the new state are computed. A forward pass of the new state
  // with the old controls would report contact forces that did not act (the friction of the
  // soles flipped sign against the COG's acceleration in the rest phase).
  Wrench ft_right, ft_left;
  Eigen::Vector3d imu_acc = Eigen::Vector3d::Zero();
  Eigen::Quaterniond imu_quat = Eigen::Quaterniond::Identity();
  int other_contacts = 0;  ///< of the last step: robot geoms other than the soles with the world
  int self_contacts = 0;   ///< robot geoms with robot geoms (the legs)
  void latch_sensors() {
    const mjModel* M = mm.model.get();
    ft_right = ft_wrench(M, d.get(), mm.index, robot::Side::Right);
    ft_left = ft_wrench(M, d.get(), mm.index, robot::Side::Left);
    imu_acc = imu_acceleration(M, d.get(), mm.index);
    imu_quat = imu_orientation(M, d.get(), mm.index);
  }

  Impl(const robot::Robot& r, MujocoModel m, double dt_, const SensorSetup& s, const MujocoPlantOptions& o)
      : robot(r),
        model_holder(std::make_shared<const MujocoModel>(std::move(m))),
        mm(*model_holder),
        d(mm.model.get(), mm.make_data()),
        ik(mm.model.get(), mm.make_data()),
        est(mm.model.get(), mm.make_data()),
        dt(dt_),
        setup(s),
        noise(s, dt_),
        opt(o),
        stab(scaled_to_ankles(mm, o.stabilizer), dt_) {
    const mjModel* M = mm.model.get();
    if (std::abs(M->opt.timestep - dt) > 1e-12)
      throw InputError(mm.source + ": the model's timestep " + std::to_string(M->opt.timestep) +
                       " s differs from the control period " + std::to_string(dt) + " s");
    for (int sd = 0; sd < 2; ++sd) {
      foot_site[sd] = mj_name2id(M, mjOBJ_SITE, kFootSite[sd]);
      if (foot_site[sd] < 0) throw InputError(mm.source + ": no site named '" + kFootSite[sd] + "'");
    }
    // the leg joints: those on the chains from the root body to the sole bodies
    std::vector<bool> on_leg(std::size_t(M->nbody), false);
    for (int sd = 0; sd < 2; ++sd)
      for (int b = mm.index.sensor_body[sd]; b > mm.index.root_body; b = M->body_parentid[b]) on_leg[std::size_t(b)] = true;
    for (int i = 0; i < 6; ++i) dofs.push_back(mm.index.root_qvel + i);
    for (const auto& [name, a] : mm.index.actuators) {
      const bool leg = on_leg[std::size_t(M->jnt_bodyid[a.joint])];
      if (leg) dofs.push_back(a.qvel);
      servo.push_back({a.actuator, a.qpos, a.qvel, leg});
    }
  }

  // The stabiliser's admittances for the model's ankle servos: the stiffness k of the actuator
  // nearest each sole body (the stiffer side), K_a and K_f scaled by kReferenceServoStiffness / k.
  static StabilizerGains scaled_to_ankles(const MujocoModel& mm, StabilizerGains g) {
    const mjModel* M = mm.model.get();
    double k = 0;
    for (int sd = 0; sd < 2; ++sd)
      for (int b = mm.index.sensor_body[sd]; b > mm.index.root_body; b = M->body_parentid[b]) {
        double kb = 0;
        for (const auto& [name, a] : mm.index.actuators)
          if (M->jnt_bodyid[a.joint] == b) kb = std::max(kb, M->actuator_gainprm[a.actuator * mjNGAIN]);
        if (kb > 0) {
          k = std::max(k, kb);
          break;
        }
      }
    if (k > 0) {
      const double scale = MujocoPlantOptions::kReferenceServoStiffness / k;
      g.ankle_admittance *= scale;
      g.force_admittance *= scale;
    }
    return g;
  }

  // The feet the walk has on the ground in one segment of the plan, with their support
  // polygon, soles and F/T sensor positions: built when a period's segment differs from the
  // last one's, and again after reset() or follow() (a re-plan changes the walk and the plan).
  struct Support {
    std::size_t segment = SIZE_MAX;
    std::array<const plan::Step*, 2> on{};  ///< by robot::index(Side), into *walk
    Polygon polygon;                        ///< the hull of the soles on the ground
    std::array<Polygon, 2> sole;            ///< of the feet in `on`
    std::array<Eigen::Vector3d, 2> sensor{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};
  };
  Support support;
  const Support& support_of(std::size_t si) {
    if (support.segment == si) return support;
    const std::vector<int> feet = feet_in_contact(plan->segments()[si], si, walk->steps.size());
    support.segment = si;
    support.on = feet_by_side(*walk, feet);
    support.polygon = support_polygon(robot, *walk, feet);
    for (std::size_t sd = 0; sd < 2; ++sd)
      if (support.on[sd]) {
        support.sole[sd] = sole_polygon(robot, *support.on[sd]);
        support.sensor[sd] = sensor_position(robot, *support.on[sd]);
      }
    return support;
  }

  const plan::Segment& segment_at(double t) const {
    return plan->segments()[plan->segment_at(std::min(t, plan->t_end()))];
  }

  // The COG height the robot realises: the plan's com_z (linear within each segment, plan.h)
  // through a critically damped second-order filter of bandwidth height_bandwidth. The plan's
  // ramp is a vertical velocity step at each segment boundary (stairs.json: 0.1 m over a
  // 0.2 s double support, 0.5 m/s); servoed on it, or on a blend within the segment (a peak
  // deceleration 2 pi dz / T^2 = 16 m/s^2 > g), the robot hopped off the stair, both soles
  // unloaded. Filtered at 10 rad/s the vertical acceleration of that ramp peaks at
  // 0.5 x 10 / e = 1.8 m/s^2; the height lags the plan by 2/bandwidth x the ramp's slope and
  // catches up within ~0.5 s after it.
  double com_height_step(double t) {
    const double z = plan->at(std::min(t, plan->t_end())).com_z, wz = opt.height_bandwidth;
    vz += dt * (wz * wz * (z - zf) - 2 * wz * vz);
    zf += dt * vz;
    return zf;
  }

  // Foot targets (position of the foot origin, yaw) at time t.
  void foot_targets(double t, std::array<Eigen::Vector3d, 2>& pos, std::array<double, 2>& yaw) {
    const std::size_t si = plan->segment_at(std::min(t, plan->t_end()));
    const plan::Segment& seg = plan->segments()[si];
    const auto& on = support_of(si).on;
    for (int sd = 0; sd < 2; ++sd) {
      Swing& s = swing[std::size_t(sd)];
      if (on[sd]) {
        s.target = -1;
        s.cmd = on[sd]->position;
        s.cmd_yaw = on[sd]->yaw;
      } else {  // SS on step i: this foot swings from step i-1 to step i+1
        const int i = seg.spec.step, to = i + 1;
        if (s.target != to) {
          s.target = to;
          s.from = walk->steps[std::size_t(i - 1)].position;
          s.from_yaw = walk->steps[std::size_t(i - 1)].yaw;
          s.t0 = seg.t_start;
        } else if (s.restart) {  // a re-plan: the rest of the swing from where the foot is
          s.from = s.cmd;
          s.from_yaw = s.cmd_yaw;
          s.t0 = t;
        }
        const plan::Step& goal = walk->steps[std::size_t(to)];
        s.goal = goal.position;
        s.goal_yaw = goal.yaw;
        // touch down at `swing_fraction` of the single support and stand there for the rest
        const double t_land = seg.t_start + opt.swing_fraction * seg.spec.duration;
        const double u = std::clamp((t - s.t0) / std::max(t_land - s.t0, 1e-9), 0.0, 1.0);
        const double h = blend(u);
        s.cmd = s.from + h * (goal.position - s.from);
        // the arch clears the higher of the two levels by swing_height: a sole moving up a
        // 10 cm stair on an arch of 5 cm over the straight line met the stair's edge with its
        // toe (stairs.json fell at the first stair)
        const double arch = opt.swing_height + std::abs(goal.position.z() - s.from.z());
        s.cmd.z() += arch * 0.5 * (1 - std::cos(2 * kPi * u));
        s.cmd_yaw = s.from_yaw + h * (goal.yaw - s.from_yaw);
      }
      s.restart = false;
      pos[sd] = s.cmd;
      yaw[sd] = s.cmd_yaw;
    }
  }

  // Damped least squares on the IK data: COG, both feet, pelvis orientation.
  void solve_ik(const Eigen::Vector3d& com, const std::array<Eigen::Vector3d, 2>& foot,
                const std::array<double, 2>& yaw, int iterations,
                const std::array<Eigen::Vector2d, 2>& tilt = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()},
                bool track_momentum = false) {
    const mjModel* M = mm.model.get();
    mjData* D = ik.get();
    const int nv = M->nv, n = int(dofs.size());
    std::vector<mjtNum> jp(3 * static_cast<std::size_t>(nv)), jr(3 * static_cast<std::size_t>(nv));
    Eigen::MatrixXd J(18, n);
    Eigen::VectorXd e(18);
    std::vector<mjtNum> dq(static_cast<std::size_t>(nv));
    const Eigen::Matrix3d pelvis_goal = yaw_matrix(0.5 * (yaw[0] + yaw[1]));
    std::array<Eigen::Matrix3d, 2> foot_goal;
    for (std::size_t sd = 0; sd < 2; ++sd)  // the walk's yaw, tilted by the stabiliser about the world axes
      foot_goal[sd] = (Eigen::AngleAxisd(tilt[sd].x(), Eigen::Vector3d::UnitX()) *
                       Eigen::AngleAxisd(tilt[sd].y(), Eigen::Vector3d::UnitY()))
                          .toRotationMatrix() *
                      yaw_matrix(yaw[sd]);
    for (int it = 0; it < iterations; ++it) {
      mj_kinematics(M, D);
      mj_comPos(M, D);
      if (it == 0 && track_momentum) update_momentum_zmp();
      auto put = [&](int row, const std::vector<mjtNum>& jac, double w) {
        for (int r = 0; r < 3; ++r)
          for (int c = 0; c < n; ++c) J(row + r, c) = w * jac[std::size_t(r * nv + dofs[std::size_t(c)])];
      };
      mj_jacSubtreeCom(M, D, jp.data(), mm.index.root_body);
      put(0, jp, 1.0);
      e.segment<3>(0) = com - vec3(D->subtree_com + 3 * mm.index.root_body);
      for (int sd = 0; sd < 2; ++sd) {
        mj_jacSite(M, D, jp.data(), jr.data(), foot_site[sd]);
        put(3 + 6 * sd, jp, 1.0);
        put(6 + 6 * sd, jr, 1.0);
        e.segment<3>(3 + 6 * sd) = foot[sd] - vec3(D->site_xpos + 3 * foot_site[sd]);
        e.segment<3>(6 + 6 * sd) = rotation_error(mat3(D->site_xmat + 9 * foot_site[sd]), foot_goal[std::size_t(sd)]);
      }
      mj_jacBody(M, D, nullptr, jr.data(), mm.index.root_body);
      put(15, jr, 0.3);
      e.segment<3>(15) = 0.3 * rotation_error(mat3(D->xmat + 9 * mm.index.root_body), pelvis_goal);
      const Eigen::MatrixXd A = J * J.transpose() + opt.ik_damping * Eigen::MatrixXd::Identity(18, 18);
      const Eigen::VectorXd x = J.transpose() * A.ldlt().solve(e);
      std::fill(dq.begin(), dq.end(), 0.0);
      for (int c = 0; c < n; ++c) dq[std::size_t(dofs[std::size_t(c)])] = x(c);
      mj_integratePos(M, D->qpos, dq.data(), 1.0);
    }
  }

  // The ZMP shift of the planned motion's angular momentum about the COG, from the last three
  // IK solutions: p = x - z x''/g + (-L'_y, L'_x) / (m g) (Kajita et al., "Introduction to
  // Humanoid Robotics", (3.56)); the LIPM models only the first two terms. The swinging leg
  // (moving forward below the COG) gives L'_y < 0 at the start of a single support: the
  // measured ZMP led the command by 4-5 cm there, and lagged it by as much at the end.
  // Called by solve_ik on the last solution, whose kinematics and COM positions it has just
  // computed (the shift is used one period later: the reference is stepped before the IK).
  void update_momentum_zmp() {
    const mjModel* M = mm.model.get();
    mjData* D = ik.get();
    const std::size_t nq = std::size_t(M->nq);
    Eigen::Vector2d shift = Eigen::Vector2d::Zero();
    if (ik_q_prev.size() == nq) {
      mj_differentiatePos(M, D->qvel, dt, ik_q_prev.data(), D->qpos);
      mj_comVel(M, D);
      mj_subtreeVel(M, D);
      const Eigen::Vector3d L = vec3(D->subtree_angmom + 3 * mm.index.root_body);
      if (L_prev) {
        const Eigen::Vector3d dL = (L - *L_prev) / dt;
        const double mg = M->body_subtreemass[mm.index.root_body] * -M->opt.gravity[2];
        shift = Eigen::Vector2d(-dL.y(), dL.x()) / mg;
      }
      L_prev = L;
    }
    ik_q_prev.assign(D->qpos, D->qpos + nq);
    momentum_zmp = shift;
  }

  // The joint servos: MuJoCo's position actuator is the P term, kp (u - q); the D term acts on
  // the velocity error through the same target, u = q_ref + (kd / kp) (q'_ref - q') with q'
  // from the encoders, so that the damping does not resist the commanded motion; the model's
  // joint damping b (gear friction) is led the same way, + (b / kp) q'_ref. q_ref: the IK
  // solution on the legs, the posture (the model's initial targets) elsewhere.
  void command_joints(bool moving) {
    const mjModel* M = mm.model.get();
    for (std::size_t j = 0; j < servo.size(); ++j) {
      Servo& sv = servo[j];
      const double q = sv.leg ? ik->qpos[sv.qpos] : sv.hold;
      const double qd = moving ? (q - sv.q_prev) / dt : 0.0;
      sv.q_prev = q;
      const double kp = M->actuator_gainprm[sv.actuator * mjNGAIN];
      const double b = M->dof_damping[sv.qvel] - M->actuator_biasprm[sv.actuator * mjNBIAS + 2];  // + the servo's own kv
      d->ctrl[sv.actuator] = q + (opt.servo_kd * (qd - d->qvel[sv.qvel]) + b * qd) / kp;
    }
  }

  // The COG estimate: forward kinematics from the encoders and the IMU orientation, relative
  // to the first foot in contact, which stands where the walk put it.
  std::array<double, 2> estimate_com(double t) {
    const mjModel* M = mm.model.get();
    mjData* E = est.get();
    for (int i = 0; i < M->nq; ++i) E->qpos[i] = d->qpos[i];
    // the base orientation from the IMU: the IMU site's orientation relative to the base,
    // from the encoders (base at identity), then the base turned so that the site has the
    // orientation the IMU reads
    const int rq = mm.index.root_qpos;
    E->qpos[rq + 0] = E->qpos[rq + 1] = E->qpos[rq + 2] = 0;
    E->qpos[rq + 3] = 1, E->qpos[rq + 4] = E->qpos[rq + 5] = E->qpos[rq + 6] = 0;
    mj_kinematics(M, E);
    const Eigen::Quaterniond q_site_in_base(mat3(E->site_xmat + 9 * mm.index.imu_site));
    const Eigen::Quaterniond q_base = imu_quat * q_site_in_base.conjugate();
    E->qpos[rq + 3] = q_base.w(), E->qpos[rq + 4] = q_base.x(), E->qpos[rq + 5] = q_base.y(), E->qpos[rq + 6] = q_base.z();
    mj_kinematics(M, E);
    mj_comPos(M, E);
    // leg odometry: relative to the anchor foot while the walk has it on the ground; when it
    // lifts, the other foot becomes the anchor where the kinematics put it
    const std::size_t si = plan->segment_at(std::min(t, plan->t_end()));
    const auto& on = support_of(si).on;
    auto site = [&](int side) { return vec3(E->site_xpos + 3 * foot_site[side]); };
    if (!on[std::size_t(anchor)]) {
      const int other = 1 - anchor;
      anchor_pos += site(other) - site(anchor);
      anchor = other;
    }
    const Eigen::Vector3d com_rel = vec3(E->subtree_com + 3 * mm.index.root_body);
    com_from_imu = {com_rel - vec3(E->site_xpos + 3 * mm.index.imu_site), com_from_imu[0], com_from_imu[1]};
    com_from_imu_known = std::min(com_from_imu_known + 1, 3);
    const Eigen::Vector3d c = anchor_pos + com_rel - site(anchor);
    return {c.x(), c.y()};
  }
};

// The stabiliser's gains (stabilizer.h), as measured on straight.json (combined, kinematic COG
// acceleration, with the angular-momentum compensation): the servos' stiffness of 30000 N m/rad
// turns K_a = 1e-3 rad/(N m s) into a moment loop of 30 rad/s; 1.5e-3 without the wrench filter
// made the feet rock in the rest phase (measured ZMP 4.8 cm RMS off the command there, against
// 0.9) and 3e-3 fell. The force difference control must act within the 0.1 s double support,
// where the command crosses 0.2 m: K_f = 3e-5 m/(N s) left the measured ZMP 5.1 cm RMS behind it
// there, 6e-5 3.8 cm, 1e-4 3.2 cm; without the wrench filter 5e-5 rocked the rest phase (9 cm)
// and 1e-4 fell, and with it 1e-4 raised stairs.json's COG tracking maximum to 2.8 cm (2.6 cm
// at 6e-5, the target is 3). Leaks of 2 s (0.5 s, before the compensation: 2.61 against
// 2.46 cm RMS overall) and a 10 ms first-order filter of the wrenches (the 500 Hz contact
// chatter). Gains kept below those that rock, for margin on the other walks and robots.
StabilizerGains MujocoPlantOptions::default_stabilizer() {
  StabilizerGains g;
  g.ankle_admittance = 1e-3;
  g.ankle_leak = 2;
  g.force_admittance = 6e-5;
  g.force_leak = 2;
  g.wrench_filter = 0.01;
  return g;
}

MujocoPlant::MujocoPlant(const robot::Robot& robot, const std::string& model_path, const plan::Footsteps& walk,
                         double dt, const SensorSetup& sensors, const MujocoPlantOptions& opt)
    : impl_(std::make_unique<Impl>(robot, load_mujoco_model(model_path, terrain_for_walk(walk, robot)), dt, sensors,
                                   opt)) {}

MujocoPlant::MujocoPlant(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}

MujocoPlant::~MujocoPlant() = default;

std::unique_ptr<Plant> MujocoPlant::clone() const {
  std::unique_ptr<MujocoPlant> p(new MujocoPlant(std::make_unique<Impl>(*impl_)));
  p->truth_ = truth_;
  p->readings_ = readings_;
  return p;
}

const mjModel* MujocoPlant::model() const { return impl_->mm.model.get(); }
const StabilizerGains& MujocoPlant::stabilizer_gains() const { return impl_->stab.gains(); }
const mjData* MujocoPlant::data() const { return impl_->d.get(); }

void MujocoPlant::reset(const plan::Footsteps& walk, const plan::Plan& plan) {
  Impl& s = *impl_;
  const mjModel* M = s.mm.model.get();
  s.walk = &walk;
  s.plan = &plan;
  s.noise = SensorNoise(s.setup, s.dt);
  s.k = 0;
  s.swing = {};
  s.stab.reset();
  s.support = {};
  s.ik_q_prev.clear();
  s.L_prev.reset();
  s.momentum_zmp.setZero();
  reset_to_init(M, s.d.get(), s.mm.index);
  reset_to_init(M, s.ik.get(), s.mm.index);
  // the robot placed on the walk's initial feet with its COG on the plan's start
  const plan::PlanState p0 = plan.at(0);
  std::array<Eigen::Vector3d, 2> foot;
  std::array<double, 2> yaw{};
  s.foot_targets(0.0, foot, yaw);
  s.solve_ik(Eigen::Vector3d(p0.axis[0].x, p0.axis[1].x, p0.com_z), foot, yaw, 60);
  for (int i = 0; i < M->nq; ++i) s.d->qpos[i] = s.ik->qpos[i];
  for (int i = 0; i < M->nv; ++i) s.d->qvel[i] = 0;
  for (auto& sv : s.servo) sv.hold = s.d->ctrl[sv.actuator];  // the keyframe's posture targets
  s.command_joints(false);
  mj_forward(M, s.d.get());
  s.latch_sensors();
  s.imu_over_step(true);
  s.other_contacts = s.self_contacts = 0;
  for (int a = 0; a < 2; ++a) s.xr[a] = p0.axis[a].x, s.vr[a] = p0.axis[a].v;
  s.zf = p0.com_z, s.vz = 0;
  s.pelvis_z0 = s.d->xpos[3 * s.mm.index.root_body + 2];
  s.anchor = 0;  // the right foot, where the walk puts it
  s.anchor_pos = foot[0];
  s.first = true;
  s.com_from_imu_known = 0;
  truth_ = {};
  for (int a = 0; a < 2; ++a) truth_.zmp[a] = p0.axis[a].p;
}

void MujocoPlant::follow(const plan::Footsteps& walk, const plan::Plan& plan) {
  impl_->walk = &walk;
  impl_->plan = &plan;
  impl_->support = {};
  // a swing starts again from where the foot is only when its step moved (a copy of the
  // plant told to follow an equal walk keeps its swing)
  for (auto& s : impl_->swing)
    s.restart = s.target >= 0 && std::size_t(s.target) < walk.steps.size() &&
                (walk.steps[std::size_t(s.target)].position != s.goal || walk.steps[std::size_t(s.target)].yaw != s.goal_yaw);
}

const SensorReadings& MujocoPlant::measure(const Eigen::Vector3d& push) {
  (void)push;  // acting through xfrc_applied in advance(); the sensors see its effect
  Impl& s = *impl_;
  const mjModel* M = s.mm.model.get();
  const mjData* D = s.d.get();
  const double t = double(s.k) * s.dt;
  mj_subtreeVel(M, s.d.get());
  for (int a = 0; a < 2; ++a) {
    truth_.x[a] = D->subtree_com[3 * s.mm.index.root_body + a];
    truth_.v[a] = D->subtree_linvel[3 * s.mm.index.root_body + a];
    truth_.a[a] = s.first ? 0.0 : (truth_.v[a] - s.v_prev[a]) / s.dt;
    s.v_prev[a] = truth_.v[a];
  }
  const std::array<double, 2> c = s.estimate_com(t);
  // ComAcceleration::Kinematic: the COG's acceleration is the IMU's plus the second
  // difference of the COG's offset from it. With MuJoCo's semi-implicit Euler step
  // (q_k = q_{k-1} + dt v_k) the second difference of positions over the last three states is
  // the velocity change over the last period, the interval of the IMU's reading
  // (imu_over_step): with the encoders and the IMU orientation of the same state (advance) it
  // is the true COG acceleration to rounding (0.011 m/s^2 RMS off it with the orientation one
  // period old, 0.02 with the offsets one tick either way).
  Eigen::Vector3d acc = s.imu_acc;
  if (s.setup.com_acceleration == ComAcceleration::Kinematic && s.com_from_imu_known == 3)
    acc += (s.com_from_imu[0] - 2 * s.com_from_imu[1] + s.com_from_imu[2]) / (s.dt * s.dt);
  s.noise.measure(s.ft_right, s.ft_left, acc, readings_);
  for (int a = 0; a < 2; ++a) {
    readings_.com[a] = c[a];
    readings_.com_velocity[a] = s.first ? 0.0 : (c[a] - s.est_prev[a]) / s.dt;
    s.est_prev[a] = c[a];
  }
  s.first = false;
  return readings_;
}

void MujocoPlant::advance(const ZmpCommand& cmd, const Eigen::Vector3d& push) {
  Impl& s = *impl_;
  const mjModel* M = s.mm.model.get();
  mjData* D = s.d.get();
  const double t = double(s.k) * s.dt;
  // the reference COG: the LIPM under the commanded ZMP over the period (13)
  const std::size_t si = s.plan->segment_at(std::min(t, s.plan->t_end()));  // the segment of t (segment_at)
  const plan::Segment& seg = s.plan->segments()[si];
  const double w = seg.spec.omega;
  if (s.step.omega() != w) s.step = lipm::ExactStep(w, s.dt);
  // the ZMP the robot can realise: the command saturated to the support polygon of the feet
  // the walk has on the ground (as the LIPM plant realises it); a reference decelerated by a
  // ZMP beyond the toe would build a lag the COG tracking then pulls in with the foot tipping
  const Impl::Support& support = s.support_of(si);
  const Eigen::Vector2d p_sat = support.polygon.project(Eigen::Vector2d(cmd.p[0], cmd.p[1]));
  // the reference anchored on the robot's estimated state with the time constant
  // reference_anchor / omega (see MujocoPlantOptions)
  if (s.opt.reference_anchor > 0) {
    const double beta = std::min(1.0, s.dt * w / s.opt.reference_anchor);
    for (int a = 0; a < 2; ++a) {
      s.xr[a] += beta * (readings_.com[a] - s.xr[a]);
      s.vr[a] += beta * (readings_.com_velocity[a] - s.vr[a]);
    }
  }
  const Eigen::Vector2d momentum = s.opt.momentum_compensation * s.momentum_zmp;
  for (int a = 0; a < 2; ++a) {
    lipm::Poly zp = realised_zmp(cmd, a, p_sat(a));
    zp.c[0] += cmd.p_F[a] - momentum(a);  // the estimated push moves the reference with it
    const lipm::AxisState e = s.step(zp, s.xr[a], s.vr[a]);
    s.xr[a] = e.x, s.vr[a] = e.v;
  }
  const double t1 = t + s.dt;
  std::array<Eigen::Vector3d, 2> foot;
  std::array<double, 2> yaw{};
  s.foot_targets(t1, foot, yaw);
  // the ground-reaction stabiliser: the measured ZMP made to follow p_sat (stabilizer.h)
  {
    const Impl::Support& sup = s.support_of(si);  // foot_targets may have looked up the next segment
    std::array<const Polygon*, 2> soles{};
    for (std::size_t sd = 0; sd < 2; ++sd) soles[sd] = sup.on[sd] ? &sup.sole[sd] : nullptr;
    s.stab.update(p_sat, soles, sup.sensor, {readings_.right, readings_.left}, seg.spec.zmp_start.z());
    for (int sd = 0; sd < 2; ++sd) foot[std::size_t(sd)].z() += s.stab.height_offset(sd);
  }
  // COG tracking: the IK target leads the reference by the gain times the robot's lag behind
  // it (the position actuators' stiffness leaves a steady error under load)
  Eigen::Vector3d com_target(s.xr[0], s.xr[1], s.com_height_step(t1));
  for (int a = 0; a < 2; ++a) com_target(a) += s.opt.com_gain * (s.xr[a] - readings_.com[a]);
  s.solve_ik(com_target, foot, yaw, s.opt.ik_iterations, {s.stab.tilt(0), s.stab.tilt(1)},
             s.opt.momentum_compensation != 0);
  s.command_joints(true);

  // the push on the root body, at the push height
  const int rb = s.mm.index.root_body;
  const Eigen::Vector3d at = s.opt.push_height > 0
                                 ? Eigen::Vector3d(D->xipos[3 * rb], D->xipos[3 * rb + 1], s.opt.push_height)
                                 : vec3(D->xipos + 3 * rb);
  const Eigen::Vector3d moment = (at - vec3(D->xipos + 3 * rb)).cross(push);
  for (int i = 0; i < 3; ++i) D->xfrc_applied[6 * rb + i] = push(i), D->xfrc_applied[6 * rb + 3 + i] = moment(i);
  mj_step(M, D);
  s.latch_sensors();  // what acted over the step (the forward pass inside mj_step)
  const FloorContacts fc = floor_contacts(M, D, s.mm.index);
  s.other_contacts = fc.other_points;
  s.self_contacts = fc.self_points;
  // the new state's kinematics and COM velocities, for the truth and the COG estimate
  mj_kinematics(M, D);
  mj_comPos(M, D);
  mj_comVel(M, D);
  s.imu_over_step(false);
  // the IMU's orientation at the new state, with the encoders it is combined with: the
  // framequat sensor of the forward pass inside mj_step is one period old, and the COG
  // estimate and its second difference (ComAcceleration::Kinematic) took the pelvis's
  // rotation over that period as COG motion (0.087 m/s^2 RMS off the true COG acceleration with
  // the ankle stabiliser tilting the body, 0.008 without it; 0.000 with the orientation of the
  // same state)
  s.imu_quat = Eigen::Quaterniond(mat3(D->site_xmat + 9 * s.mm.index.imu_site)).normalized();
  if (fc.total.points > 0 && fc.total.force.z() > 0)
    for (int a = 0; a < 2; ++a) truth_.zmp[a] = fc.total.cop(a);
  ++s.k;
}

std::optional<std::string> MujocoPlant::fallen() const {
  const Impl& s = *impl_;
  const mjData* D = s.d.get();
  if (D->xpos[3 * s.mm.index.root_body + 2] < s.pelvis_z0 - 0.15) return "pelvis-drop";
  if (s.other_contacts > 0) return "body-contact";
  if (s.self_contacts > 0) return "self-contact";
  return std::nullopt;
}

}  // namespace gaitkit::sim
