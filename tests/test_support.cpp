#include "test_support.h"

#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <cstdio>
#include <cstdlib>
#include <filesystem>

namespace choreo::test {
namespace fs = std::filesystem;

std::string shared_data_dir() {
  const char* env = std::getenv("CHOREO_SHARED_DIR");
  fs::path base = env && *env ? fs::path(env) : fs::path(CHOREO_SHARED_DIR);
  fs::path data = base / "data";
  return fs::is_directory(data) ? data.string() : std::string();
}

std::string shared_file(const std::string& relative) {
  return (fs::path(shared_data_dir()) / relative).string();
}

std::string scratch_dir(const std::string& name) {
  fs::path dir = fs::temp_directory_path() /
                 ("choreo-test-" + std::to_string(::getpid())) / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  static struct Cleanup {
    fs::path root = fs::temp_directory_path() / ("choreo-test-" + std::to_string(::getpid()));
    ~Cleanup() {
      std::error_code ec;
      fs::remove_all(root, ec);
    }
  } cleanup;
  return dir.string();
}

CommandResult run_choreo(const std::string& args) {
  std::string cmd = std::string("'") + CHOREO_EXE + "' " + args + " 2>&1";
  CommandResult result;
  FILE* pipe = ::popen(cmd.c_str(), "r");
  if (!pipe) return result;
  std::array<char, 4096> buf;
  size_t n;
  while ((n = fread(buf.data(), 1, buf.size(), pipe)) > 0) result.output.append(buf.data(), n);
  int status = ::pclose(pipe);
  result.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return result;
}

}  // namespace choreo::test
