#include "gaitkit/fit/options.h"

#include <cerrno>
#include <cstdlib>
#include <sstream>

#include "gaitkit/io/error.h"

namespace gaitkit::fit {

namespace {

/// The number at the start of s as std::stod reads it (leading blanks skipped, out of
/// range rejected); nullopt when there is none, or when `whole` and something follows it.
std::optional<double> leading_number(const std::string& s, bool whole) {
  const char* begin = s.c_str();
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(begin, &end);
  if (end == begin || errno == ERANGE) return std::nullopt;
  if (whole && std::size_t(end - begin) != s.size()) return std::nullopt;
  return v;
}

}  // namespace

const char* to_string(ProblemKind p) {
  switch (p) {
    case ProblemKind::Lpf: return "lpf";
    case ProblemKind::Poles: return "poles";
    default: return "joint";
  }
}

ProblemKind problem_from_string(const std::string& s) {
  if (s == "lpf") return ProblemKind::Lpf;
  if (s == "poles") return ProblemKind::Poles;
  if (s == "joint") return ProblemKind::Joint;
  throw InputError("problem: expected lpf, poles or joint, got '" + s + "'");
}

Loss loss_from_string(const std::string& s) {
  Loss l;
  std::string name = s;
  std::optional<double> scale;
  if (const auto c = s.find(':'); c != std::string::npos) {
    name = s.substr(0, c);
    scale = leading_number(s.substr(c + 1), true);
    if (!scale || !(*scale > 0) || !std::isfinite(*scale))
      throw InputError("robust loss: expected a positive scale after ':', got '" + s.substr(c + 1) + "'");
  }
  if (name == "huber") l = {LossKind::Huber, scale.value_or(1.345)};
  else if (name == "cauchy") l = {LossKind::Cauchy, scale.value_or(2.385)};
  else if (name == "none" || name == "trivial" || name == "l2") l = {LossKind::Trivial, 1.0};
  else throw InputError("robust loss: expected huber[:scale], cauchy[:scale] or none, got '" + s + "'");
  return l;
}

std::string to_string(const Loss& l) {
  switch (l.kind) {
    case LossKind::Huber: return "huber";
    case LossKind::Cauchy: return "cauchy";
    default: return "none";
  }
}

LpfTarget lpf_target_from_string(const std::string& s) {
  if (s == "auto") return LpfTarget::Auto;
  if (s == "fext") return LpfTarget::Fext;
  if (s == "pdis") return LpfTarget::Pdis;
  throw InputError("lpf target: expected auto, fext or pdis, got '" + s + "'");
}

JointTargets targets_from_string(const std::string& s) {
  JointTargets t;
  if (s.empty() || s == "auto") return t;
  std::stringstream ss(s);
  std::string item;
  while (std::getline(ss, item, ',')) {
    if (item == "zmp_cmd") t.zmp_cmd = true;
    else if (item == "zmp") t.zmp = true;
    else if (item == "com") t.com = true;
    else throw InputError("joint targets: expected auto or a comma list of zmp_cmd, zmp, com; got '" + item + "'");
  }
  if (t.zmp_cmd && t.zmp) throw InputError("joint targets: zmp_cmd and zmp both predict the ZMP command: choose one");
  return t;
}

void set_window(CommonOptions& opt, const std::string& s) {
  const auto c = s.find(':');
  const std::optional<double> a = c != std::string::npos && c > 0 ? leading_number(s.substr(0, c), false) : std::nullopt;
  const std::optional<double> b =
      c != std::string::npos && c + 1 < s.size() ? leading_number(s.substr(c + 1), false) : std::nullopt;
  if (c == std::string::npos || (c > 0 && !a) || (c + 1 < s.size() && !b))
    throw InputError("time window: expected a:b in seconds (either may be empty), got '" + s + "'");
  const double begin = a.value_or(opt.window_begin), end = b.value_or(opt.window_end);
  if (!(begin < end)) throw InputError("time window: expected a < b, got '" + s + "'");
  opt.window_begin = begin;
  opt.window_end = end;
}

}  // namespace gaitkit::fit
