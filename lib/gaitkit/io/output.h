#pragma once
// Atomic outputs: data goes to "<path>.tmp-XXXXXX" beside the target and is renamed
// over it only by commit(), so a failure never leaves a partial file. Missing parent
// folders are created (and removed again when the output is not committed). Path "-"
// (or /dev/stdout, /dev/fd/1) writes to standard output (committed as it is written). A
// closed reader (`| head`, on stdout or on a pipe named by its path) ends the program
// quietly instead of crashing (see cli.h).
#include <cstdio>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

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
  bool is_stdout() const { return stdout_; }
  const std::string& path() const { return path_; }

 private:
  std::string path_;
  std::string tmp_path_;
  std::FILE* file_ = nullptr;
  bool committed_ = false;
  bool stdout_ = false;
  bool direct_ = false;  ///< not a regular file (a device, a FIFO): written in place
  std::vector<std::string> created_dirs_;  ///< parent folders this output created, outermost first
  void fail_write();
};

/// Whether `path` names standard output ("-", /dev/stdout, /dev/fd/1, /proc/self/fd/1).
bool is_stdout_path(const std::string& path);

/// A file named on the command line: the flag (or argument name) and the path.
using NamedPath = std::pair<std::string, std::string>;

/// InputError (exit 2) when two outputs go to the same place (both to standard output,
/// "-o and --summary both write to standard output", or the same file) or an output would
/// overwrite an input ("-o: walk.json is also the input WALK"). Empty paths are ignored.
void check_outputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs);

/// Convenience: writes the whole text atomically.
void write_file_atomic(const std::string& path, std::string_view text);

/// Thrown when stdout was closed by the reader; cli.h turns it into a quiet exit.
struct BrokenPipe {};

}  // namespace gaitkit::io
