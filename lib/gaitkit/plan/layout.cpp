#include "gaitkit/plan/layout.h"

#include <cmath>
#include <string>

namespace gaitkit::plan {

const char* to_string(Phase p) {
  switch (p) {
    case Phase::SS: return "SS";
    case Phase::DS: return "DS";
    default: return "REST";
  }
}

// (15)-(16)
Eigen::Vector3d foot_zmp(const Footsteps& f, std::size_t k, bool ini) {
  const Step& s = f.steps[k];
  return s.position + yaw_rotation(s.yaw) * (ini ? f.zmp_ini : f.zmp_end);
}

// (12), ERRATA E3: h_j = ((z - p_z)(T_{j+1}) + (z - p_z)(T_j)) / 2 (a sum, not a difference).
void set_height(SegmentSpec& s, double gravity) {
  s.height = 0.5 * ((s.com_z_end - s.zmp_end.z()) + (s.com_z_start - s.zmp_start.z()));
  s.omega = std::sqrt(gravity / s.height);
}

namespace {

class Builder {
 public:
  Builder(const Footsteps& f, const Eigen::Vector3d& first, std::vector<SegmentSpec>& out)
      : f_(f), point_(first), segs_(out) {
    segs_.clear();
  }

  void add(Phase phase, int step, double duration, const Eigen::Vector3d& to) {
    SegmentSpec s;
    s.phase = phase;
    s.step = step;
    s.duration = (segs_.empty() && f_.timing.first) ? *f_.timing.first : duration;
    s.zmp_start = point_;
    s.zmp_end = to;
    for (int a = 0; a < 2; ++a) s.zmp[a] = lipm::zmp_cubic(point_(a), 0, to(a), 0, s.duration);  // (17)
    segs_.push_back(s);
    point_ = to;
  }
  double ss(std::size_t k) const { return f_.steps[k].single_support.value_or(f_.timing.single_support); }
  double ds(std::size_t k) const { return f_.steps[k].double_support.value_or(f_.timing.double_support); }
  /// DS onto foot k then SS on it, for k in [from, to].
  void walk(std::size_t from, std::size_t to) {
    for (std::size_t k = from; k <= to; ++k) {
      add(Phase::DS, int(k), ds(k), foot_zmp(f_, k, true));
      add(Phase::SS, int(k), ss(k), foot_zmp(f_, k, false));
    }
  }

 private:
  const Footsteps& f_;
  Eigen::Vector3d point_;
  std::vector<SegmentSpec>& segs_;
};

}  // namespace

std::vector<SegmentSpec> layout(const Footsteps& f) {
  std::vector<SegmentSpec> segs;
  layout_into(f, segs);
  return segs;
}

void layout_into(const Footsteps& f, std::vector<SegmentSpec>& segs) {
  const std::size_t n = f.steps.size();
  auto with_start_zmp = [&](Eigen::Vector3d p) {
    if (f.start_zmp) p.head<2>() = *f.start_zmp;
    return p;
  };
  switch (f.phase) {
    case StartPhase::Single: {  // ERRATA E6: foot 0 is the stance foot
      Builder b(f, with_start_zmp(foot_zmp(f, 0, true)), segs);
      b.add(Phase::SS, 0, b.ss(0), foot_zmp(f, 0, false));
      b.walk(1, n - 1);
      break;
    }
    case StartPhase::Double: {  // feet 0 (rear) and 1 (front, landed) fixed
      Builder b(f, with_start_zmp(foot_zmp(f, 0, false)), segs);
      b.walk(1, n - 1);
      break;
    }
    case StartPhase::Rest: {
      const Eigen::Vector3d mid0 = 0.5 * (f.steps[0].position + f.steps[1].position);
      const Eigen::Vector3d mid1 = 0.5 * (f.steps[n - 2].position + f.steps[n - 1].position);
      Builder b(f, with_start_zmp(mid0), segs);
      b.add(Phase::Rest, -1, *f.timing.rest_start, with_start_zmp(mid0));
      b.walk(1, n - 2);
      b.add(Phase::DS, int(n - 1), b.ds(n - 1), mid1);
      b.add(Phase::Rest, -1, *f.timing.rest_end, mid1);
      break;
    }
  }

  const io::Json::json_pointer root;
  if (f.com_height) {
    for (auto& s : segs) {
      s.com_z_start = s.zmp_start.z() + *f.com_height;
      s.com_z_end = s.zmp_end.z() + *f.com_height;
    }
  } else {
    if (f.com_z.size() != segs.size() + 1)
      io::fail(f.source, root / "com_z",
               "expected " + std::to_string(segs.size() + 1) + " heights (one per segment boundary), got " +
                   std::to_string(f.com_z.size()));
    for (std::size_t j = 0; j < segs.size(); ++j) {
      segs[j].com_z_start = f.com_z[j];
      segs[j].com_z_end = f.com_z[j + 1];
    }
  }
  for (std::size_t j = 0; j < segs.size(); ++j) {
    set_height(segs[j], f.gravity);
    if (!(segs[j].height > 0))
      io::fail(f.source, f.com_height ? root / "com_height" : root / "com_z" / j,
               "COG height above the ZMP of segment " + std::to_string(j) + " is not positive");
  }
}

}  // namespace gaitkit::plan
