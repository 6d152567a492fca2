// `choreo live` as the real executable: it streams to a receiver in the test, stops with exit 0
// on SIGTERM and SIGINT, logs and ignores bad control messages, and refuses a bad --osc-out
// before it starts.
#include <gtest/gtest.h>

#include <csignal>
#include <regex>

#include "live/osc_wire.h"
#include "live_test_support.h"

namespace choreo {
namespace {

TEST(LiveCli, SigtermAndSigintStopTheStreamWithExitZero) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string model = test::live_tiny_model("rnn", test::live_mariel());
  for (int sig : {SIGTERM, SIGINT}) {
    test::OscCollector receiver;
    const std::string log = test::scratch_dir("live-cli-signal") + "/" + std::to_string(sig) + ".log";
    test::ChoreoProcess live({"live", "--model", model, "--osc-out", receiver.address(), "--layout",
                              "vmc", "--fps", "60"},
                             log);
    ASSERT_NE(live.wait_for_line("streaming rnn model", 60), "") << live.log();
    ASSERT_GE(receiver.wait_for(10).size(), 10u) << live.log();
    live.signal(sig);
    EXPECT_EQ(live.wait(), 0) << live.log();
    EXPECT_NE(live.log().find(sig == SIGTERM ? "stopped by SIGTERM" : "stopped by SIGINT"),
              std::string::npos) << live.log();
    EXPECT_EQ(receiver.wait_for(1)[0].back().address, "/VMC/Ext/T");
  }
}

TEST(LiveCli, BadControlMessagesAreLoggedAndTheStreamGoesOn) {
  CHOREO_REQUIRE_SHARED_DATA();
  test::OscCollector receiver;
  test::ChoreoProcess live({"live", "--model", test::live_tiny_model("seq-vae", test::live_mariel()),
                            "--osc-out", receiver.address(), "--osc-in", "127.0.0.1:0"},
                           test::scratch_dir("live-cli-control") + "/live.log");
  const std::string line = live.wait_for_line("control on 127.0.0.1:", 60);
  std::smatch port;
  ASSERT_TRUE(std::regex_search(line, port, std::regex("control on 127\\.0\\.0\\.1:(\\d+)"))) << live.log();
  OscSender control(parse_osc_endpoint("127.0.0.1:" + port[1].str(), "test"));
  std::string error;
  ASSERT_TRUE(control.send(encode_message({"/choreo/dance-harder", {}}), error)) << error;
  ASSERT_TRUE(control.send({'x', 0, 0, 0}, error)) << error;
  ASSERT_TRUE(control.send(encode_message({"/choreo/sigma", {2.0f}}), error)) << error;
  EXPECT_NE(live.wait_for_line("control /choreo/dance-harder (no arguments): expected one of", 60), "")
      << live.log();
  EXPECT_NE(live.wait_for_line("not an OSC packet", 60), "") << live.log();
  const size_t before = receiver.count();
  EXPECT_GE(receiver.wait_for(before + 10).size(), before + 10) << live.log();
  EXPECT_TRUE(live.running());
  live.signal(SIGTERM);
  EXPECT_EQ(live.wait(), 0) << live.log();
  EXPECT_NE(live.log().find("2 control messages ignored"), std::string::npos) << live.log();
}

TEST(LiveCli, AnInvalidOscOutIsAClearErrorBeforeAnythingLoads) {
  // The model does not exist: the flag is checked first, so the error is about the flag.
  for (const std::string bad : {"nocolon", "127.0.0.1:0", "127.0.0.1:123456", "[::1]9000"}) {
    auto r = test::run_choreo("live --model /nonexistent.choreo --osc-out '" + bad + "'");
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find("--osc-out '" + bad + "': expected HOST:PORT"), std::string::npos)
        << r.output;
    EXPECT_EQ(r.output.find("streaming"), std::string::npos) << r.output;
  }
  auto r = test::run_choreo("live --model /nonexistent.choreo --osc-out 127.0.0.1:9000 --layout bvh");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("--layout 'bvh': expected aitoolbox, vmc or ram"), std::string::npos) << r.output;
}

TEST(LiveCli, AControlPortInUseIsAClearError) {
  CHOREO_REQUIRE_SHARED_DATA();
  test::OscCollector taken;  // holds a port on 127.0.0.1
  auto r = test::run_choreo("live --model '" + test::live_tiny_model("rnn", test::live_mariel()) +
                            "' --osc-out 127.0.0.1:9 --osc-in " + taken.address());
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("--osc-in '" + taken.address() + "': cannot listen there"),
            std::string::npos) << r.output;
}

}  // namespace
}  // namespace choreo
