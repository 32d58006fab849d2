#include "gaitkit/fit/log.h"

#include <charconv>
#include <cmath>
#include <filesystem>
#include <sstream>
#include <unordered_map>

#include "gaitkit/io/error.h"
#include "gaitkit/io/text.h"
#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/log_format.h"

namespace gaitkit::fit {

namespace {

using Q = Quantity;

// The canonical signals; the gait-sim column of each comes from the log format
// (sim/log_format.h), which lists every column once.
struct SignalBase {
  const char* name;
  Quantity quantity;
  const char* description;
};
const std::array<SignalBase, kSignalCount> kSignalBase{{
    {"time", Q::Time, "sample time"},
    {"rf_fx", Q::Force, "right ankle force x"},
    {"rf_fy", Q::Force, "right ankle force y"},
    {"rf_fz", Q::Force, "right ankle force z"},
    {"rf_tx", Q::Torque, "right ankle torque x"},
    {"rf_ty", Q::Torque, "right ankle torque y"},
    {"rf_tz", Q::Torque, "right ankle torque z"},
    {"lf_fx", Q::Force, "left ankle force x"},
    {"lf_fy", Q::Force, "left ankle force y"},
    {"lf_fz", Q::Force, "left ankle force z"},
    {"lf_tx", Q::Torque, "left ankle torque x"},
    {"lf_ty", Q::Torque, "left ankle torque y"},
    {"lf_tz", Q::Torque, "left ankle torque z"},
    {"imu_ax", Q::Acceleration, "IMU base acceleration x"},
    {"imu_ay", Q::Acceleration, "IMU base acceleration y"},
    {"imu_az", Q::Acceleration, "IMU base acceleration z (gravity removed)"},
    {"com_x", Q::Length, "COG position x"},
    {"com_y", Q::Length, "COG position y"},
    {"com_vx", Q::Velocity, "COG velocity x"},
    {"com_vy", Q::Velocity, "COG velocity y"},
    {"ideal_com_x", Q::Length, "ideal COG x"},
    {"ideal_com_y", Q::Length, "ideal COG y"},
    {"ideal_com_vx", Q::Velocity, "ideal COG velocity x"},
    {"ideal_com_vy", Q::Velocity, "ideal COG velocity y"},
    {"ideal_zmp_x", Q::Length, "ideal ZMP x"},
    {"ideal_zmp_y", Q::Length, "ideal ZMP y"},
    {"zmp_cmd_x", Q::Length, "commanded ZMP x"},
    {"zmp_cmd_y", Q::Length, "commanded ZMP y"},
    {"zmp_x", Q::Length, "measured ZMP x"},
    {"zmp_y", Q::Length, "measured ZMP y"},
    {"fext_x", Q::Force, "filtered external force x (25)"},
    {"fext_y", Q::Force, "filtered external force y (25)"},
    {"fext_z", Q::Force, "filtered external force z (25)"},
    {"pdis_x", Q::Length, "ZMP equivalent of the filtered force x (26)-(27)"},
    {"pdis_y", Q::Length, "ZMP equivalent of the filtered force y (26)-(27)"},
    {"xdis_x", Q::Length, "COG disturbance x"},
    {"xdis_y", Q::Length, "COG disturbance y"},
    {"xdotdis_x", Q::Velocity, "COG velocity disturbance x"},
    {"xdotdis_y", Q::Velocity, "COG velocity disturbance y"},
}};

const std::array<SignalInfo, kSignalCount>& signal_table() {
  static const std::array<SignalInfo, kSignalCount> table = [] {
    std::array<SignalInfo, kSignalCount> t{};
    for (int i = 0; i < kSignalCount; ++i) {
      const SignalBase& b = kSignalBase[std::size_t(i)];
      const sim::LogColumn* c = sim::log_column_of_signal(b.name);
      t[std::size_t(i)] = {b.name, b.quantity, c ? c->name.c_str() : "", b.description};
    }
    return t;
  }();
  return table;
}

struct Unit {
  const char* name;
  double factor;
};

const std::vector<Unit>& units_of(Q q) {
  static const std::vector<Unit> time{{"s", 1}, {"ms", 1e-3}, {"us", 1e-6}};
  static const std::vector<Unit> length{{"m", 1}, {"cm", 1e-2}, {"mm", 1e-3}};
  static const std::vector<Unit> velocity{{"m/s", 1}, {"mps", 1}, {"cm/s", 1e-2}, {"mm/s", 1e-3}};
  static const std::vector<Unit> acc{{"m/s^2", 1}, {"m/s2", 1}, {"mps2", 1}, {"mm/s^2", 1e-3}, {"g0", 9.80665}};
  static const std::vector<Unit> force{{"N", 1}, {"n", 1}, {"kN", 1e3}};
  static const std::vector<Unit> torque{{"Nm", 1}, {"N.m", 1}, {"nm", 1}, {"Nmm", 1e-3}, {"N.mm", 1e-3}, {"kNm", 1e3}};
  switch (q) {
    case Q::Time: return time;
    case Q::Length: return length;
    case Q::Velocity: return velocity;
    case Q::Acceleration: return acc;
    case Q::Force: return force;
    default: return torque;
  }
}

std::string trim(std::string_view s) { return std::string(io::trim(s)); }

std::string describe(const Log& log, std::size_t row, int sig) {
  std::ostringstream o;
  o << log.source << ": line " << log.line[row] << " (data row " << row + 1 << "), column '" << log.column[sig]
    << "' (signal " << signal_table()[sig].name << ")";
  return o.str();
}

}  // namespace

const SignalInfo& signal_info(Sig s) { return signal_table()[static_cast<int>(s)]; }

std::optional<Sig> signal_from_name(const std::string& name) {
  for (int i = 0; i < kSignalCount; ++i)
    if (name == signal_table()[i].name) return static_cast<Sig>(i);
  return std::nullopt;
}

std::optional<double> unit_factor(Quantity q, const std::string& unit) {
  for (const auto& u : units_of(q))
    if (unit == u.name) return u.factor;
  return std::nullopt;
}

std::string unit_names(Quantity q) {
  std::string s;
  for (const auto& u : units_of(q)) s += (s.empty() ? "" : ", ") + std::string(u.name);
  return s;
}

LogMap gait_sim_map() {
  LogMap m;
  for (int i = 0; i < kSignalCount; ++i) m.columns[i] = ColumnSpec{signal_table()[i].sim_column, 1.0};
  return m;
}

namespace {

// "column[:unit][*scale]" for signal `sig`; `where` prefixes messages.
ColumnSpec parse_spec(const std::string& text, Sig sig, const std::string& where) {
  std::string s = text;
  double scale = 1;
  if (const auto star = s.rfind('*'); star != std::string::npos) {
    const std::string num = trim(s.substr(star + 1));
    const auto r = std::from_chars(num.data(), num.data() + num.size(), scale);
    if (r.ec != std::errc() || r.ptr != num.data() + num.size() || !std::isfinite(scale) || scale == 0)
      throw InputError(where + ": expected a non-zero number after '*', got '" + num + "'");
    s = s.substr(0, star);
  }
  std::string unit;
  if (const auto colon = s.rfind(':'); colon != std::string::npos) {
    unit = trim(s.substr(colon + 1));
    s = s.substr(0, colon);
  }
  ColumnSpec c;
  c.column = trim(s);
  if (c.column.empty()) throw InputError(where + ": empty column name");
  const Quantity q = signal_info(sig).quantity;
  double f = 1;
  if (!unit.empty()) {
    const auto u = unit_factor(q, unit);
    if (!u) throw InputError(where + ": unknown unit '" + unit + "' (expected one of " + unit_names(q) + ")");
    f = *u;
  }
  c.factor = f * scale;
  return c;
}

std::string known_signals() {
  std::string s;
  for (const auto& k : signal_table()) s += (s.empty() ? "" : ", ") + std::string(k.name);
  return s;
}

}  // namespace

LogMap parse_map_option(const std::string& text) {
  LogMap m;
  m.source = "--map";
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    item = trim(item);
    if (item.empty()) continue;
    const auto eq = item.find('=');
    if (eq == std::string::npos) throw InputError("--map: '" + item + "': expected signal=column[:unit][*scale]");
    const std::string name = trim(item.substr(0, eq));
    const auto sig = signal_from_name(name);
    if (!sig) throw InputError("--map: unknown signal '" + name + "' (known: " + known_signals() + ")");
    m.columns[static_cast<int>(*sig)] = parse_spec(item.substr(eq + 1), *sig, "--map: " + name);
  }
  if (!m.columns[0]) throw InputError("--map: the time signal is not mapped (add time=COLUMN[:unit])");
  return m;
}

