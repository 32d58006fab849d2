#include "support/test_support.h"

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <random>
#include <sstream>
#include <sys/wait.h>

namespace gaitkit::test {

namespace fs = std::filesystem;

static fs::path env_path(const char* name, const fs::path& fallback) {
  const char* v = std::getenv(name);
  return v ? fs::path(v) : fallback;
}

fs::path source_dir() { return env_path("GAITKIT_SOURCE_DIR", GAITKIT_TEST_SOURCE_DIR); }
fs::path shared_dir() { return env_path("GAITKIT_SHARED_DIR", GAITKIT_TEST_SHARED_DIR); }
bool have_shared() { return fs::is_directory(shared_dir() / "paper") || fs::is_directory(shared_dir() / "reference"); }
fs::path tool(const std::string& name) { return env_path("GAITKIT_BIN_DIR", GAITKIT_TEST_BIN_DIR) / name; }

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const fs::path& p, const std::string& text) {
  std::ofstream out(p, std::ios::binary);
  out << text;
}

TempDir::TempDir() {
  std::random_device rd;
  path_ = fs::temp_directory_path() / ("gaitkit-test-" + std::to_string(rd()) + std::to_string(rd()));
  fs::create_directories(path_);
}

TempDir::~TempDir() {
  std::error_code ec;
  fs::remove_all(path_, ec);
}

RunResult run(const std::string& command_line, const std::string& stdin_text) {
  TempDir tmp;
  const fs::path in = tmp / "stdin", out = tmp / "stdout", err = tmp / "stderr";
  write_file(in, stdin_text);
  std::string cmd = "(" + command_line + ") <'" + in.string() + "' >'" + out.string() + "' 2>'" + err.string() + "'";
  int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.out = read_file(out);
  r.err = read_file(err);
  return r;
}

}  // namespace gaitkit::test
