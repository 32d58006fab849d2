#pragma once
// Helpers shared by the tests: locations of the source tree, ../shared and the built
// tools, and running a tool as a subprocess with its exit code and output captured.
#include <filesystem>
#include <string>

namespace gaitkit::test {

std::filesystem::path source_dir();  ///< the repository (GAITKIT_SOURCE_DIR)
std::filesystem::path shared_dir();  ///< ../shared beside it (may not exist)
bool have_shared();                  ///< whether ../shared is present
std::filesystem::path tool(const std::string& name);  ///< built executable

struct RunResult {
  int exit_code = -1;
  std::string out, err;
};

/// Runs a shell command line (tool paths already resolved), capturing stdout and stderr;
/// `stdin_text` is fed to it when non-empty.
RunResult run(const std::string& command_line, const std::string& stdin_text = "");

/// A fresh empty directory for the calling test, removed at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

std::string read_file(const std::filesystem::path& p);
void write_file(const std::filesystem::path& p, const std::string& text);

}  // namespace gaitkit::test

/// Skips the calling test, with a clear message, when ../shared is absent.
#define GAITKIT_REQUIRE_SHARED()                                                              \
  do {                                                                                        \
    if (!::gaitkit::test::have_shared())                                                      \
      GTEST_SKIP() << "../shared not found at " << ::gaitkit::test::shared_dir()              \
                   << ": external reference data absent, test skipped";                       \
  } while (0)
