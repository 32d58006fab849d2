#include "gaitkit/sim/sweep.h"

#include <atomic>
#include <charconv>
#include <cmath>
#include <mutex>
#include <sstream>
#include <thread>

#include "gaitkit/io/csv.h"
#include "gaitkit/io/error.h"

namespace gaitkit::sim {

namespace {
constexpr double kPi = 3.14159265358979323846;

double to_number(const std::string& s) {
  double v = 0;
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  if (r.ec != std::errc() || r.ptr != s.data() + s.size() || !std::isfinite(v))
    throw InputError("'" + s + "' is not a number");
  return v;
}

// splitmix64: a well-mixed per-cell seed from the base seed and the cell index
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}
}  // namespace

std::vector<double> parse_range(const std::string& text) {
  std::vector<double> out;
  if (text.find(':') != std::string::npos) {
    std::vector<std::string> parts;
    std::stringstream ss(text);
    std::string p;
    while (std::getline(ss, p, ':')) parts.push_back(p);
    if (parts.size() != 3) throw InputError("expected a:b:n, got '" + text + "'");
    const double a = to_number(parts[0]), b = to_number(parts[1]), nd = to_number(parts[2]);
    const int n = int(nd);
    if (n < 1 || nd != n) throw InputError("n must be a positive integer in '" + text + "'");
    for (int i = 0; i < n; ++i) out.push_back(n == 1 ? a : a + (b - a) * i / (n - 1));
  } else {
    std::stringstream ss(text);
    std::string p;
    while (std::getline(ss, p, ',')) out.push_back(to_number(p));
  }
  if (out.empty()) throw InputError("no values");
  return out;
}

std::size_t sweep_size(const SweepAxes& a) {
  return a.impulse.size() * a.onset.size() * a.direction_deg.size() * a.duration.size() *
         std::max<std::size_t>(1, a.lpf_cutoff.size()) * std::max<std::size_t>(1, a.poles.size()) * a.strategy.size();
}

double reference_onset(const plan::Plan& plan, int step) {
  for (const auto& s : plan.segments())
    if (s.spec.phase == plan::Phase::SS && s.spec.step == step) return s.t_start;
  throw InputError("the walk has no single support on step " + std::to_string(step));
}

std::vector<SweepCell> run_sweep(const plan::Footsteps& walk, const robot::Robot& robot, const SweepAxes& axes,
                                 const SimConfig& base, unsigned threads,
                                 const std::function<void(std::size_t, std::size_t)>& progress) {
  const std::size_t total = sweep_size(axes);
  const plan::Plan plan = plan::plan_analytic(walk);
  const double t_ref = reference_onset(plan, axes.reference_step);
  std::vector<SweepCell> cells(total);
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mu;
  std::exception_ptr error;
  const std::size_t nl = std::max<std::size_t>(1, axes.lpf_cutoff.size()), np = std::max<std::size_t>(1, axes.poles.size());
  auto worker = [&]() {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= total) return;
      std::size_t r = i;
      SweepCell c;
      c.strategy = axes.strategy[r % axes.strategy.size()];
      r /= axes.strategy.size();
      SimConfig cfg = base;
      if (!axes.poles.empty()) cfg.poles = axes.poles[r % np];
      r /= np;
      if (!axes.lpf_cutoff.empty()) cfg.lpf_cutoff = axes.lpf_cutoff[r % nl];
      r /= nl;
      c.duration = axes.duration[r % axes.duration.size()];
      r /= axes.duration.size();
      c.direction_deg = axes.direction_deg[r % axes.direction_deg.size()];
      r /= axes.direction_deg.size();
      c.onset = axes.onset[r % axes.onset.size()];
      r /= axes.onset.size();
      c.impulse = axes.impulse[r];
      cfg.strategy = c.strategy;
      cfg.sensors.seed = mix(base.sensors.seed ^ mix(i));
      c.lpf_cutoff = cfg.lpf_cutoff;
      try {
        const SimPush push =
            SimPush::with_impulse(c.impulse, t_ref + c.onset, c.duration, c.direction_deg * kPi / 180.0, axes.profile);
        const SimResult res = simulate(walk, robot, push, cfg);
        c.poles = res.poles;
        c.recovered = res.recovered;
        c.fall_time = res.fall_time ? *res.fall_time : -1.0;
        c.peak_zmp_deviation = res.peak_zmp_deviation;
        c.modified_steps = int(res.modified_steps.size());
        c.replans = res.replans;
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        next = total;
        return;
      }
      cells[i] = c;
      const std::size_t d = ++done;
      if (progress) {
        std::lock_guard<std::mutex> lock(mu);
        progress(d, total);
      }
    }
  };
  threads = std::max(1u, threads);
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  return cells;
}

const char* const kSweepHeader =
    "impulse_ns,onset_s,direction_deg,duration_s,lpf_cutoff_radps,pole1_re,pole2_re,pole3_re,strategy,recovered,"
    "fall_time_s,peak_zmp_deviation_m,modified_steps,replans";

void write_sweep_csv(const std::vector<SweepCell>& cells, io::OutputFile& out) {
  io::CsvWriter w(out, kSweepHeader);
  for (const auto& c : cells) {
    w.num(c.impulse).num(c.onset).num(c.direction_deg).num(c.duration).num(c.lpf_cutoff);
    for (const auto& p : c.poles) w.num(p.real());
    w.text(to_string(c.strategy)).integer(c.recovered ? 1 : 0).num(c.fall_time).num(c.peak_zmp_deviation);
    w.integer(c.modified_steps).integer(c.replans);
    w.end_row();
  }
  w.flush();
}

}  // namespace gaitkit::sim
