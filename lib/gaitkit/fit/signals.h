#pragma once
// The per-log signals of gait-fit: the log's constants (mass, gravity, LIPM height and
// omega per tick, time steps), the raw external force (24) rebuilt from the sensors, the
// measured ZMP from the ankle wrenches, push detection, the fitted time window, the
// (26)-(27) rows of p_dis and the disturbance state x_dis, xdot_dis. Messages name the
// log, its columns and the problem (`who`) that needs a signal.
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "gaitkit/fit/log.h"
#include "gaitkit/fit/options.h"
#include "gaitkit/fit/residuals.h"
#include "gaitkit/fit/result.h"
#include "gaitkit/sim/support.h"

namespace gaitkit::fit {

/// The period ending at each sample of a time grid: dt[k] = t_k - t_{k-1}; when every
/// step is within 1e-6 of the mean step, all are the mean step (uniform). dt[0] is the
/// mean step (uniform) or dt[1].
struct TimeSteps {
  std::vector<double> dt;
  bool uniform = true;
};
TimeSteps time_steps(const std::vector<double>& t);

/// Per-log constants: M, g, per-tick LIPM height and omega, omega of the gains.
struct LogContext {
  double mass = 0, gravity = 9.81, omega_nominal = 0;
  std::vector<double> height, omega, dt;  ///< per tick; dt of time_steps
  std::string source;                     ///< "walk + robot", "robot only"
};
/// InputError when the log has no robot model (`who` needs it for the mass).
LogContext log_context(const Log& log, const std::string& who);

/// The raw F_ext (24), ERRATA E10, rebuilt from the logged sensors (n x 3).
std::vector<double> raw_external_force(const Log& log, const LogContext& ctx, const std::string& who);
/// The measured ZMP (n x 2) from the ankle wrenches (sim::measured_zmp, Kajita et al.
/// Sec. 3.3), counting only the feet the walk has on the ground (sim::feet_in_contact:
/// an unloaded foot only adds sensor noise times its lever arm); the previous sample's
/// value (0 at the first) when no foot in contact is loaded. The foot positions are the
/// executed walk's (Log::contact_walk: the planned walk when the log does not say).
std::vector<double> measured_zmp(const Log& log, const std::string& who);

/// The support of every tick, as the closed loop's plant saturates the ZMP command to it:
/// the hull of the soles of the feet in contact (sim::support_polygon of the contact walk,
/// one polygon per segment of its plan) and the polygon of each tick.
struct SupportTrack {
  std::vector<sim::Polygon> polygons;
  std::vector<std::size_t> of_tick;
};
/// Empty (no polygon) when the log has no walk or no robot.
SupportTrack support_track(const Log& log);

struct PushDetection {
  bool detected = false;
  double peak = 0, threshold = 0;
  std::optional<std::array<double, 2>> window;
};
/// A push in a horizontal force-like series (n x stride, the first two components):
/// the 50 ms moving mean minus the median exceeds threshold (auto: max(floor, 8 robust
/// sigma of the moving mean)).
PushDetection detect_push(const std::vector<double>& t, const std::vector<double>& series, int stride,
                          double threshold, double floor);

/// The report of one log without the push: its extent and model.
LogReport log_header(const Log& log, const LogContext& ctx);
/// Push detection on the best excitation signal of a log: the raw F_ext when given, else
/// the filtered F_ext, else p_dis as a force; `what` names the signal.
PushDetection log_push(const Log& log, const LogContext& ctx, const std::vector<double>* raw,
                       const CommonOptions& opt, std::string& what);
void fill_push(LogReport& r, const PushDetection& p);
/// log_header with the push found in the log; a note when there is none (any_push is set
/// when there is one).
LogReport log_report(const Log& log, const LogContext& ctx, const std::vector<double>* raw, const CommonOptions& opt,
                     std::vector<std::string>& notes, bool& any_push);

/// The samples [begin, end) of a log inside the fitted time window (InputError below 3).
struct Window {
  std::size_t begin = 0, end = 0;
};
Window window_of(const Log& log, const CommonOptions& opt);

/// The (26)-(27) coefficients of every tick (r = ideal COG - ideal ZMP; at the log's re-plan
/// times, the ideal state of the plan before the re-plan, which the controller used).
std::vector<PdisRow> pdis_rows(const Log& log, const LogContext& ctx, const std::string& who);

/// All the sensors of the raw F_ext (24) are logged and finite.
bool sensors_usable(const Log& log);
/// x_dis, xdot_dis per axis (n x 2: logged, else COG estimate - ideal).
void disturbance(const Log& log, const std::string& who, std::vector<double>& xd, std::vector<double>& vd);

/// Robust statistics of the signals and residuals.
double median(std::vector<double> v);
double mad_sigma(const std::vector<double>& v);  ///< 1.4826 median absolute deviation

}  // namespace gaitkit::fit
