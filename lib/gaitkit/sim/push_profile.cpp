#include "gaitkit/sim/push_profile.h"

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include "gaitkit/io/error.h"
#include "gaitkit/io/text.h"

namespace gaitkit::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kAll = std::numeric_limits<double>::infinity();  // series_integral: the whole series

Eigen::Vector3d sample_force(const std::array<double, 4>& row) { return {row[1], row[2], row[3]}; }

// The integral of a series' linear interpolation from its first sample to tau (s from the
// onset): the whole intervals below tau by the trapezoid, the one holding tau up to the
// value interpolated there; nothing before the first sample, the total from the last on
// (tau = infinity: the total, the trapezoid rule over the series).
Eigen::Vector3d series_integral(const std::vector<std::array<double, 4>>& s, double tau) {
  Eigen::Vector3d J = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i + 1 < s.size() && s[i][0] < tau; ++i) {
    const Eigen::Vector3d a = sample_force(s[i]), b = sample_force(s[i + 1]);
    const double h = s[i + 1][0] - s[i][0];
    if (tau >= s[i + 1][0]) {
      J += 0.5 * h * (a + b);
    } else {
      const double u = tau - s[i][0];
      J += u * (a + 0.5 * (u / h) * (b - a));  // u (a + value at tau) / 2
    }
  }
  return J;
}

// The integral of the push's force from begin() to the absolute time t. At and after end()
// it is the total, evaluated on the profile's own times rather than at t - onset (which
// rounds either way of them), so that it is the same constant for every later t: the
// periods after the push get exactly zero, and the periods up to it the whole impulse.
Eigen::Vector3d integral_to(const SimPush& p, double t) {
  if (!(t > p.begin())) return Eigen::Vector3d::Zero();
  const bool over = t >= p.end();
  if (p.profile == Profile::Series) return series_integral(p.series, over ? kAll : t - p.onset);
  if (!(p.duration > 0)) return Eigen::Vector3d::Zero();
  const double tau = over ? p.duration : t - p.onset;
  // half-sine: Int_0^tau sin(pi s / D) ds = D / pi (1 - cos(pi tau / D)) = 2 D / pi
  // sin^2(pi tau / (2 D)), the latter so that the first periods do not lose their digits
  // to 1 - cos of a small angle
  const double half = std::sin(0.5 * kPi * tau / p.duration);
  const double area = p.profile == Profile::Rectangle ? tau : 2.0 * p.duration / kPi * half * half;
  return p.magnitude * area * Eigen::Vector3d(std::cos(p.direction), std::sin(p.direction), 0.0);
}
}  // namespace

Eigen::Vector3d SimPush::applied_force(std::size_t tick, double dt) const {
  // the period's ends are the times of this tick and the next as the closed loop computes
  // them (k dt, not k dt + dt, which rounds either way of (k + 1) dt): consecutive periods
  // tile the time axis exactly, so no sliver of the push is counted twice or lost, and a
  // push beginning on a tick puts nothing into the period before
  const double t0 = double(tick) * dt, t1 = double(tick + 1) * dt;
  // (outside the push the difference below is zero as well: this spares a series' scan)
  if (!(t1 > begin() && t0 < end())) return Eigen::Vector3d::Zero();
  return (integral_to(*this, t1) - integral_to(*this, t0)) / dt;
}

double SimPush::begin() const {
  return profile == Profile::Series && !series.empty() ? onset + series.front()[0] : onset;
}

double SimPush::end() const {
  if (profile == Profile::Series) return series.empty() ? onset : onset + series.back()[0];
  return onset + duration;
}

double SimPush::impulse() const {
  if (profile == Profile::Rectangle) return magnitude * duration;
  if (profile == Profile::HalfSine) return magnitude * duration * 2.0 / kPi;
  return series_integral(series, kAll).norm();
}

SimPush SimPush::with_impulse(double impulse, double onset, double duration, double direction_rad, Profile p) {
  SimPush s;
  s.onset = onset;
  s.duration = duration;
  s.direction = direction_rad;
  s.profile = p;
  s.magnitude = impulse / (p == Profile::Rectangle ? duration : duration * 2.0 / kPi);
  return s;
}

void check_push_onset(const plan::Plan& plan, double onset, const std::string& detail) {
  if (onset >= plan.t_begin() && onset < plan.t_end()) return;
  const auto ns = [](double t) { return io::format_number(std::round(t * 1e9) / 1e9); };  // times to the ns
  throw InputError("a push at " + ns(onset) + " s" + detail + " starts outside the walk [" + ns(plan.t_begin()) + ", " +
                   ns(plan.t_end()) + ") s");
}

