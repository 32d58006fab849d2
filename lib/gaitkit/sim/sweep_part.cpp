#include "gaitkit/sim/sweep_part.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <map>

#include "gaitkit/io/csv.h"
#include "gaitkit/io/error.h"
#include "gaitkit/plan/footsteps.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/summary.h"

namespace gaitkit::sim {

std::string fnv1a64_hex(std::string_view bytes) {
  std::uint64_t h = 0xcbf29ce484222325ULL;
  for (unsigned char c : bytes) h = (h ^ c) * 0x100000001b3ULL;
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

namespace {

const char* profile_name(Profile p) { return p == Profile::Rectangle ? "rectangle" : p == Profile::HalfSine ? "half-sine" : "csv"; }

io::Json config_json(const SimConfig& c) {
  return {{"dt_s", c.dt},
          {"poles", c.poles ? poles_json(*c.poles) : io::Json(nullptr)},
          {"limit_poles", c.limit_poles},
          {"lpf_cutoff_radps", c.lpf_cutoff},
          {"lock_s", c.lock},
          {"max_deviation_m", c.max_deviation ? io::Json(*c.max_deviation) : io::Json(nullptr)},
          {"fall_distance_m", c.fall_distance},
          {"settle_s", c.settle},
          {"window", c.window},
          {"replan_period_s", c.replan_period},
          {"shift_selector", c.shift_selector},
          {"step_limits", c.step_limits},
          {"timing", {{"min_single_support_s", c.timing.min_single_support},
                      {"max_single_support_s", c.timing.max_single_support},
                      {"weight_m2ps2", c.timing.weight}}},
          {"sensors", sensors_json(c.sensors)}};
}

io::Json axes_json(const SweepAxes& a) {
  io::Json poles = io::Json::array(), strategies = io::Json::array();
  for (const auto& p : a.poles) poles.push_back(poles_json(p));
  for (Strategy s : a.strategy) strategies.push_back(to_string(s));
  io::Json j = {{"impulse_ns", a.impulse},  {"onset_s", a.onset},       {"direction_deg", a.direction_deg},
                {"duration_s", a.duration}, {"lpf_cutoff_radps", a.lpf_cutoff}, {"poles", poles},
                {"strategy", strategies},   {"reference_step", a.reference_step}, {"profile", profile_name(a.profile)},
                {"capturability_max_steps", a.capturability ? io::Json(*a.capturability) : io::Json(nullptr)}};
  if (a.push_height != 0) j["push_height_m"] = a.push_height;  // absent at 0: the fingerprints of earlier sweeps hold
  return j;
}

[[noreturn]] void fail_at(const std::string& source, std::size_t line, const std::string& what) {
  throw InputError(source + ": line " + std::to_string(line) + ": " + what);
}

std::string quoted(std::string_view s) {
  constexpr std::size_t kMax = 40;
  std::string out(s.substr(0, kMax));
  for (char& c : out)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  return "'" + out + (s.size() > kMax ? "...'" : "'");
}

template <class T>
bool parse_whole(std::string_view s, T& v) {
  auto r = std::from_chars(s.data(), s.data() + s.size(), v);
  return !s.empty() && r.ec == std::errc() && r.ptr == s.data() + s.size();
}

std::string part_header(const SweepColumns& columns) { return "cell," + sweep_header(columns); }

// "1, 4, 7, ..." (the first few of the cells)
std::string first_cells(const std::vector<std::size_t>& cells) {
  std::string s;
  for (std::size_t k = 0; k < cells.size() && k < 5; ++k) s += (k ? ", " : "") + std::to_string(cells[k]);
  return cells.size() > 5 ? s + ", ..." : s;
}

}  // namespace

io::Json sweep_identity(const plan::Footsteps& walk, const robot::Robot& robot, const SweepAxes& axes,
                        const SimConfig& base, const io::Json& plant) {
  return {{"schema", kSweepPartSchema},
          {"build", {{"version", build_version()}, {"id", build_id()}}},
          {"plant", plant},
          {"walk", plan::footsteps_to_json(walk)},
          {"robot", robot::robot_to_json(robot)},
          {"axes", axes_json(axes)},
          {"parameters", config_json(base)}};
}

std::string sweep_fingerprint(const plan::Footsteps& walk, const robot::Robot& robot, const SweepAxes& axes,
                              const SimConfig& base, const io::Json& plant) {
  return fnv1a64_hex(sweep_identity(walk, robot, axes, base, plant).dump());
}

std::string sweep_part_text(const SweepPart& part) {
  io::CsvWriter w("# " + std::string(kSweepPartSchema) + " fingerprint=" + part.fingerprint +
                  " cells=" + std::to_string(part.cells) + " shard=" + to_string(part.shard) +
                  " state=" + (part.complete ? "complete" : "partial") + "\n" + part_header(part.columns));
  for (const auto& c : part.rows) {
    w.integer(static_cast<long long>(c.index));
    write_sweep_row(w, c, part.columns);
    w.end_row();
  }
  return w.text();
}

void write_sweep_part(const SweepPart& part, io::OutputFile& out) { out.write(sweep_part_text(part)); }

SweepPart parse_sweep_part(std::string_view text, const std::string& source) {
  SweepPart part;
  part.source = source;
  std::size_t pos = 0, line_no = 0;
  const auto next_line = [&](std::string_view& line) {
    if (pos >= text.size()) return false;
    const std::size_t nl = text.find('\n', pos);
    line = text.substr(pos, nl == std::string_view::npos ? std::string_view::npos : nl - pos);
    pos = nl == std::string_view::npos ? text.size() : nl + 1;
    if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
    ++line_no;
    return true;
  };
  std::string_view line;
  // line 1: # gaitkit.sweeppart/1 fingerprint=... cells=... shard=i/N state=...
  const std::string expected_first = "expected \"# " + std::string(kSweepPartSchema) +
                                     " fingerprint=<16 hex digits> cells=<n> shard=<i>/<N> state=complete|partial\"";
  if (!next_line(line)) fail_at(source, 1, expected_first + ", got an empty file");
  {
    std::vector<std::string_view> tok;
    for (std::size_t a = 0; a < line.size();) {
      const std::size_t b = std::min(line.find(' ', a), line.size());
      if (b > a) tok.push_back(line.substr(a, b - a));
      a = b + 1;
    }
    const auto value = [&](std::size_t k, std::string_view key, std::string_view& v) {
      if (tok.size() <= k || tok[k].substr(0, key.size()) != key) return false;
      v = tok[k].substr(key.size());
      return true;
    };
    std::string_view fp, cells, shard, state;
    const bool ok = tok.size() == 6 && tok[0] == "#" && tok[1] == kSweepPartSchema && value(2, "fingerprint=", fp) &&
                    value(3, "cells=", cells) && value(4, "shard=", shard) && value(5, "state=", state);
    if (!ok) fail_at(source, 1, expected_first + ", got " + quoted(line));
    if (fp.size() != 16 || !std::all_of(fp.begin(), fp.end(), [](char c) { return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'f'); }))
      fail_at(source, 1, "fingerprint: expected 16 hex digits, got " + quoted(fp));
    part.fingerprint = std::string(fp);
    if (!parse_whole(cells, part.cells)) fail_at(source, 1, "cells: expected a number of cells, got " + quoted(cells));
    try {
      part.shard = parse_shard(std::string(shard));
    } catch (const InputError& e) {
      fail_at(source, 1, std::string("shard: ") + e.what());
    }
    if (state != "complete" && state != "partial")
      fail_at(source, 1, "state: expected complete or partial, got " + quoted(state));
    part.complete = state == "complete";
  }
  const bool have_line = next_line(line);
  if (have_line && line == part_header({true})) part.columns.capturability = true;
  else if (!have_line || line != part_header({false}))
    fail_at(source, 2, "expected the header " + part_header({false}) + " (with ,capturable_steps at the end for a sweep --capturability)");
  // rows
  static const char* const kColumns[] = {"cell", "impulse_ns", "onset_s", "direction_deg", "duration_s",
                                         "lpf_cutoff_radps", "pole1_re", "pole2_re", "pole3_re", "strategy",
                                         "recovered", "fall_time_s", "peak_zmp_deviation_m", "modified_steps",
                                         "replans", "feasible", "outcome", "capturable_steps"};
  const std::size_t kFields = sizeof kColumns / sizeof kColumns[0] - (part.columns.capturability ? 0 : 1);
  std::vector<std::string_view> f;
  while (next_line(line)) {
    if (line.empty() && pos >= text.size()) break;
    f.clear();
    for (std::size_t a = 0;;) {
      const std::size_t b = line.find(',', a);
      f.push_back(line.substr(a, b == std::string_view::npos ? std::string_view::npos : b - a));
      if (b == std::string_view::npos) break;
      a = b + 1;
    }
    if (f.size() != kFields)
      fail_at(source, line_no, "expected " + std::to_string(kFields) + " fields, got " + std::to_string(f.size()));
    const auto bad = [&](std::size_t k, const std::string& what) {
      fail_at(source, line_no, std::string(kColumns[k]) + ": " + what + ", got " + quoted(f[k]));
    };
    const auto number = [&](std::size_t k, bool allow_minus_inf = false) {
      double v = 0;
      if (!parse_whole(f[k], v) || !(std::isfinite(v) || (allow_minus_inf && v == -INFINITY))) bad(k, "expected a number");
      return v;
    };
    const auto count = [&](std::size_t k) {
      int v = 0;
      if (!parse_whole(f[k], v) || v < 0) bad(k, "expected a count");
      return v;
    };
    SweepCell c;
    if (!parse_whole(f[0], c.index) || c.index >= part.cells)
      bad(0, "expected a cell index below " + std::to_string(part.cells));
    if (c.index % part.shard.count != part.shard.index)
      fail_at(source, line_no, "cell " + std::to_string(c.index) + " is not in shard " + to_string(part.shard));
    if (!part.rows.empty() && !(c.index > part.rows.back().index))
      fail_at(source, line_no, "cell " + std::to_string(c.index) + " after cell " + std::to_string(part.rows.back().index) +
                                   " (rows by increasing cell)");
    c.impulse = number(1);
    c.onset = number(2);
    c.direction_deg = number(3);
    c.duration = number(4);
    c.lpf_cutoff = number(5);
    for (int p = 0; p < 3; ++p) c.poles[std::size_t(p)] = number(std::size_t(6 + p), true);
    try {
      c.strategy = strategy_from_string(std::string(f[9]));
    } catch (const InputError&) {
      bad(9, "expected combined, feedback, step, none or timing");
    }
    if (f[10] != "0" && f[10] != "1") bad(10, "expected 0 or 1");
    c.recovered = f[10] == "1";
    if (!f[11].empty()) c.fall_time = number(11);
    c.peak_zmp_deviation = number(12);
    c.modified_steps = count(13);
    c.replans = count(14);
    if (f[15] != "0" && f[15] != "1") bad(15, "expected 0 or 1");
    if (f[16] == "recovered") c.outcome = Outcome::Recovered;
    else if (f[16] == "fell") c.outcome = Outcome::Fell;
    else if (f[16] == "infeasible") c.outcome = Outcome::Infeasible;
    else bad(16, "expected recovered, fell or infeasible");
    if ((f[15] == "0") != (c.outcome == Outcome::Infeasible)) bad(15, "disagrees with the outcome " + std::string(f[16]));
    if (c.recovered != (c.outcome == Outcome::Recovered)) bad(10, "disagrees with the outcome " + std::string(f[16]));
    if (part.columns.capturability && !f[17].empty()) c.capturable_steps = count(17);
    part.rows.push_back(c);
  }
  if (part.complete) {
    const std::size_t expected = shard_size(part.cells, part.shard);
    if (part.rows.size() != expected) {
      // the rows are distinct cells of the shard in increasing order: expected - rows are
      // missing; the first few named, walking the shard's cells without listing them all (a
      // part may claim 2^32 cells: fuzz_sweeppart)
      std::vector<std::size_t> missing;
      std::size_t r = 0;
      for (std::size_t i = part.shard.index; i < part.cells && missing.size() <= 5; i += part.shard.count) {
        while (r < part.rows.size() && part.rows[r].index < i) ++r;
        if (r == part.rows.size() || part.rows[r].index != i) missing.push_back(i);
      }
      throw InputError(source + ": state=complete, but " + std::to_string(expected - part.rows.size()) + " cells of shard " +
                       to_string(part.shard) + " are missing (" + first_cells(missing) + ")");
    }
  }
  return part;
}

SweepPart load_sweep_part(const std::string& path) { return parse_sweep_part(io::read_text(path), io::source_name(path)); }

std::vector<SweepCell> merge_sweep_parts(const std::vector<SweepPart>& parts) {
  if (parts.empty()) throw InputError("no parts to merge");
  const SweepPart& first = parts.front();
  std::map<std::size_t, const SweepPart*> by_shard;
  for (const SweepPart& p : parts) {
    if (p.fingerprint != first.fingerprint || p.cells != first.cells)
      throw InputError(p.source + ": a part of another sweep (fingerprint " + p.fingerprint + "; " + first.source +
                       " has " + first.fingerprint + ")");
    if (p.columns.capturability != first.columns.capturability)
      throw InputError(p.source + ": a part " + (p.columns.capturability ? "with" : "without") +
                       " capturable_steps (" + first.source + " is " + (first.columns.capturability ? "with" : "without") +
                       "): a part of another sweep");
    if (p.shard.count != first.shard.count)
      throw InputError(p.source + ": shard " + to_string(p.shard) + ", but " + first.source + " is a shard of " +
                       std::to_string(first.shard.count));
    if (!p.complete)
      throw InputError(p.source + ": shard " + to_string(p.shard) + " is partial (an interrupted run's resume state, " +
                       std::to_string(p.rows.size()) + " of " + std::to_string(shard_size(p.cells, p.shard)) +
                       " cells): finish it first");
    const auto [it, fresh] = by_shard.emplace(p.shard.index, &p);
    if (!fresh)
      throw InputError(p.source + ": shard " + to_string(p.shard) + " again (also in " + it->second->source + ")");
  }
  std::vector<std::string> missing_shards;
  std::vector<std::size_t> missing_cells;
  for (std::size_t i = 0; i < first.shard.count; ++i)
    if (!by_shard.count(i)) missing_shards.push_back(to_string(Shard{i, first.shard.count}));
  if (!missing_shards.empty()) {
    for (std::size_t c = 0; c < first.cells; ++c)
      if (!by_shard.count(c % first.shard.count)) missing_cells.push_back(c);
    std::string names;
    for (std::size_t k = 0; k < missing_shards.size(); ++k) names += (k ? ", " : "") + missing_shards[k];
    throw InputError("missing shard" + std::string(missing_shards.size() > 1 ? "s " : " ") + names + " of the sweep (" +
                     std::to_string(missing_cells.size()) + " cells: " + first_cells(missing_cells) + ")");
  }
  std::vector<SweepCell> cells;
  cells.reserve(first.cells);
  for (const SweepPart& p : parts) cells.insert(cells.end(), p.rows.begin(), p.rows.end());
  std::sort(cells.begin(), cells.end(), [](const SweepCell& a, const SweepCell& b) { return a.index < b.index; });
  return cells;
}

std::vector<SweepCell> resumed_cells(const SweepPart& state, const std::string& fingerprint, std::size_t cells,
                                     const Shard& shard) {
  if (state.fingerprint != fingerprint || state.cells != cells)
    throw InputError(state.source + ": the resume state of another sweep (fingerprint " + state.fingerprint +
                     "; this sweep has " + fingerprint + ")");
  if (!(state.shard == shard))
    throw InputError(state.source + ": the resume state of shard " + to_string(state.shard) + "; this run is shard " +
                     to_string(shard));
  return state.rows;
}

}  // namespace gaitkit::sim
