#include "gaitkit/sim/sweep.h"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <map>
#include <cmath>
#include <mutex>
#include <sstream>
#include <thread>

#include "gaitkit/capture/envelope.h"
#include "gaitkit/io/csv.h"
#include "gaitkit/io/error.h"
#include "gaitkit/io/text.h"
#include "gaitkit/sim/lipm_plant.h"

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

control::Poles parse_poles(const std::string& text) {
  const auto v = parse_range(text);
  if (v.size() != 3) throw InputError("expected three poles a,b,c, got '" + text + "'");
  for (double p : v)
    if (!(p < 0)) throw InputError("poles must be negative, got '" + text + "'");
  return {v[0], v[1], v[2]};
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

void check_sweep_onsets(const plan::Plan& plan, const SweepAxes& axes) {
  const double t_ref = reference_onset(plan, axes.reference_step);
  for (double onset : axes.onset) check_push_onset(plan, t_ref + onset, " (onset " + io::format_number(onset) + " s)");
}

Shard parse_shard(const std::string& text) {
  const auto slash = text.find('/');
  const auto whole = [](std::string_view s, std::size_t& v) {
    auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
  };
  Shard sh;
  if (slash == std::string::npos || !whole(std::string_view(text).substr(0, slash), sh.index) ||
      !whole(std::string_view(text).substr(slash + 1), sh.count) || sh.count == 0 || sh.index >= sh.count)
    throw InputError("expected a shard i/N with 0 <= i < N, got '" + text + "'");
  return sh;
}

std::string to_string(const Shard& s) { return std::to_string(s.index) + "/" + std::to_string(s.count); }

std::size_t shard_size(std::size_t total, const Shard& shard) {
  return shard.index < total ? (total - shard.index + shard.count - 1) / shard.count : 0;
}

std::vector<std::size_t> shard_cells(std::size_t total, const Shard& shard) {
  std::vector<std::size_t> out;
  for (std::size_t i = shard.index; i < total; i += shard.count) out.push_back(i);
  return out;
}

namespace {

struct CellSetup {
  SweepCell cell;
  SimConfig cfg;
  SimPush push;
};

// The cell's parameters, configuration and push from its index (the numbering of sweep.h).
CellSetup cell_setup(const SweepAxes& axes, const SimConfig& base, double t_ref, std::size_t i) {
  const std::size_t nl = std::max<std::size_t>(1, axes.lpf_cutoff.size()), np = std::max<std::size_t>(1, axes.poles.size());
  std::size_t r = i;
  CellSetup s{SweepCell{}, base, SimPush{}};
  SweepCell& c = s.cell;
  SimConfig& cfg = s.cfg;
  c.index = i;
  c.strategy = axes.strategy[r % axes.strategy.size()];
  r /= axes.strategy.size();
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
  s.push = SimPush::with_impulse(c.impulse, t_ref + c.onset, c.duration, c.direction_deg * kPi / 180.0, axes.profile);
  return s;
}

}  // namespace

namespace {

bool noise_free(const SensorSetup& s) { return s.force.std == 0 && s.torque.std == 0 && s.imu.std == 0; }

// The first tick whose control period [k dt, (k + 1) dt) ends after t, its ends computed as
// SimPush::applied_force computes them: for a push beginning at t every earlier period has
// no force, the one holding t has its share.
std::size_t first_tick_at(double t, double dt) {
  const auto ends_after = [&](std::size_t k) { return double(k + 1) * dt > t; };
  std::size_t k = t > 0 ? std::size_t(std::floor(t / dt)) : 0;
  while (k > 0 && ends_after(k - 1)) --k;
  while (!ends_after(k)) ++k;
  return k;
}

// Work units: cells of one configuration (strategy, poles, LPF) and one onset, in chunks.
// With noise-free sensors (the seed then changes nothing) every run of a configuration is
// its undisturbed run until its push begins: a unit simulates that common start once and
// finishes a copy of the loop and the plant per cell.
struct Unit {
  std::size_t start_tick = 0;
  std::vector<std::size_t> slots;  ///< positions in `indices`
};

std::vector<Unit> work_units(const SweepAxes& axes, const SimConfig& base, double t_ref,
                             const std::vector<std::size_t>& indices, unsigned threads) {
  std::vector<Unit> units;
  if (!noise_free(base.sensors)) {
    for (std::size_t k = 0; k < indices.size(); ++k) units.push_back({0, {k}});
    return units;
  }
  const std::size_t configs = axes.strategy.size() * std::max<std::size_t>(1, axes.poles.size()) *
                              std::max<std::size_t>(1, axes.lpf_cutoff.size());
  const std::size_t per_onset = configs * axes.duration.size() * axes.direction_deg.size();
  std::map<std::pair<std::size_t, std::size_t>, std::vector<std::size_t>> groups;  // (onset, config) -> slots
  for (std::size_t k = 0; k < indices.size(); ++k)
    groups[{(indices[k] / per_onset) % axes.onset.size(), indices[k] % configs}].push_back(k);
  const std::size_t chunk = std::max<std::size_t>(1, indices.size() / (8 * std::size_t(std::max(1u, threads))));
  for (const auto& [key, slots] : groups)
    for (std::size_t a = 0; a < slots.size(); a += chunk)
      units.push_back({first_tick_at(t_ref + axes.onset[key.first], base.dt),
                       std::vector<std::size_t>(slots.begin() + std::ptrdiff_t(a),
                                                slots.begin() + std::ptrdiff_t(std::min(slots.size(), a + chunk)))});
  return units;
}

}  // namespace

std::vector<SweepCell> run_sweep_cells(const plan::Footsteps& walk, const robot::Robot& robot, const SweepAxes& axes,
                                       const SimConfig& base, const std::vector<std::size_t>& indices,
                                       const SweepOptions& options) {
  const std::size_t total = sweep_size(axes);
  for (std::size_t i : indices)
    if (i >= total) throw InputError("cell " + std::to_string(i) + " is not in a sweep of " + std::to_string(total) + " cells");
  const plan::Plan plan = plan::plan_analytic(walk);
  const double t_ref = reference_onset(plan, axes.reference_step);
  check_sweep_onsets(plan, axes);
  // The decision margins of the walk, shared by every cell (they do not depend on the
  // strategy, poles or LPF): computed once, before the workers start.
  RunOptions run_options;
  run_options.early_stop = options.early_stop;
  if (options.early_stop) {
    const ClosedLoop probe(walk, robot, base);
    run_options.margins = std::make_shared<const DecisionMargins>(walk, plan, robot, base.dt, probe.n_ticks(), 0, true);
  }
  // the envelope's limits are the controller's (capture/schedule.h)
  capture::CaptureLimits limits;
  limits.max_deviation = base.max_deviation;
  limits.lock = base.lock;
  if (base.step_limits) limits.step_limits = react::step_limits(robot);
  if (axes.capturability) limits.max_steps = *axes.capturability;
  const unsigned threads = std::max(1u, options.threads);
  // one plant built here (a model compiled once), copied at the start of every unit
  const std::unique_ptr<Plant> prototype = make_plant(options.plant, robot, walk, base.dt, base.sensors, axes.push_height);
  const std::vector<Unit> units = work_units(axes, base, t_ref, indices, threads);
  std::vector<std::optional<SweepCell>> cells(indices.size());
  std::atomic<std::size_t> next{0}, done{0};
  std::mutex mu;
  std::exception_ptr error;
  const auto stopped = [&] { return options.interrupt && options.interrupt->load() != 0; };
  auto worker = [&]() {
    for (;;) {
      if (stopped()) return;
      const std::size_t u = next.fetch_add(1);
      if (u >= units.size()) return;
      try {
        const Unit& unit = units[u];
        std::optional<ClosedLoop> start_loop;
        std::unique_ptr<Plant> start_plant;
        for (std::size_t slot : unit.slots) {
          if (stopped()) return;
          CellSetup s = cell_setup(axes, base, t_ref, indices[slot]);
          if (!start_loop) {  // the common start of the unit's runs
            start_loop.emplace(walk, robot, s.cfg);
            start_plant = prototype->clone();
            start_loop->start(*start_plant);
            start_loop->run_undisturbed_to(*start_plant, unit.start_tick);
          }
          ClosedLoop loop = *start_loop;
          const std::unique_ptr<Plant> plant = start_plant->clone();
          loop.rebind(*plant);  // the copied plant follows the copied loop's walk (Plant::follow)
          const SimResult res = loop.finish(*plant, s.push, {}, run_options);
          SweepCell& c = s.cell;
          c.poles = res.poles;
          c.recovered = res.recovered;
          c.outcome = res.outcome;
          c.fall_time = res.fall_time;
          c.peak_zmp_deviation = res.peak_zmp_deviation;
          c.modified_steps = int(res.modified_steps.size());
          c.replans = res.replans;
          if (axes.capturability) {
            capture::CaptureLimits cell_limits = limits;  // the timing strategy may also change the step times
            if (c.strategy == Strategy::Timing)
              cell_limits.single_support = {s.cfg.timing.min_single_support, s.cfg.timing.max_single_support};
            c.capturable_steps = capture::push_capturability(walk, plan, robot, s.push, s.cfg.dt, cell_limits);
          }
          cells[slot] = c;
          const std::size_t d = ++done;
          if (options.progress) {
            std::lock_guard<std::mutex> lock(mu);
            options.progress(d);
          }
        }
      } catch (...) {
        std::lock_guard<std::mutex> lock(mu);
        if (!error) error = std::current_exception();
        next = units.size();
        return;
      }
    }
  };
  std::vector<std::thread> pool;
  for (unsigned k = 1; k < threads; ++k) pool.emplace_back(worker);
  worker();
  for (auto& th : pool) th.join();
  if (error) std::rethrow_exception(error);
  std::vector<SweepCell> out;
  out.reserve(indices.size());
  for (auto& c : cells)
    if (c) out.push_back(*c);
  std::sort(out.begin(), out.end(), [](const SweepCell& a, const SweepCell& b) { return a.index < b.index; });
  return out;
}

std::vector<SweepCell> run_sweep(const plan::Footsteps& walk, const robot::Robot& robot, const SweepAxes& axes,
                                 const SimConfig& base, unsigned threads,
                                 const std::function<void(std::size_t, std::size_t)>& progress) {
  const std::size_t total = sweep_size(axes);
  SweepOptions options;
  options.threads = threads;
  if (progress) options.progress = [&](std::size_t d) { progress(d, total); };
  return run_sweep_cells(walk, robot, axes, base, shard_cells(total, Shard{}), options);
}

const char* const kSweepHeader =
    "impulse_ns,onset_s,direction_deg,duration_s,lpf_cutoff_radps,pole1_re,pole2_re,pole3_re,strategy,recovered,"
    "fall_time_s,peak_zmp_deviation_m,modified_steps,replans,feasible,outcome";

std::string sweep_header(const SweepColumns& columns) {
  return std::string(kSweepHeader) + (columns.capturability ? ",capturable_steps" : "");
}

void write_sweep_row(io::CsvWriter& w, const SweepCell& c, const SweepColumns& columns) {
  w.num(c.impulse).num(c.onset).num(c.direction_deg).num(c.duration).num(c.lpf_cutoff);
  for (const auto& p : c.poles) w.num(p.real());
  w.text(to_string(c.strategy)).integer(c.recovered ? 1 : 0);
  if (c.fall_time)
    w.num(*c.fall_time);
  else
    w.text("");
  w.num(c.peak_zmp_deviation).integer(c.modified_steps).integer(c.replans);
  w.integer(c.outcome == Outcome::Infeasible ? 0 : 1).text(to_string(c.outcome));
  if (!columns.capturability) return;
  if (c.capturable_steps)
    w.integer(*c.capturable_steps);
  else
    w.text("");
}

void write_sweep_csv(const std::vector<SweepCell>& cells, io::OutputFile& out, const SweepColumns& columns) {
  io::CsvWriter w(out, sweep_header(columns));
  for (const auto& c : cells) {
    write_sweep_row(w, c, columns);
    w.end_row();
  }
  w.flush();
}

}  // namespace gaitkit::sim
