// Built against the installed gaitkit package by ctest (consumer_* tests): the package
// must be usable with find_package(gaitkit) and gaitkit::gaitkit alone.
#include <cmath>
#include <cstdio>
#include <gaitkit/io/error.h>
#include <gaitkit/lipm/transition.h>
#include <gaitkit/sim/mujoco_model.h>

int main() {
  // A COG riding a ZMP ramp stays on it (ERRATA E5 test (i)).
  const double w = 3.5, T = 0.7, v = 0.3;
  auto t = gaitkit::lipm::transition(w, T);
  Eigen::Vector2d X(0, v), p0(0, v), p1(v * T, v);
  Eigen::Vector2d X1 = t.A * X + t.B1 * p0 + t.B2 * p1;
  bool ok = std::abs(X1(0) - v * T) < 1e-12 && std::abs(X1(1) - v) < 1e-12;
  // The MuJoCo loader links through gaitkit's (private) dependency on MuJoCo.
  try {
    gaitkit::sim::load_mujoco_model("no-such-model.xml");
    ok = false;
  } catch (const gaitkit::InputError&) {
  }
  std::printf("consumer: %s\n", ok ? "ok" : "FAILED");
  return ok ? 0 : 1;
}
