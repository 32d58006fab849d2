#include "gaitkit/io/time_grid.h"

#include <charconv>
#include <cmath>
#include <cstdlib>
#include <cstring>

#include "gaitkit/io/error.h"

namespace gaitkit::io {

TimeGrid::TimeGrid(double dt) : dt_(dt) {
  if (!(dt > 0) || !std::isfinite(dt)) throw InputError("expected a positive sampling period");
  // shortest decimal of dt in scientific form: "5e-03", "1.25e-03"
  char buf[40];
  const auto r = std::to_chars(buf, buf + sizeof buf, dt, std::chars_format::scientific);
  const std::string s(buf, r.ptr);
  const std::size_t e = s.find('e');
  std::int64_t m = 0;
  int fraction = 0;
  bool seen_point = false;
  for (std::size_t i = 0; i < e; ++i) {
    if (s[i] == '.') {
      seen_point = true;
      continue;
    }
    m = m * 10 + (s[i] - '0');
    fraction += seen_point;
  }
  int places = fraction - std::atoi(s.c_str() + e + 1);
  bool fits = true;
  for (; places < 0 && fits; ++places) fits = !__builtin_mul_overflow(m, std::int64_t(10), &m);
  mantissa_ = m;
  places_ = places;
  exact_ = fits;
}

std::size_t TimeGrid::write(std::int64_t k, char* out) const {
  std::int64_t u = 0;
  if (!exact_ || __builtin_mul_overflow(k, mantissa_, &u)) {
    const auto r = std::to_chars(out, out + 40, double(k) * dt_);
    return std::size_t(r.ptr - out);
  }
  char digits[24];
  const bool negative = u < 0;
  const auto r = std::to_chars(digits, digits + sizeof digits, negative ? -u : u);
  std::size_t n = std::size_t(r.ptr - digits), len = 0;
  if (negative) out[len++] = '-';
  const std::size_t places = std::size_t(places_);
  if (n <= places) {  // 0.00ddd
    out[len++] = '0';
    out[len++] = '.';
    for (std::size_t i = n; i < places; ++i) out[len++] = '0';
    std::memcpy(out + len, digits, n);
    len += n;
  } else {
    std::memcpy(out + len, digits, n - places);
    len += n - places;
    if (places > 0) {
      out[len++] = '.';
      std::memcpy(out + len, digits + n - places, places);
      len += places;
    }
  }
  if (places > 0) {  // no trailing zeros ("0.2", "1")
    while (out[len - 1] == '0') --len;
    if (out[len - 1] == '.') --len;
  }
  return len;
}

std::string TimeGrid::text(std::int64_t k) const {
  char buf[48];
  return std::string(buf, write(k, buf));
}

double TimeGrid::at(std::int64_t k) const {
  char buf[48];
  const std::size_t n = write(k, buf);
  buf[n] = '\0';
  return std::strtod(buf, nullptr);
}

std::optional<std::int64_t> TimeGrid::index(double t) const {
  const double r = t / dt_;
  if (!(std::abs(r) < 9e18)) return std::nullopt;
  const std::int64_t k = std::llround(r);
  if (std::abs(double(k) * dt_ - t) > 1e-9 * dt_) return std::nullopt;
  return k;
}

}  // namespace gaitkit::io
