// libFuzzer harness: gait-fit's reader of gait-sim's sidecar LOG.meta.json
// (gaitkit.simlog/1: robot, walk and the executed block, fit::read_sidecar), then what
// gait-fit computes from it: the support of every tick of the executed walk
// (fit::support_track) and the ZMP command saturated to it (Polygon::projection_at,
// which must agree with Polygon::project).
//
// Input: the JSON text of a sidecar.
#include <cmath>

#include "fuzz_common.h"
#include "gaitkit/fit/log.h"
#include "gaitkit/fit/signals.h"
#include "gaitkit/io/json.h"

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  using namespace gaitkit;
  const std::string text(fuzz::as_text(data, size));
  fuzz::expected_errors_only([&] {
    fit::Log log;
    log.source = "fuzz.csv";
    fit::read_sidecar(io::parse_document(text, "fuzz.csv.meta.json", ""), log);
    if (!log.robot || !log.contact_walk()) return;
    // a few ticks over the walk's start
    log.rows = 8;
    log.data[0] = {0, 0.1, 0.2, 0.3, 0.5, 0.8, 1.3, 2.1};
    const fit::SupportTrack st = fit::support_track(log);
    for (std::size_t k = 0; k < st.of_tick.size(); ++k) {
      const sim::Polygon& poly = st.polygons.at(st.of_tick[k]);
      for (const Eigen::Vector2d p : {Eigen::Vector2d(1.0, 2.0), Eigen::Vector2d(-0.3, 0.05), Eigen::Vector2d(0, 0)}) {
        const sim::Affine2 m = poly.projection_at(p);
        const Eigen::Vector2d a = m.A * p + m.b, b = poly.project(p);
        const double scale = 1 + p.norm() + b.norm();
        if (std::isfinite(b.norm()) && !((a - b).norm() <= 1e-9 * scale))
          fuzz::property_failed("projection_at(p) applied to p is project(p)", "");
      }
    }
  });
  return 0;
}
