// `choreo train`, `choreo info` and `choreo eval` run as the real executable on a real take.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.h"

namespace choreo {
namespace {

const char* kTake = "bandai-namco-1/dataset-1_dance-short_normal_001.bvh";

nlohmann::json last_json_line(const std::string& output) {
  size_t end = output.find_last_not_of("\n");
  size_t begin = output.rfind('\n', end);
  return nlohmann::json::parse(output.substr(begin == std::string::npos ? 0 : begin + 1));
}

// No --preset: the quick recipe is the default (issue 12), and the model file says so.
TEST(TrainCli, PoseAeQuickTrainsByDefaultAndDescribesItself) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::string dir = test::scratch_dir("train_cli");
  std::string data = test::shared_file(kTake), model = dir + "/ae.choreo";
  auto r = test::run_choreo("train pose-ae --steps 30 --threads 1 --data '" + data +
                            "' --out '" + model + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("30 steps"), std::string::npos) << r.output;

  auto info = test::run_choreo("info --json '" + model + "'");
  ASSERT_EQ(info.exit_code, 0) << info.output;
  nlohmann::json j = nlohmann::json::parse(info.output);
  EXPECT_EQ(j["family"], "pose-ae");
  EXPECT_EQ(j["format_version"], 1);
  EXPECT_EQ(j["points"], 22);
  EXPECT_EQ(j["unit"], "cm");
  EXPECT_EQ(j["training"]["step"], 30);
  EXPECT_EQ(j["options"]["preset"], "quick");
  EXPECT_EQ(j["data"]["files"].size(), 1u);
  EXPECT_EQ(j["data"]["frames"], 1901);

  auto text = test::run_choreo("info '" + model + "'");
  ASSERT_EQ(text.exit_code, 0) << text.output;
  EXPECT_NE(text.output.find("family:      pose-ae"), std::string::npos) << text.output;

  auto ev = test::run_choreo("eval --json --threads 1 --model '" + model + "' --data '" + data + "'");
  ASSERT_EQ(ev.exit_code, 0) << ev.output;
  nlohmann::json e = last_json_line(ev.output);
  EXPECT_EQ(e["family"], "pose-ae");
  EXPECT_GT(e["frames"].get<int>(), 300);
  EXPECT_GT(e["mpjpe"].get<double>(), 0.0);
  EXPECT_NEAR(e["mpjpe_mm"].get<double>(), e["mpjpe"].get<double>() * 10, 1e-6);  // cm
  EXPECT_TRUE(e["nll"].is_null());

  std::ifstream metrics(model + ".metrics.jsonl");
  std::string line;
  ASSERT_TRUE(std::getline(metrics, line));
  EXPECT_TRUE(nlohmann::json::parse(line).contains("val_loss"));
}

TEST(TrainCli, ConfigFileAndFlagsLayerOverPreset) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::string dir = test::scratch_dir("train_cli_config");
  std::ofstream(dir + "/c.json") << R"({"latent": 8, "hidden": 16, "lr": 0.002})";
  std::string model = dir + "/ae.choreo";
  auto r = test::run_choreo("train pose-ae --preset quick --steps 2 --threads 1 --config '" + dir +
                            "/c.json' --hidden 24 --data '" + test::shared_file(kTake) +
                            "' --out '" + model + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = nlohmann::json::parse(test::run_choreo("info --json '" + model + "'").output);
  EXPECT_EQ(j["options"]["pose_ae"]["latent"], 8);   // from the config
  EXPECT_EQ(j["options"]["pose_ae"]["hidden"], 24);  // the flag wins over the config
  EXPECT_EQ(j["options"]["pose_ae"]["lr"], 0.002);
}

TEST(TrainCli, BooleanConfigKeysDoWhatTheSwitchesDo) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::string dir = test::scratch_dir("train_cli_switches");
  std::ofstream(dir + "/c.json") << R"({"augment": false, "remove-orientation": true})";
  auto options = [&](const std::string& flags, const std::string& name) {
    const std::string model = dir + "/" + name + ".choreo";
    auto r = test::run_choreo("train pose-ae --preset quick --steps 2 --threads 1 " + flags +
                              " --data '" + test::shared_file(kTake) + "' --out '" + model + "'");
    EXPECT_EQ(r.exit_code, 0) << r.output;
    return nlohmann::json::parse(test::run_choreo("info --json '" + model + "'").output)["options"];
  };
  const nlohmann::json plain = options("", "plain");
  const nlohmann::json flags = options("--no-augment --remove-orientation", "flags");
  const nlohmann::json config = options("--config '" + dir + "/c.json'", "config");
  EXPECT_EQ(plain["pose_ae"]["augment"], true);  // so that the switches below change something
  EXPECT_EQ(plain["common"]["remove_orientation"], false);
  EXPECT_EQ(flags["pose_ae"]["augment"], false);
  EXPECT_EQ(flags["common"]["remove_orientation"], true);
  EXPECT_EQ(config, flags);
  // Both directions on one command line: the "off" switch wins, as it always has.
  EXPECT_EQ(
      options("--remove-orientation --keep-orientation", "both")["common"]["remove_orientation"],
      false);
}

TEST(TrainCli, ThreadsZeroOrNegativeIsAClearError) {
  for (const char* n : {"0", "-2"}) {
    auto r = test::run_choreo(std::string("train pose-ae --threads=") + n +
                              " --data unused.bvh --out unused.choreo");
    EXPECT_NE(r.exit_code, 0) << r.output;
    EXPECT_NE(r.output.find("--threads: Value " + std::string(n) + " not in range 1 to 1024"),
              std::string::npos) << r.output;
  }
}

TEST(TrainCli, ATimeBudgetOfZeroMinutesIsAClearError) {
  auto r = test::run_choreo("train pose-ae --minutes 0 --data unused.bvh --out unused.choreo");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--minutes"), std::string::npos) << r.output;
}

TEST(TrainCli, RejectsBadSettingsAndFiles) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::string dir = test::scratch_dir("train_cli_bad");
  std::ofstream(dir + "/c.json") << R"({"latnet": 8})";
  auto r = test::run_choreo("train pose-ae --steps 2 --config '" + dir + "/c.json' --data '" +
                            test::shared_file(kTake) + "' --out '" + dir + "/m.choreo'");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find(dir + "/c.json: unknown setting 'latnet'"), std::string::npos) << r.output;

  auto l = test::run_choreo("train rnn --lookback 200 --steps 2 --data '" + test::shared_file(kTake) +
                            "' --out '" + dir + "/m.choreo'");
  EXPECT_EQ(l.exit_code, 3) << l.output;
  EXPECT_NE(l.output.find("lookback 200 is out of range: expected 1 to 128"), std::string::npos)
      << l.output;

  std::ofstream(dir + "/junk.choreo") << "not a model at all, just some text of some length";
  auto i = test::run_choreo("info '" + dir + "/junk.choreo'");
  EXPECT_EQ(i.exit_code, 2) << i.output;
  EXPECT_NE(i.output.find(dir + "/junk.choreo: not a choreo model file (bad magic)"),
            std::string::npos) << i.output;
}

}  // namespace
}  // namespace choreo
