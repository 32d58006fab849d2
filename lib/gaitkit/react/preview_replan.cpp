#include <cmath>

#include "gaitkit/plan/plan_io.h"
#include "gaitkit/plan/preview.h"
#include "gaitkit/react/replan.h"

namespace gaitkit::react {

void write_preview_modification_csv(const plan::Footsteps& walk, const plan::Footsteps& changed, double t, double dt,
                                    io::OutputFile& out) {
  if (walk.phase != plan::StartPhase::Rest)
    io::fail(walk.source, io::Json::json_pointer("/start/phase"), "preview control needs a \"rest\" plan");
  const plan::Plan analytic = plan::plan_analytic(changed);
  plan::PreviewParams params;
  params.dt = dt;
  params.com_height = analytic.segments().front().spec.height;
  params.gravity = walk.gravity;
  const plan::PreviewGains gains = plan::preview_gains(params);
  plan::PreviewController ctl(params, gains);
  const std::size_t n_prev = std::size_t(ctl.horizon_samples());
  const auto ref_old = plan::reference_zmp_samples(walk, dt, n_prev + 1);
  const auto ref_new = plan::reference_zmp_samples(changed, dt, n_prev + 1);
  const std::size_t total = std::size_t(std::floor(analytic.t_end() / dt + 1e-9)) + 1;
  const std::size_t k_switch = std::size_t(std::ceil(t / dt - 1e-9));
  // Rest with a zero error sum is the controller's equilibrium only at the origin (the
  // truncated preview gains do not sum to zero): run it relative to the first reference.
  const std::array<double, 2> origin{ref_old[0][0], ref_old[1][0]};
  for (int a = 0; a < 2; ++a) ctl.set_state(a, Eigen::Vector3d::Zero());
  std::size_t k = 0;
  plan::write_trajectory_csv(
      [&](plan::PlanState& s) {
        if (k >= total) return false;
        const auto& ref = k < k_switch ? ref_old : ref_new;
        const std::size_t kk = std::min(k, ref[0].size() - n_prev - 1);
        s = analytic.at(std::min(double(k) * dt, analytic.t_end()));
        s.t = double(k) * dt;
        std::array<Eigen::Vector3d, 2> x{ctl.state(0), ctl.state(1)};
        const auto zmp = ctl.step([&](int a, int j) { return ref[a][kk + std::size_t(j)] - origin[a]; });
        for (int a = 0; a < 2; ++a) {
          s.axis[a].x = x[a](0) + origin[a];
          s.axis[a].v = x[a](1);
          s.axis[a].a = x[a](2);
          s.axis[a].p = zmp[a] + origin[a];
        }
        ++k;
        return true;
      },
      dt, out);
}

}  // namespace gaitkit::react
