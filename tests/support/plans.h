#pragma once
// Footstep documents for tests: from JSON text, and random plans with yaw, ZMP offsets
// and varying COG heights (fixed seeds).
#include <cmath>
#include <random>
#include <string>

#include "gaitkit/io/json.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/plan/layout.h"

namespace gaitkit::test {

inline plan::Footsteps footsteps(const io::Json& j) {
  return plan::footsteps_from_document(io::parse_document(j.dump(), "test.json", "footsteps"));
}

/// A straight walk document: n steps, stride, given start phase.
inline io::Json walk_json(int n, const std::string& phase, double stride = 0.2, double ss = 0.7, double ds = 0.1) {
  io::Json steps = io::Json::array();
  for (int i = 0; i < n; ++i) {
    const bool left = i % 2 == 0;
    const double x = phase == "rest" ? stride * std::max(0, i - 1) : stride * i;
    steps.push_back({{"side", left ? "left" : "right"}, {"position", {x, left ? 0.09 : -0.09, 0.0}}, {"yaw", 0.0}});
  }
  if (phase == "rest") steps.back()["position"][0] = steps[steps.size() - 2]["position"][0];
  return {{"schema", "gaitkit.footsteps/1"},
          {"gravity", 9.81},
          {"com_height", 0.8},
          {"timing", {{"single_support", ss}, {"double_support", ds}, {"rest_start", 1.0}, {"rest_end", 1.0}}},
          {"start", {{"phase", phase}}},
          {"steps", steps}};
}

/// Random plan: turning walk with yaw, ZMP offsets, per-step timings, and either a
/// constant height or com_z heights varying per boundary (stairs-like).
inline io::Json random_plan_json(unsigned seed, const std::string& phase, bool vary_height) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-1, 1);
  const int n = 4 + int(rng() % 4);
  io::Json steps = io::Json::array();
  double x = 0, y = 0, yaw = 0, z = 0;
  for (int i = 0; i < n; ++i) {
    const bool left = i % 2 == 0;
    const double side = left ? 0.09 : -0.09;
    io::Json s = {{"side", left ? "left" : "right"},
                  {"position", {x - std::sin(yaw) * side, y + std::cos(yaw) * side, z}},
                  {"yaw", yaw}};
    if (rng() % 3 == 0) s["single_support"] = 0.5 + 0.3 * std::abs(u(rng));
    if (rng() % 3 == 0) s["double_support"] = 0.08 + 0.1 * std::abs(u(rng));
    steps.push_back(s);
    const double stride = 0.1 + 0.1 * std::abs(u(rng));
    x += stride * std::cos(yaw);
    y += stride * std::sin(yaw);
    yaw += 0.2 * u(rng);
    if (vary_height) z += 0.05 * std::abs(u(rng));
  }
  io::Json doc = {{"schema", "gaitkit.footsteps/1"},
                  {"gravity", 9.81},
                  {"timing", {{"single_support", 0.7}, {"double_support", 0.1}, {"rest_start", 1.2}, {"rest_end", 1.4}}},
                  {"zmp_offset", {{"ini", {0.02 * u(rng), 0.01 * u(rng), 0.0}}, {"end", {0.02 * u(rng), 0.01 * u(rng), 0.0}}}},
                  {"start", {{"phase", phase}}},
                  {"steps", steps}};
  if (phase != "rest")
    doc["start"]["com"] = {{"x", {0.02 * u(rng), 0.2 * u(rng)}}, {"y", {0.02 * u(rng), 0.2 * u(rng)}}};
  doc["com_height"] = 0.8;
  if (vary_height) {
    // COG 0.75..0.85 above the ZMP at every boundary.
    const auto segs = plan::layout(footsteps(doc));
    io::Json zs = io::Json::array();
    for (std::size_t j = 0; j <= segs.size(); ++j) {
      const double pz = j < segs.size() ? segs[j].zmp_start.z() : segs.back().zmp_end.z();
      zs.push_back(pz + 0.8 + 0.05 * u(rng));
    }
    doc.erase("com_height");
    doc["com_z"] = zs;
  }
  return doc;
}

}  // namespace gaitkit::test
