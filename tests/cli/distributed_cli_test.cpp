// `choreo train --world-size 2` as two real processes on loopback: both finish, rank 0 alone
// writes the model, and the model says it saw every step.
#include <arpa/inet.h>
#include <gtest/gtest.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <filesystem>
#include <nlohmann/json.hpp>

#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {
namespace fs = std::filesystem;

// A port nobody listens on right now (the kernel's pick for an ephemeral bind).
int free_port() {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = 0;
  socklen_t len = sizeof addr;
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 ||
      ::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(fd);
    return 0;
  }
  ::close(fd);
  return ntohs(addr.sin_port);
}

TEST(DistributedCli, TwoProcessesTrainOneModel) {
  const std::string dir = test::scratch_dir("dist-cli");
  write_motion(dir + "/phrase.npy", test::swinging_phrase(300, 15, 30.0f));
  const int port = free_port();
  ASSERT_GT(port, 0);
  auto rank = [&](int r, const std::string& out) {
    return std::vector<std::string>{
        "train",        "pose-ae",        "--preset",       "quick", "--steps", "20",
        "--threads",    "1",              "--data",         dir + "/phrase.npy", "--out", out,
        "--world-size", "2",              "--rank",         std::to_string(r),
        "--master",     "127.0.0.1:" + std::to_string(port), "--dist-timeout", "120"};
  };
  test::ChoreoProcess zero(rank(0, dir + "/m.choreo"), dir + "/rank0.log");
  test::ChoreoProcess one(rank(1, dir + "/rank1.choreo"), dir + "/rank1.log");
  EXPECT_EQ(zero.wait(), 0) << zero.log();
  EXPECT_EQ(one.wait(), 0) << one.log();
  EXPECT_NE(zero.log().find("rank 0/2: joining 127.0.0.1:" + std::to_string(port)),
            std::string::npos)
      << zero.log();
  EXPECT_FALSE(fs::exists(dir + "/rank1.choreo")) << "only rank 0 writes files";
  const auto info = test::run_choreo("info --json '" + dir + "/m.choreo'");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  EXPECT_EQ(nlohmann::json::parse(info.output)["training"]["step"], 20);
}

}  // namespace
}  // namespace choreo
