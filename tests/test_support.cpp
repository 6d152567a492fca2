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

SyntheticCouple synthetic_couple(int frames, float fps, float distance, float phase, float swing) {
  // Body-frame rest pose: x to the dancer's left, y up, z forward (Y-up faces +z).
  const std::vector<std::string> names = {"Hips", "LeftUpLeg", "RightUpLeg", "Spine", "Head",
                                          "LeftHand", "RightHand", "LeftFoot", "RightFoot"};
  const std::vector<int> parents = {-1, 0, 0, 0, 3, 3, 3, 1, 2};
  const float rest[9][3] = {{0, 1.0f, 0},    {0.1f, 0.95f, 0}, {-0.1f, 0.95f, 0},
                            {0, 1.3f, 0},    {0, 1.65f, 0},    {0.35f, 1.2f, 0.1f},
                            {-0.35f, 1.2f, 0.1f}, {0.1f, 0.05f, 0}, {-0.1f, 0.05f, 0}};
  auto dancer = [&] {
    Motion m(frames, 9, fps);
    m.names = names;
    Skeleton s;
    s.parents = parents;
    for (int p = 0; p < 9; ++p) {
      const int q = parents[p];
      s.offsets.push_back(q < 0 ? Vec3{rest[p][0], rest[p][1], rest[p][2]}
                                : Vec3{rest[p][0] - rest[q][0], rest[p][1] - rest[q][1], rest[p][2] - rest[q][2]});
    }
    m.skeleton = s;
    for (int p = 1; p < 9; ++p) m.edges.push_back({{parents[p]}, {p}});
    m.unit = Unit::Metre;
    return m;
  };
  SyntheticCouple c{dancer(), dancer()};
  for (int f = 0; f < frames; ++f) {
    const double t = f / double(fps);
    // The lead walks a circle of 1.5 m, now faster, now slower (0.05 to 0.55 rad/s), facing
    // along it, swaying a little.
    const double around = 0.3 * t + 0.5 * std::sin(0.5 * t) + phase;
    const double lx = 1.5 * std::sin(around), lz = 1.5 * std::cos(around);
    const double lyaw = around + M_PI / 2 + 0.3 * std::sin(1.1 * t);
    const double fyaw = lyaw + M_PI;  // she faces him
    const double apart = distance + swing * std::cos(0.5 * t);
    const double fx = lx + apart * std::sin(lyaw), fz = lz + apart * std::cos(lyaw);
    for (int who = 0; who < 2; ++who) {
      Motion& m = who == 0 ? c.lead : c.follow;
      const double yaw = who == 0 ? lyaw : fyaw, cx = who == 0 ? lx : fx, cz = who == 0 ? lz : fz;
      const double swing = 0.15 * std::sin((who == 0 ? 2.0 : 2.7) * t + who);
      for (int p = 0; p < 9; ++p) {
        double x = rest[p][0], y = rest[p][1], z = rest[p][2];
        if (p == 5 || p == 6) z += p == 5 ? swing : -swing;
        if (p == 7 || p == 8) z += (p == 7 ? 1 : -1) * 0.1 * std::sin(3.0 * t);
        // Turn by yaw about +y (z toward x), then place.
        const double c0 = std::cos(yaw), s0 = std::sin(yaw);
        float* q = m.at(f, p);
        q[0] = float(cx + x * c0 + z * s0);
        q[1] = float(y);
        q[2] = float(cz - x * s0 + z * c0);
      }
    }
  }
  return c;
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
