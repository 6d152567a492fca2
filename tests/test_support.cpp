#include "test_support.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include "motion/error.h"

namespace choreo::test {
namespace fs = std::filesystem;

std::string shared_data_dir() {
  const char* env = std::getenv("CHOREO_SHARED_DIR");
  fs::path base = env && *env ? fs::path(env) : fs::path(CHOREO_SHARED_DIR);
  fs::path data = base / "data";
  return fs::is_directory(data) ? data.string() : std::string();
}

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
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

Motion swinging_phrase(int frames, int points, float fps) {
  Motion m(frames, points, fps);
  for (int f = 0; f < m.frames; ++f)
    for (int p = 0; p < m.points; ++p) {
      const float t = float(f) / fps;
      float* xyz = m.at(f, p);
      xyz[0] = 0.3f * std::sin(t * (1.0f + 0.2f * p));
      xyz[1] = 0.1f * p + 0.05f * std::sin(t * 2.1f);
      xyz[2] = 0.3f * std::cos(t * 1.3f);
    }
  return m;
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

ChoreoProcess::ChoreoProcess(const std::vector<std::string>& args, const std::string& log_path)
    : log_path_(log_path) {
  std::vector<std::string> argv_storage{CHOREO_EXE};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  pid_ = ::fork();
  if (pid_ == 0) {
    int fd = ::open(log_path.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
}

ChoreoProcess::~ChoreoProcess() {
  if (running()) kill_hard();
}

bool ChoreoProcess::running() {
  if (pid_ <= 0 || status_ != -1) return false;
  int st = 0;
  if (::waitpid(pid_, &st, WNOHANG) == pid_) {
    status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
    return false;
  }
  return true;
}

void ChoreoProcess::kill_hard() {
  if (!running()) return;
  ::kill(pid_, SIGKILL);
  wait();
}

void ChoreoProcess::signal(int sig) {
  if (running()) ::kill(pid_, sig);
}

int ChoreoProcess::wait() {
  if (status_ != -1 || pid_ <= 0) return status_;
  int st = 0;
  ::waitpid(pid_, &st, 0);
  status_ = WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  return status_;
}

std::string ChoreoProcess::log() const {
  std::ifstream in(log_path_);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string ChoreoProcess::wait_for_line(const std::string& text, double timeout_s) {
  const auto deadline =
      std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (std::chrono::steady_clock::now() < deadline) {
    std::istringstream lines(log());
    for (std::string line; std::getline(lines, line);)
      if (line.find(text) != std::string::npos) return line;
    if (!running()) return "";
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return "";
}

int ChoreoProcess::wait_for_studio_port(double timeout_s) {
  const std::string line = wait_for_line("open http://", timeout_s);
  const auto colon = line.rfind(':');
  if (line.empty() || colon == std::string::npos) return 0;
  return std::atoi(line.c_str() + colon + 1);
}

long ChoreoProcess::rss_kib() const {
  std::ifstream in("/proc/" + std::to_string(pid_) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return 0;
}

}  // namespace choreo::test