SimPush sim_push_from_document(const io::Document& doc, const std::string& path, const plan::Plan& plan) {
  const io::Node root(doc);
  SimPush p;
  for (const char* key : {"onset", "duration", "magnitude", "direction_deg"})
    if (!root.has(key) && !(std::string(key) != "onset" && root.has("profile") && root["profile"].string() == "csv"))
      root.fail(std::string("missing required field \"") + key + "\" (simulation form of gaitkit.push/1)");
  const io::Node onset = root["onset"];
  if (onset.has("time") == onset.has("step")) onset.fail("exactly one of \"time\" and \"step\" is required");
  const auto in_walk = [&](const io::Node& where) {
    try {
      check_push_onset(plan, p.onset);
    } catch (const InputError& e) {
      where.fail(e.what());
    }
  };
  if (onset.has("time")) {
    p.onset = onset["time"].number();
    in_walk(onset["time"]);
  } else {
    const double k = onset["step"].number();  // a non-negative integer (schema) that must fit an int
    if (!(k >= 0 && k <= std::numeric_limits<int>::max()))
      onset["step"].fail("expected a step index (0 to 2147483647)");
    const int step = int(k);
    const double frac = onset.number_or("fraction", 0.0);
    bool found = false;
    for (const auto& s : plan.segments())
      if (s.spec.phase == plan::Phase::SS && s.spec.step == step) {
        p.onset = s.t_start + frac * s.spec.duration;
        found = true;
        break;
      }
    if (!found) onset["step"].fail("the walk has no single-support phase on step " + std::to_string(step));
    in_walk(onset.has("fraction") ? onset["fraction"] : onset["step"]);
  }
  const std::string prof = root.has("profile") ? root["profile"].string() : "rectangle";
  p.profile = prof == "rectangle" ? Profile::Rectangle : prof == "half-sine" ? Profile::HalfSine : Profile::Series;
  p.height = root.number_or("height", 0.0);
  if (p.profile == Profile::Series) {
    if (!root.has("profile_csv")) root.fail("profile \"csv\" needs \"profile_csv\"");
    std::filesystem::path csv = root["profile_csv"].string();
    if (csv.is_relative() && path != "-") csv = std::filesystem::path(path).parent_path() / csv;
    p.profile_csv = csv.string();
    std::istringstream in([&] {
      try {
        return io::read_text(csv.string());
      } catch (const InputError& e) {
        root["profile_csv"].fail(e.what());
      }
    }());
    std::string line;
    std::getline(in, line);  // header
    int row = 1;
    while (std::getline(in, line)) {
      ++row;
      if (line.empty()) continue;
      std::array<double, 4> r{};
      std::stringstream ss(line);
      std::string cell;
      for (int k = 0; k < 4; ++k) {
        if (!std::getline(ss, cell, ',')) throw InputError(csv.string() + ": row " + std::to_string(row) + ": expected 4 columns t_s,fx_n,fy_n,fz_n");
        try {
          r[k] = std::stod(cell);
        } catch (const std::exception&) {
          throw InputError(csv.string() + ": row " + std::to_string(row) + ", column " + std::to_string(k + 1) + ": expected number");
        }
        if (!std::isfinite(r[k])) throw InputError(csv.string() + ": row " + std::to_string(row) + ": number is not finite");
      }
      if (!p.series.empty() && !(r[0] > p.series.back()[0]))
        throw InputError(csv.string() + ": row " + std::to_string(row) + ": time must increase");
      p.series.push_back(r);
    }
    if (p.series.size() < 2) throw InputError(csv.string() + ": needs at least two rows");
    p.duration = p.series.back()[0] - p.series.front()[0];
    p.magnitude = 0;
    for (const auto& r : p.series) p.magnitude = std::max(p.magnitude, std::hypot(r[1], r[2], r[3]));
  } else {
    p.duration = root["duration"].number();
    p.magnitude = root["magnitude"].number();
    p.direction = root["direction_deg"].number() * kPi / 180.0;
  }
  return p;
}

io::Json sim_push_to_json(const SimPush& p) {
  const char* names[3] = {"rectangle", "half-sine", "csv"};
  io::Json j = {{"schema", "gaitkit.push/1"}, {"onset", {{"time", p.onset}}}, {"profile", names[int(p.profile)]},
                {"height", p.height}};
  if (p.profile == Profile::Series) {
    j["profile_csv"] = p.profile_csv;
  } else {
    j["duration"] = p.duration;
    j["magnitude"] = p.magnitude;
    j["direction_deg"] = p.direction * 180.0 / kPi;
  }
  return j;
}

}  // namespace gaitkit::sim
