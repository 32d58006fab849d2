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
}

Eigen::Vector3d SimPush::force(double t) const {
  const double tau = t - onset;
  if (profile == Profile::Series) {
    if (series.empty() || tau < series.front()[0] || tau > series.back()[0]) return Eigen::Vector3d::Zero();
    std::size_t i = 0;
    while (i + 1 < series.size() && series[i + 1][0] <= tau) ++i;
    if (i + 1 == series.size()) return {series[i][1], series[i][2], series[i][3]};
    const double f = (tau - series[i][0]) / (series[i + 1][0] - series[i][0]);
    Eigen::Vector3d a(series[i][1], series[i][2], series[i][3]), b(series[i + 1][1], series[i + 1][2], series[i + 1][3]);
    return a + f * (b - a);
  }
  if (tau < 0 || tau >= duration) return Eigen::Vector3d::Zero();
  const double shape = profile == Profile::Rectangle ? 1.0 : std::sin(kPi * tau / duration);
  return magnitude * shape * Eigen::Vector3d(std::cos(direction), std::sin(direction), 0.0);
}

double SimPush::end() const {
  if (profile == Profile::Series) return series.empty() ? onset : onset + series.back()[0];
  return onset + duration;
}

double SimPush::impulse() const {
  if (profile == Profile::Rectangle) return magnitude * duration;
  if (profile == Profile::HalfSine) return magnitude * duration * 2.0 / kPi;
  Eigen::Vector3d J = Eigen::Vector3d::Zero();
  for (std::size_t i = 0; i + 1 < series.size(); ++i) {
    const double h = series[i + 1][0] - series[i][0];
    for (int k = 0; k < 3; ++k) J(k) += 0.5 * h * (series[i][k + 1] + series[i + 1][k + 1]);
  }
  return J.norm();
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
