#include "gaitkit/io/csv.h"

#include <cmath>

namespace gaitkit::io {

namespace {
constexpr std::size_t kFlushBytes = 1 << 16;
}

CsvWriter::CsvWriter(OutputFile& out, std::string_view header) : out_(&out) {
  buf_.reserve(kFlushBytes + 4096);
  buf_.append(header);
  buf_.push_back('\n');
}

CsvWriter::CsvWriter(std::string_view header) : out_(nullptr) {
  buf_.append(header);
  buf_.push_back('\n');
}

void CsvWriter::sep() {
  if (row_started_) buf_.push_back(',');
  row_started_ = true;
}

CsvWriter& CsvWriter::num(double v) {
  sep();
  char tmp[32];
  auto r = std::to_chars(tmp, tmp + sizeof tmp, v);  // shortest round-trip form
  buf_.append(tmp, r.ptr);
  return *this;
}

CsvWriter& CsvWriter::integer(long long v) {
  sep();
  char tmp[24];
  auto r = std::to_chars(tmp, tmp + sizeof tmp, v);
  buf_.append(tmp, r.ptr);
  return *this;
}

CsvWriter& CsvWriter::time(const TimeGrid& grid, double t) {
  const std::optional<std::int64_t> k = grid.index(t);
  if (!k) return num(t);
  sep();
  char tmp[48];
  buf_.append(tmp, grid.write(*k, tmp));
  return *this;
}

CsvWriter& CsvWriter::text(std::string_view s) {
  sep();
  buf_.append(s);
  return *this;
}

void CsvWriter::end_row() {
  buf_.push_back('\n');
  row_started_ = false;
  if (out_ && buf_.size() >= kFlushBytes) flush();
}

void CsvWriter::flush() {
  if (!out_) return;
  out_->write(buf_);
  buf_.clear();
}

}  // namespace gaitkit::io
