// Helpers shared by every test binary: where the real data lives, scratch directories, and
// running the real `choreo` executable.
#pragma once

#include <gtest/gtest.h>

#include <string>

namespace choreo::test {

// ../shared/data beside the checkout (or $CHOREO_SHARED_DIR/data); "" when absent.
std::string shared_data_dir();
// Path of a file under shared data; calls GTEST_SKIP-compatible logic via the macro below.
std::string shared_file(const std::string& relative);

// A fresh empty directory under the build tree's temp area, removed at process exit.
std::string scratch_dir(const std::string& name);

struct CommandResult {
  int exit_code = -1;
  std::string output;  // stdout and stderr together
};
// Runs `choreo ARGS` (a shell-quoted argument string) and captures its output.
CommandResult run_choreo(const std::string& args);

}  // namespace choreo::test

// Skips the test with a clear message when ../shared/data is not beside the checkout.
#define CHOREO_REQUIRE_SHARED_DATA()                                                   \
  do {                                                                                 \
    if (choreo::test::shared_data_dir().empty())                                       \
      GTEST_SKIP() << "../shared/data is absent: real-data test skipped (see README)"; \
  } while (0)
