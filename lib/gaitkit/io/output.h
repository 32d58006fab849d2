#pragma once
// Atomic outputs: data goes to "<path>.tmp-XXXXXX" beside the target and is renamed
// over it only by commit(), so a failure never leaves a partial file. Path "-" writes
// to standard output (committed as it is written). A closed stdout (`| head`) ends the
// program quietly instead of crashing (see cli.h).
#include <cstdio>
#include <string>
#include <string_view>

namespace gaitkit::io {

class OutputFile {
 public:
  explicit OutputFile(std::string path);
  ~OutputFile();  ///< removes the temporary file unless committed
  OutputFile(const OutputFile&) = delete;
  OutputFile& operator=(const OutputFile&) = delete;

  void write(std::string_view data);
  /// Flushes, fsyncs and renames into place. Throws InputError on I/O failure.
  void commit();
  bool is_stdout() const { return path_ == "-"; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string tmp_path_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
  bool direct_ = false;  ///< not a regular file (a device, a FIFO): written in place
};

/// Convenience: writes the whole text atomically.
void write_file_atomic(const std::string& path, std::string_view text);

/// Thrown when stdout was closed by the reader; cli.h turns it into a quiet exit.
struct BrokenPipe {};

}  // namespace gaitkit::io
