// `choreo generate / sample / vary / latent / eval-motion` run as the real executable on tiny
// models trained by `choreo train` on the paper's own dancer.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "test_support.h"

namespace choreo {
namespace {
namespace fs = std::filesystem;

std::string mariel() { return test::shared_file("mariel/mariel_selected_15x2000.json"); }

// Trains (once per binary) a tiny model of `family` with `choreo train`.
std::string tiny(const std::string& family) {
  static std::map<std::string, std::string> cache;
  if (cache.count(family)) return cache[family];
  const std::string dir = test::scratch_dir("gen-cli-" + family);
  const std::string out = dir + "/m.choreo";
  // Each family takes only its own size flags (an RNN has no latent, a pose AE no sequence).
  const std::string sizes = family == "rnn"       ? "--layers 1 --hidden 16"
                            : family == "seq-vae" ? "--layers 1 --hidden 16 --latent 8 --seq-len 16"
                                                  : "--hidden 16 --latent 8";
  auto r = test::run_choreo("train " + family + " --data '" + mariel() + "' --out '" + out +
                            "' --preset quick " + sizes + " --steps 8 --threads 1 --device cpu");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  cache[family] = out;
  return out;
}

nlohmann::json parse_json_output(const std::string& out) {
  const size_t start = out.find('[');
  return nlohmann::json::parse(out.substr(start));
}

TEST(GenerateCli, GenerateWritesTakesAndEvalMotionReadsThem) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("gen-cli-out") + "/takes";
  auto r = test::run_choreo("generate --model '" + tiny("rnn") + "' --prompt '" + mariel() +
                            "' --start 100 --frames 40 --count 2 --seed 3 --out '" + dir + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(fs::exists(dir + "/take_000.npy"));
  EXPECT_TRUE(fs::exists(dir + "/take_001.npy"));
  std::ifstream in(dir + "/takes.json");
  auto index = nlohmann::json::parse(in);
  ASSERT_EQ(index["takes"].size(), 2u);
  EXPECT_EQ(index["takes"][1]["seed"], 4);
  EXPECT_EQ(index["takes"][0]["frames"], 40);
  EXPECT_EQ(index["takes"][0]["prompt_start"], 100);

  auto e = test::run_choreo("eval-motion '" + dir + "' --reference '" + mariel() + "' --json");
  ASSERT_EQ(e.exit_code, 0) << e.output;
  auto j = parse_json_output(e.output);
  ASSERT_EQ(j.size(), 2u);
  for (const auto& o : j) {
    EXPECT_TRUE(o["distance_to_source"].is_null());
    EXPECT_TRUE(o["diversity"].is_number());
    EXPECT_GT(o["diversity"].get<double>(), 0.0);
    EXPECT_TRUE(o["bone_length_spread_ratio"].is_number());
    EXPECT_TRUE(o["stagnation"].is_number());
    EXPECT_TRUE(o.contains("fid_k"));
  }
}

TEST(GenerateCli, EvalMotionOfRealAgainstItself) {
  CHOREO_REQUIRE_SHARED_DATA();
  auto e = test::run_choreo("eval-motion '" + mariel() + "' --reference '" + mariel() +
                            "' --source '" + mariel() + "' --json");
  ASSERT_EQ(e.exit_code, 0) << e.output;
  auto j = parse_json_output(e.output);
  ASSERT_EQ(j.size(), 1u);
  EXPECT_DOUBLE_EQ(j[0]["distance_to_source"].get<double>(), 0.0);
  EXPECT_NEAR(j[0]["fid_k"].get<double>(), 0.0, 1e-3);
  EXPECT_NEAR(j[0]["bone_length_spread_ratio"].get<double>(), 1.0, 1e-9);
  EXPECT_NEAR(j[0]["speed_ratio"].get<double>(), 1.0, 1e-9);
  EXPECT_TRUE(j[0]["diversity"].is_null());
}

TEST(GenerateCli, VaryWritesVariationsInTheSourcesRoom) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("gen-cli-vary") + "/v";
  auto r = test::run_choreo("vary --model '" + tiny("seq-vae") + "' --input '" + mariel() +
                            "' --start 200 --count 1 --sweep 0,4 --out '" + dir + "'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto e = test::run_choreo("eval-motion '" + dir + "' --reference '" + mariel() + "' --json");
  ASSERT_EQ(e.exit_code, 0) << e.output;
  auto j = parse_json_output(e.output);
  ASSERT_EQ(j.size(), 2u);
  // From takes.json: the source and start frame, so the σ dial maps to a number.
  ASSERT_TRUE(j[0]["distance_to_source"].is_number()) << e.output;
  EXPECT_LT(j[0]["distance_to_source"].get<double>(), j[1]["distance_to_source"].get<double>());
}

TEST(GenerateCli, BadInputIsAClearErrorAndWritesNothing) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("gen-cli-bad");
  auto r = test::run_choreo("sample --model '" + tiny("rnn") + "' --count 2 --out '" + dir + "/s'");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("sample needs a seq-vae model, this is a rnn model"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/s"));

  r = test::run_choreo("vary --model '" + tiny("seq-vae") + "' --input '" + mariel() +
                       "' --sigma=-1 --out '" + dir + "/v'");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("--sigma must be >= 0, got -1"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/v"));

  r = test::run_choreo("generate --model '" + tiny("rnn") + "' --prompt '" +
                       test::shared_file("cmu/60_10_scaled.bvh") + "' --frames 5 --out '" + dir + "/g.json'");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("the prompt has 43 points, the model was trained on 15 points"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir + "/g.json"));

  const std::string path = dir + "/path.csv";
  std::ofstream(path) << "a,b,c\n0,0,0\n1,1,1\n";
  r = test::run_choreo("latent decode --model '" + tiny("pose-ae") + "' --path '" + path + "' --out '" + dir +
                       "/d.json'");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find(path + ": rows have 3 values, expected 8 (the model's latent size), or 2 with --plane"),
            std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir + "/d.json"));
}

TEST(GenerateCli, LatentEncodeThenDecodeTheTwoDimensionalPath) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("gen-cli-latent");
  auto r = test::run_choreo("latent encode --model '" + tiny("pose-ae") + "' --input '" + mariel() +
                            "' --frames 50 --out '" + dir + "/t.npy'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  ASSERT_TRUE(fs::exists(dir + "/t.2d.npy"));
  ASSERT_TRUE(fs::exists(dir + "/t.plane.json"));
  r = test::run_choreo("latent decode --model '" + tiny("pose-ae") + "' --path '" + dir + "/t.2d.npy' --plane '" +
                       dir + "/t.plane.json' --duration 2 --out '" + dir + "/d.json'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("into 71 frames at 35 fps"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace choreo
