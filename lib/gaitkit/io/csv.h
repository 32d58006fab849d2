#pragma once
// Streaming CSV writer: numbers are written with std::to_chars (shortest representation
// that round-trips a double exactly), rows are buffered and flushed in large blocks.
#include <charconv>
#include <string>
#include <string_view>

#include "gaitkit/io/output.h"
#include "gaitkit/io/time_grid.h"

namespace gaitkit::io {

class CsvWriter {
 public:
  /// Writes the header row immediately (column names carry units: `t_s,com_x_m,...`).
  CsvWriter(OutputFile& out, std::string_view header);
  /// In memory: the text is kept (text()), flush() does nothing.
  explicit CsvWriter(std::string_view header);
  ~CsvWriter() = default;

  CsvWriter& num(double v);     ///< round-trip shortest form; NaN/inf written as "nan"/"inf"
  CsvWriter& text(std::string_view s);
  /// A time: k dt at dt's precision when t is on the grid (time_grid.h), else num(t).
  CsvWriter& time(const TimeGrid& grid, double t);
  CsvWriter& integer(long long v);
  void end_row();
  void flush();  ///< also called by end_row when the buffer is large
  const std::string& text() const { return buf_; }  ///< in memory: everything written

 private:
  void sep();
  OutputFile* out_;
  std::string buf_;
  bool row_started_ = false;
};

}  // namespace gaitkit::io