LogMap map_from_document(const io::Document& doc) {
  const io::Node root(doc);
  LogMap m;
  m.source = doc.source;
  if (root.has("delimiter")) {
    const std::string d = root["delimiter"].string();
    if (d.size() != 1) root["delimiter"].fail("expected one character");
    m.delimiter = d == "\\t" ? '\t' : d[0];
  }
  const io::Node cols = root["columns"];
  for (const auto& [key, value] : cols.json().items()) {
    const io::Node n = cols[key];
    const auto sig = signal_from_name(key);
    if (!sig) n.fail("unknown signal '" + key + "' (known: " + known_signals() + ")");
    ColumnSpec c;
    if (n.is_string()) {
      c.column = n.string();
    } else {
      c.column = n["column"].string();
      const Quantity q = signal_info(*sig).quantity;
      if (n.has("unit")) {
        const auto u = unit_factor(q, n["unit"].string());
        if (!u) n["unit"].fail("unknown unit '" + n["unit"].string() + "' (expected one of " + unit_names(q) + ")");
        c.factor = *u;
      }
      if (n.has("scale")) {
        const double s = n["scale"].number();
        if (s == 0) n["scale"].fail("expected a non-zero number");
        c.factor *= s;
      }
    }
    if (c.column.empty()) n.fail("expected a column name");
    m.columns[static_cast<int>(*sig)] = c;
  }
  if (!m.columns[0]) cols.fail("the time signal is not mapped");
  return m;
}

