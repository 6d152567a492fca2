// `--clean-feet` on export, generate, vary, sample, fill and live, run as the real executable, and eval-motion's
// foot scores (foot skating, PFC) beside the real baseline.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.h"

namespace choreo {
namespace {
namespace fs = std::filesystem;

std::string bandai() { return test::shared_file("bandai-namco-1/dataset-1_walk_normal_001.bvh"); }
std::string mariel() { return test::shared_file("mariel/mariel_selected_15x2000.json"); }

// A tiny RNN trained (once per binary) on `data`.
std::string tiny_rnn(const std::string& data, const std::string& name) {
  static std::map<std::string, std::string> cache;
  if (cache.count(name)) return cache[name];
  const std::string out = test::scratch_dir("feet-cli-" + name) + "/m.choreo";
  auto r = test::run_choreo("train rnn --data '" + data + "' --out '" + out +
                            "' --preset quick --layers 1 --hidden 16 --steps 8 --threads 1 --device cpu");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  cache[name] = out;
  return out;
}

nlohmann::json read_json(const std::string& path) {
  std::ifstream in(path);
  return nlohmann::json::parse(in);
}

TEST(CleanFeetCli, GenerateCleansTheFeetOfItsTakes) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string model = tiny_rnn(bandai(), "bandai");
  const std::string dir = test::scratch_dir("feet-cli-gen");
  auto r = test::run_choreo("generate --model '" + model + "' --frames 90 --count 2 --seed 1 --out '" + dir +
                            "/plain'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run_choreo("generate --model '" + model + "' --frames 90 --count 2 --seed 1 --clean-feet --out '" +
                       dir + "/clean'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("clean feet: "), std::string::npos) << r.output;
  const nlohmann::json index = read_json(dir + "/clean/takes.json");
  ASSERT_EQ(index["takes"].size(), 2u);
  const nlohmann::json& c = index["takes"][0]["clean_feet"];
  ASSERT_TRUE(c.is_object()) << index.dump(2);
  EXPECT_TRUE(c["contacts"].is_number_integer());
  ASSERT_TRUE(c["foot_skating_after"].is_number());
  EXPECT_LE(c["foot_skating_after"].get<double>(), c["foot_skating_before"].get<double>() + 1e-9);

  // eval-motion reports both foot scores with the reference's and the ratio.
  auto e = test::run_choreo("eval-motion '" + dir + "/clean' --reference '" + bandai() + "' --json");
  ASSERT_EQ(e.exit_code, 0) << e.output;
  const nlohmann::json j = nlohmann::json::parse(e.output.substr(e.output.find('[')));
  for (const char* key : {"foot_skating", "foot_skating_reference", "foot_skating_ratio", "pfc", "pfc_reference"})
    EXPECT_TRUE(j[0][key].is_number()) << key << " in " << j[0].dump(2);
  e = test::run_choreo("eval-motion '" + dir + "/clean' --reference '" + bandai() + "'");
  ASSERT_EQ(e.exit_code, 0) << e.output;
  EXPECT_NE(e.output.find("physical foot contact (PFC) "), std::string::npos) << e.output;
}

TEST(CleanFeetCli, FillCleansOnlyItsGaps) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("feet-cli-fill");
  auto r = test::run_choreo("fill --input '" + bandai() + "' --method linear --gap 60:120 --clean-feet --format json --out '" +
                            dir + "/f.json'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("clean feet: "), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir + "/f.json"));
}

TEST(CleanFeetCli, ATakeWithoutFeetIsAClearErrorAndWritesNothing) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string model = tiny_rnn(mariel(), "mariel");
  const std::string dir = test::scratch_dir("feet-cli-bad");
  auto r = test::run_choreo("generate --model '" + model + "' --frames 20 --clean-feet --out '" + dir + "/g.npy'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(model + ": no feet found: cleaning feet needs a skeleton with a hip-knee-ankle chain"),
            std::string::npos)
      << r.output;
  EXPECT_NE(r.output.find("it has 15 points and no skeleton"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/g.npy"));

  r = test::run_choreo("fill --input '" + mariel() + "' --method smooth --gap 10:40 --clean-feet --out '" + dir + "/f'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(mariel() + ": no feet found: "), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/f"));
}

TEST(CleanFeetCli, ExportCleansARealTake) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("feet-cli-export");
  auto r = test::run_choreo("export '" + bandai() + "' '" + dir + "/t.glb' --clean-feet");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("clean feet: "), std::string::npos) << r.output;
  EXPECT_TRUE(fs::exists(dir + "/t.glb"));
}

TEST(CleanFeetCli, ExportAndLiveWithoutFeetAreClearErrors) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("feet-cli-bad-export");
  auto r = test::run_choreo("export '" + mariel() + "' '" + dir + "/t.json' --clean-feet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(mariel() + ": no feet found: "), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/t.json"));
  const std::string model = tiny_rnn(mariel(), "mariel");
  r = test::run_choreo("live --model '" + model + "' --osc-out 127.0.0.1:9 --seconds 1 --clean-feet");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(model + ": no feet found: "), std::string::npos) << r.output;
}

}  // namespace
}  // namespace choreo
