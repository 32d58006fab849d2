#pragma once
// Times on a sampling grid, t_k = k dt, written exactly at dt's precision: with dt read as
// its shortest decimal (0.005 = 5e-3), k dt is the decimal k * 5e-3, so sample 35 is
// "0.175", never the 0.17500000000000002 of the floating-point product. The shared
// formatting of every time column (trajectory CSV, simulation log) and reported instant
// (fall_time_s).
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

namespace gaitkit::io {

class TimeGrid {
 public:
  /// dt > 0 and finite (InputError otherwise).
  explicit TimeGrid(double dt);
  double dt() const { return dt_; }
  /// Writes k dt as a decimal into `out` (at least 40 chars), returns the length. When
  /// the decimal does not fit 64 bits (dt of 17 significant digits and a large k), the
  /// shortest round-trip form of k * dt.
  std::size_t write(std::int64_t k, char* out) const;
  std::string text(std::int64_t k) const;
  /// The double nearest to the decimal k dt.
  double at(std::int64_t k) const;
  /// k when t is k dt up to rounding (1e-9 dt), else nullopt.
  std::optional<std::int64_t> index(double t) const;

 private:
  double dt_;
  std::int64_t mantissa_ = 0;  ///< dt = mantissa_ * 10^-places_
  int places_ = 0;
  bool exact_ = false;
};

}  // namespace gaitkit::io
