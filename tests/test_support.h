// Helpers shared by every test binary: where the real data lives, scratch directories, and
// running the real `choreo` executable.
#pragma once

#include <gtest/gtest.h>

#include <functional>
#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo::test {

// ../shared/data beside the checkout (or $CHOREO_SHARED_DIR/data); "" when absent.
std::string shared_data_dir();
// Path of a file under shared data; calls GTEST_SKIP-compatible logic via the macro below.
std::string shared_file(const std::string& relative);

// The message of the choreo::Error that `f` throws, or "(no error)": for tests of the exact
// words a user reads.
std::string error_of(const std::function<void()>& f);

// A fresh empty directory under the build tree's temp area, removed at process exit.
std::string scratch_dir(const std::string& name);

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// Runs `choreo ARGS` (a shell-quoted argument string) and captures its output.
CommandResult run_choreo(const std::string& args);

// A generated take for tests that need no real data: `points` points swinging smoothly at
// different rates, 0.1 apart vertically (units: metres, say).
Motion swinging_phrase(int frames, int points, float fps);

// A synthetic couple for duet tests: a lead of 9 named points (hips LeftUpLeg/RightUpLeg, a
// spine, a head, hands and feet, with a skeleton) who walks a circle of 1.5 m at a changing pace
// (his heading at time t: 0.3 t + 0.5 sin(0.5 t) + phase + π/2 + 0.3 sin(1.1 t)), and a
// follower of the same points who stands `distance` in front of him, facing him, her arms
// swinging on their own beat. Frame-synchronised; units: metres, Y up.
struct SyntheticCouple {
  Motion lead, follow;
};
// With `swing`, her distance follows his pace: distance + swing · cos(0.5 t) (closer as he slows).
SyntheticCouple synthetic_couple(int frames, float fps, float distance, float phase = 0.0f, float swing = 0.0f);

// `choreo ARGS` running in the background, its stdout and stderr going to `log_path`: for tests
// that kill it (crash safety) or talk to it while it runs (a studio on a port it prints).
class ChoreoProcess {
 public:
  ChoreoProcess(const std::vector<std::string>& args, const std::string& log_path);
  ~ChoreoProcess();  // kills (SIGKILL) and reaps it if still running
  ChoreoProcess(const ChoreoProcess&) = delete;
  ChoreoProcess& operator=(const ChoreoProcess&) = delete;

  int pid() const { return pid_; }
  // Waits until the log holds a line containing `text` and returns that line; "" when the
  // process exits or `timeout_s` passes first.
  std::string wait_for_line(const std::string& text, double timeout_s);
  // The port of "open http://HOST:PORT/" printed by `choreo studio --port 0`; 0 on timeout.
  int wait_for_studio_port(double timeout_s);
  void kill_hard();   // SIGKILL and reap
  void signal(int sig);  // e.g. SIGTERM; does not wait
  int wait();         // exit code (128 + signal when killed)
  bool running();
  // Resident memory in KiB, from /proc/PID/status (0 when it has exited).
  long rss_kib() const;
  std::string log() const;

 private:
  int pid_ = -1;
  int status_ = -1;
  std::string log_path_;
};

}  // namespace choreo::test

// Skips the test with a clear message when ../shared/data is not beside the checkout.
#define CHOREO_REQUIRE_SHARED_DATA()                                                   \
  do {                                                                                 \
    if (choreo::test::shared_data_dir().empty())                                       \
      GTEST_SKIP() << "../shared/data is absent: real-data test skipped (see README)"; \
  } while (0)