LogMap load_map(const std::string& file_or_inline) {
  if (file_or_inline.find('=') != std::string::npos) return parse_map_option(file_or_inline);
  return map_from_document(io::load_document(file_or_inline, "logmap"));
}

const std::vector<double>& Log::require(Sig s, const std::string& who) const {
  const int i = static_cast<int>(s);
  if (data[i].empty()) {
    std::string msg = source + ": column '" + (column[i].empty() ? std::string("?") : column[i]) + "' (signal " +
                      signal_table()[i].name + ", " + signal_table()[i].description + ") ";
    msg += column[i].empty() ? "is not mapped" : "is missing from the header (line 1)";
    throw InputError(msg + "; needed by " + who);
  }
  if (bad_row[i]) throw InputError(describe(*this, *bad_row[i], i) + ": not a finite number: '" + bad_text[i] + "'");
  return data[i];
}

Log parse_log(const std::string& text, const std::string& source, const LogMap& map) {
  Log log;
  log.source = source;
  std::size_t pos = 0, line_no = 0;
  auto next_line = [&](std::string_view& out) {
    while (pos < text.size()) {
      const std::size_t e = text.find('\n', pos);
      const std::size_t end = e == std::string::npos ? text.size() : e;
      out = std::string_view(text).substr(pos, end - pos);
      pos = end + 1;
      ++line_no;
      const std::string_view t = io::trim(out);
      if (t.empty() || t.front() == '#') continue;
      return true;
    }
    return false;
  };
  std::string_view header;
  if (!next_line(header)) throw InputError(source + ": empty file (no header line)");
  const std::size_t header_line = line_no;
  std::unordered_map<std::string, int> col_index;
  std::vector<std::string> names;
  {
    std::size_t a = 0;
    while (true) {
      const std::size_t b = header.find(map.delimiter, a);
      names.push_back(trim(header.substr(a, b == std::string::npos ? std::string::npos : b - a)));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    for (std::size_t i = 0; i < names.size(); ++i) col_index.emplace(names[i], int(i));
  }
  // which field feeds which signal
  std::vector<std::pair<int, int>> wanted;  // field index, signal
  for (int s = 0; s < kSignalCount; ++s) {
    if (!map.columns[s]) continue;
    log.column[s] = map.columns[s]->column;
    const auto it = col_index.find(map.columns[s]->column);
    if (it != col_index.end()) wanted.push_back({it->second, s});
  }
  if (!map.columns[0] || log.column[0].empty() || col_index.find(log.column[0]) == col_index.end())
    throw InputError(source + ": line " + std::to_string(header_line) + ": no time column '" + log.column[0] +
                     "' in the header (map: " + map.source + ")");
  std::sort(wanted.begin(), wanted.end());
  std::vector<bool> present(kSignalCount, false);
  for (const auto& w : wanted) present[w.second] = true;
  const std::size_t estimate = std::count(text.begin(), text.end(), '\n') + 1;
  for (int s = 0; s < kSignalCount; ++s)
    if (present[s]) log.data[s].reserve(estimate);
  log.line.reserve(estimate);

  std::string_view row;
  std::vector<std::string_view> fields;
  fields.reserve(names.size());
  while (next_line(row)) {
    fields.clear();
    std::size_t a = 0;
    while (true) {
      const std::size_t b = row.find(map.delimiter, a);
      fields.push_back(row.substr(a, b == std::string::npos ? std::string::npos : b - a));
      if (b == std::string::npos) break;
      a = b + 1;
    }
    const std::size_t r = log.line.size();
    log.line.push_back(line_no);
    if (fields.size() != names.size())
      throw InputError(source + ": line " + std::to_string(line_no) + " (data row " + std::to_string(r + 1) +
                       "): expected " + std::to_string(names.size()) + " fields as in the header, got " +
                       std::to_string(fields.size()));
    for (const auto& [fi, s] : wanted) {
      const std::string_view f = io::trim(fields[fi]);
      double v = NAN;
      const auto res = std::from_chars(f.data(), f.data() + f.size(), v);
      const bool ok = res.ec == std::errc() && res.ptr == f.data() + f.size() && std::isfinite(v);
      if (!ok) {
        if (s == 0) {
          log.rows = r + 1;
          throw InputError(describe(log, r, s) + ": not a finite number: '" + std::string(f) + "'");
        }
        if (!log.bad_row[s]) {
          log.bad_row[s] = r;
          log.bad_text[s] = std::string(f);
        }
        v = NAN;
      }
      log.data[s].push_back(v * map.columns[s]->factor);
    }
    const auto& t = log.data[0];
    if (r > 0 && !(t[r] > t[r - 1])) {
      std::ostringstream o;
      o.precision(17);
      o << describe(log, r, 0) << ": time not increasing (" << t[r] << " s after " << t[r - 1] << " s)";
      throw InputError(o.str());
    }
  }
  log.rows = log.line.size();
  if (log.rows < 3) throw InputError(source + ": expected at least 3 data rows, got " + std::to_string(log.rows));
  return log;
}

void read_sidecar(const std::string& path, Log& log) { read_sidecar(io::load_document(path, ""), log); }

void read_sidecar(const io::Document& doc, Log& log) {
  const std::string path = doc.source;
  const io::Node root(doc);
  if (!root.is_object()) root.fail("expected a gaitkit.simlog/1 object");
  if (!root.has("schema") || !root["schema"].is_string() || root["schema"].string() != "gaitkit.simlog/1")
    io::fail(doc.source, io::Json::json_pointer("/schema"), "expected \"gaitkit.simlog/1\"");
  // Only the robot and the walk: the controller block holds the parameters being fitted.
  if (!log.robot && root.has("robot")) {
    log.robot = robot::robot_from_document(
        io::parse_document(root["robot"].json().dump(), doc.source + " (robot)", "robot"));
    log.robot_source = path;
  }
  if (!log.walk && root.has("walk")) {
    log.walk = plan::footsteps_from_document(
        io::parse_document(root["walk"].json().dump(), doc.source + " (walk)", "footsteps"));
    log.walk_source = path;
  }
  if (root.has("executed")) {
    const io::Node ex = root["executed"];
    if (!ex.is_object()) ex.fail("expected an object {\"walk\": ..., \"replan_times_s\": [...]}");
    if (ex.has("walk"))
      log.executed_walk = plan::footsteps_from_document(
          io::parse_document(ex["walk"].json().dump(), doc.source + " (executed walk)", "footsteps"));
    if (ex.has("replan_times_s")) {
      const io::Node times = ex["replan_times_s"];
      if (!times.is_array()) times.fail("expected an array of times in s");
      for (std::size_t i = 0; i < times.size(); ++i) log.replan_times.push_back(times[i].number());
    }
  }
}

Log read_log(const std::string& path, const ReadOptions& opt) {
  const LogMap sim_map = gait_sim_map();
  Log log = parse_log(io::read_text(path), io::source_name(path), opt.map ? *opt.map : sim_map);
  if (opt.robot) log.robot = opt.robot, log.robot_source = opt.robot_source;
  if (opt.walk) log.walk = opt.walk, log.walk_source = opt.walk_source;
  const std::string side = path + ".meta.json";
  std::error_code ec;
  if (opt.sidecar && path != "-" && std::filesystem::exists(side, ec)) read_sidecar(side, log);
  return log;
}

Log log_from_ticks(const std::vector<sim::Tick>& ticks, const robot::Robot& robot, const plan::Footsteps& walk,
                   const std::string& source, const plan::Footsteps* executed, const std::vector<double>& replan_times) {
  Log log;
  log.source = source;
  log.rows = ticks.size();
  const LogMap m = gait_sim_map();
  for (int s = 0; s < kSignalCount; ++s) {
    log.column[s] = m.columns[s]->column;
    log.data[s].reserve(ticks.size());
  }
  std::array<const sim::LogColumn*, kSignalCount> col{};
  for (int s = 0; s < kSignalCount; ++s) col[std::size_t(s)] = sim::log_column_of_signal(signal_table()[std::size_t(s)].name);
  for (std::size_t k = 0; k < ticks.size(); ++k) {
    for (int s = 0; s < kSignalCount; ++s) log.data[s].push_back(col[std::size_t(s)]->number(ticks[k]));
    log.line.push_back(k + 2);
  }
  log.robot = robot;
  log.walk = walk;
  log.robot_source = log.walk_source = "memory";
  if (executed) log.executed_walk = *executed, log.replan_times = replan_times;
  return log;
}

std::string log_to_csv(const Log& log) {
  std::string out;
  std::vector<int> cols;
  for (int s = 0; s < kSignalCount; ++s)
    if (log.has(static_cast<Sig>(s))) cols.push_back(s);
  for (std::size_t i = 0; i < cols.size(); ++i) out += (i ? "," : "") + std::string(signal_table()[cols[i]].sim_column);
  out += '\n';
  char tmp[32];
  for (std::size_t k = 0; k < log.rows; ++k) {
    for (std::size_t i = 0; i < cols.size(); ++i) {
      if (i) out += ',';
      const auto r = std::to_chars(tmp, tmp + sizeof tmp, log.data[cols[i]][k]);
      out.append(tmp, r.ptr);
    }
    out += '\n';
  }
  return out;
}

}  // namespace gaitkit::fit
