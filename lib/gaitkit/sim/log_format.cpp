#include "gaitkit/sim/log_format.h"

#include "gaitkit/robot/robot_json.h"
#include "gaitkit/sim/closed_loop.h"
#include "gaitkit/sim/summary.h"

namespace gaitkit::sim {

namespace {

using Kind = LogColumn::Kind;

template <auto Member, int Axis>
double axis_of(const Tick& t) {
  return (t.*Member)[Axis];
}
template <auto Wrench, auto Part, int Axis>
double wrench_axis(const Tick& t) {
  return ((t.*Wrench).*Part)[Axis];
}

// "name_{}_unit" with {} replaced by the axis letter.
std::string with_axis(const std::string& pattern, char axis) {
  std::string s = pattern;
  if (const auto at = s.find("{}"); at != std::string::npos) s.replace(at, 2, 1, axis);
  return s;
}

// The columns of one x, y (, z) quantity: name and signal patterns with "{}" for the axis.
template <std::size_t N>
void add(std::vector<LogColumn>& c, const std::string& name, const std::string& signal,
         const std::array<double (*)(const Tick&), N>& get) {
  static constexpr char kAxes[] = {'x', 'y', 'z'};
  for (std::size_t a = 0; a < N; ++a)
    c.push_back({with_axis(name, kAxes[a]), signal.empty() ? "" : with_axis(signal, kAxes[a]), Kind::Number, get[a]});
}
template <auto M>
void pair(std::vector<LogColumn>& c, const std::string& name, const std::string& signal) {
  add<2>(c, name, signal, {&axis_of<M, 0>, &axis_of<M, 1>});
}
template <auto M>
void triple(std::vector<LogColumn>& c, const std::string& name, const std::string& signal) {
  add<3>(c, name, signal, {&axis_of<M, 0>, &axis_of<M, 1>, &axis_of<M, 2>});
}
template <auto W, auto P>
void wrench(std::vector<LogColumn>& c, const std::string& name, const std::string& signal) {
  add<3>(c, name, signal, {&wrench_axis<W, P, 0>, &wrench_axis<W, P, 1>, &wrench_axis<W, P, 2>});
}

std::vector<LogColumn> make_columns() {
  std::vector<LogColumn> c;
  c.push_back({"t_s", "time", Kind::Number, [](const Tick& t) { return t.t; }});
  c.push_back({"phase", "", Kind::Phase});
  c.push_back({"step", "", Kind::Integer, nullptr, [](const Tick& t) { return t.step; }});
  pair<&Tick::ideal_x>(c, "ideal_com_{}_m", "ideal_com_{}");
  pair<&Tick::ideal_v>(c, "ideal_com_v{}_mps", "ideal_com_v{}");
  pair<&Tick::ideal_p>(c, "ideal_zmp_{}_m", "ideal_zmp_{}");
  pair<&Tick::x>(c, "com_{}_m", "com_{}");
  pair<&Tick::v>(c, "com_v{}_mps", "com_v{}");
  pair<&Tick::a>(c, "com_a{}_mps2", "");
  pair<&Tick::p>(c, "zmp_{}_m", "");
  pair<&Tick::p_cmd>(c, "zmp_cmd_{}_m", "zmp_cmd_{}");
  pair<&Tick::p_meas>(c, "zmp_meas_{}_m", "zmp_{}");
  wrench<&Tick::right, &Wrench::force>(c, "rf_f{}_n", "rf_f{}");
  wrench<&Tick::right, &Wrench::torque>(c, "rf_t{}_nm", "rf_t{}");
  wrench<&Tick::left, &Wrench::force>(c, "lf_f{}_n", "lf_f{}");
  wrench<&Tick::left, &Wrench::torque>(c, "lf_t{}_nm", "lf_t{}");
  triple<&Tick::imu>(c, "imu_a{}_mps2", "imu_a{}");
  triple<&Tick::push>(c, "push_f{}_n", "");  // held over the tick: the profile's mean over it
  triple<&Tick::fext_raw>(c, "fext_raw_{}_n", "");
  triple<&Tick::fext>(c, "fext_{}_n", "fext_{}");
  pair<&Tick::p_dis>(c, "pdis_{}_m", "pdis_{}");
  pair<&Tick::x_dis>(c, "xdis_{}_m", "xdis_{}");
  pair<&Tick::xdot_dis>(c, "xdotdis_{}_mps", "xdotdis_{}");
  pair<&Tick::z_dis>(c, "zdis_{}_m", "");
  pair<&Tick::selector>(c, "selector_{}_m", "");
  pair<&Tick::alpha>(c, "alpha_{}", "");
  c.push_back({"target_step", "", Kind::Integer, nullptr, [](const Tick& t) { return t.target_step; }});
  pair<&Tick::target>(c, "target_{}_m", "");
  return c;
}

}  // namespace

const std::vector<LogColumn>& log_columns() {
  static const std::vector<LogColumn> columns = make_columns();
  return columns;
}

const std::string& log_header() {
  static const std::string header = [] {
    std::string h;
    for (const auto& c : log_columns()) h += (h.empty() ? "" : ",") + c.name;
    return h;
  }();
  return header;
}

const LogColumn* log_column_of_signal(const std::string& signal) {
  for (const auto& c : log_columns())
    if (!signal.empty() && c.signal == signal) return &c;
  return nullptr;
}

const LogColumn* log_column_named(const std::string& name) {
  for (const auto& c : log_columns())
    if (c.name == name) return &c;
  return nullptr;
}

void write_log_cell(io::CsvWriter& w, const LogColumn& c, const Tick& t) {
  switch (c.kind) {
    case Kind::Number: w.num(c.number(t)); break;
    case Kind::Integer: w.integer(c.integer(t)); break;
    case Kind::Phase: w.text(plan::to_string(t.phase)); break;
  }
}

void write_log_row(io::CsvWriter& w, const Tick& t) {
  for (const auto& c : log_columns()) write_log_cell(w, c, t);
  w.end_row();
}

io::Json execution_json(const SimResult& r, const io::Json& walk_extra) {
  io::Json times = io::Json::array();
  for (double t : r.replan_times) times.push_back(t);
  return {{"walk", plan::footsteps_to_json(r.final_walk, walk_extra)}, {"replan_times_s", times}};
}

io::Json log_meta_json(const plan::Footsteps& walk, const robot::Robot& robot, const std::optional<SimPush>& push,
                       const SimConfig& cfg, const SimResult& r, const io::Json& walk_extra) {
  return {{"schema", "gaitkit.simlog/1"},
          {"dt_s", cfg.dt},
          {"columns", log_header()},
          {"robot", robot::robot_to_json(robot)},
          {"walk", plan::footsteps_to_json(walk, walk_extra)},
          {"sensors", sensors_json(cfg.sensors)},
          {"controller", controller_json(cfg, r.poles)},
          {"push", push ? sim_push_to_json(*push) : io::Json(nullptr)},
          {"executed", execution_json(r, walk_extra)}};
}

}  // namespace gaitkit::sim
