#include "gaitkit/io/output.h"

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <sys/stat.h>
#include <unistd.h>

#include "gaitkit/io/error.h"

namespace gaitkit::io {

bool is_stdout_path(const std::string& path) {
  return path == "-" || path == "/dev/stdout" || path == "/dev/fd/1" || path == "/proc/self/fd/1";
}

namespace {

// Identity of an existing file, or of standard output for its names.
struct FileId {
  bool known = false;
  dev_t dev = 0;
  ino_t ino = 0;
  bool regular = false;
  bool operator==(const FileId& o) const { return known && o.known && dev == o.dev && ino == o.ino; }
};

FileId file_id(const std::string& path) {
  struct stat st;
  FileId id;
  if (is_stdout_path(path) ? ::fstat(STDOUT_FILENO, &st) == 0 : ::stat(path.c_str(), &st) == 0) {
    id.known = true;
    id.dev = st.st_dev;
    id.ino = st.st_ino;
    id.regular = S_ISREG(st.st_mode);
  }
  return id;
}

std::string lexical(const std::string& path) {
  std::error_code ec;
  const std::filesystem::path p = std::filesystem::absolute(path, ec);
  return ec ? path : p.lexically_normal().string();
}

}  // namespace

void check_outputs(const std::vector<NamedPath>& outputs, const std::vector<NamedPath>& inputs) {
  for (std::size_t i = 0; i < outputs.size(); ++i) {
    const auto& [flag, path] = outputs[i];
    if (path.empty() || path == "/dev/null") continue;
    const FileId id = file_id(path);
    for (std::size_t j = i + 1; j < outputs.size(); ++j) {
      const auto& [flag2, path2] = outputs[j];
      if (path2.empty() || path2 == "/dev/null") continue;
      if (is_stdout_path(path) && is_stdout_path(path2))
        throw InputError(flag + " and " + flag2 + " both write to standard output: give one of them a file");
      if (lexical(path) == lexical(path2) || (id == file_id(path2) && id.regular))
        throw InputError(flag + " and " + flag2 + " both write " + path + ": give them different files");
    }
    if (is_stdout_path(path)) continue;
    for (const auto& [in_flag, in_path] : inputs) {
      if (in_path.empty() || in_path == "-") continue;
      if (lexical(path) == lexical(in_path) || (id == file_id(in_path) && id.regular))
        throw InputError(flag + ": " + path + " is also the input " + in_flag + " (it would be overwritten)");
    }
  }
}

OutputFile::OutputFile(std::string path) : path_(std::move(path)) {
  if (is_stdout_path(path_)) {
    file_ = stdout;
    stdout_ = true;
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
  // Missing parent folders are created, outermost first (and removed if not committed).
  std::vector<std::filesystem::path> missing;
  for (std::filesystem::path d = std::filesystem::path(path_).parent_path(); !d.empty() && !std::filesystem::exists(d);
       d = d.parent_path())
    missing.insert(missing.begin(), d);
  for (const auto& d : missing) {
    std::error_code ec;
    if (!std::filesystem::create_directory(d, ec) && ec) {
      for (auto it = created_dirs_.rbegin(); it != created_dirs_.rend(); ++it) ::rmdir(it->c_str());
      throw InputError(path_ + ": cannot create the folder " + d.string() + ": " + ec.message());
    }
    created_dirs_.push_back(d.string());
  }
  tmp_path_ = path_ + ".tmp-XXXXXX";
  int fd = ::mkstemp(tmp_path_.data());
  if (fd < 0) {
    const int e = errno;
    for (auto it = created_dirs_.rbegin(); it != created_dirs_.rend(); ++it) ::rmdir(it->c_str());
    throw InputError(path_ + ": cannot create output file: " + std::strerror(e));
  }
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
  if (!committed_) {
    ::unlink(tmp_path_.c_str());
    for (auto it = created_dirs_.rbegin(); it != created_dirs_.rend(); ++it) ::rmdir(it->c_str());
  }
}

// A reader that went away (stdout, or a pipe named by its path) ends the tool quietly.
void OutputFile::fail_write() {
  if (errno == EPIPE && (stdout_ || direct_)) throw BrokenPipe{};
  throw InputError(path_ + ": write error: " + std::strerror(errno));
}

void OutputFile::write(std::string_view data) {
  if (data.empty()) return;
  if (std::fwrite(data.data(), 1, data.size(), file_) != data.size()) fail_write();
}

void OutputFile::commit() {
  if (committed_) return;
  if (std::fflush(file_) != 0) fail_write();
  committed_ = true;
  if (is_stdout()) return;
  if (direct_) {
    const bool failed = std::fclose(file_) != 0;
    file_ = nullptr;
    if (failed) fail_write();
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
