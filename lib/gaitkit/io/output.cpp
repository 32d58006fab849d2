#include "gaitkit/io/output.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <sys/stat.h>
#include <unistd.h>

#include "gaitkit/io/error.h"

namespace gaitkit::io {

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  if (path_ == "-") {
    file_ = stdout;
    return;
  }
  // A device or a pipe (/dev/null, /dev/stdout, a FIFO) is written directly: renaming a
  // temporary file over it would replace it.
  struct stat st;
  if (::stat(path_.c_str(), &st) == 0 && !S_ISREG(st.st_mode)) {
    file_ = std::fopen(path_.c_str(), "wb");
    if (!file_) throw InputError(path_ + ": cannot open output: " + std::strerror(errno));
    direct_ = true;
    return;
  }
  tmp_path_ = path_ + ".tmp-XXXXXX";
  int fd = ::mkstemp(tmp_path_.data());
  if (fd < 0) throw InputError(path_ + ": cannot create output file: " + std::strerror(errno));
  file_ = ::fdopen(fd, "wb");
  if (!file_) {
    ::close(fd);
    ::unlink(tmp_path_.c_str());
    throw InputError(path_ + ": cannot open output file: " + std::strerror(errno));
  }
}

OutputFile::~OutputFile() {
  if (is_stdout()) {
    if (!committed_) std::fflush(stdout);
    return;
  }
  if (direct_) {
    if (file_) std::fclose(file_);
    return;
  }
  if (file_) std::fclose(file_);
  if (!committed_) ::unlink(tmp_path_.c_str());
}

void OutputFile::write(std::string_view data) {
  if (data.empty()) return;
  if (std::fwrite(data.data(), 1, data.size(), file_) != data.size()) {
    if (is_stdout() && errno == EPIPE) throw BrokenPipe{};
    throw InputError(path_ + ": write error: " + std::strerror(errno));
  }
}

void OutputFile::commit() {
  if (committed_) return;
  if (std::fflush(file_) != 0) {
    if (is_stdout() && errno == EPIPE) throw BrokenPipe{};
    throw InputError(path_ + ": write error: " + std::strerror(errno));
  }
  committed_ = true;
  if (is_stdout()) return;
  if (direct_) {
    std::fclose(file_);
    file_ = nullptr;
    return;
  }
  ::fsync(::fileno(file_));
  std::fclose(file_);
  file_ = nullptr;
  // mkstemp creates 0600; give the file the usual permissions.
  mode_t mask = ::umask(0);
  ::umask(mask);
  ::chmod(tmp_path_.c_str(), 0666 & ~mask);
  if (std::rename(tmp_path_.c_str(), path_.c_str()) != 0) {
    int e = errno;
    ::unlink(tmp_path_.c_str());
    throw InputError(path_ + ": cannot write output file: " + std::strerror(e));
  }
}

void write_file_atomic(const std::string& path, std::string_view text) {
  OutputFile f(path);
  f.write(text);
  f.commit();
}

}  // namespace gaitkit::io
