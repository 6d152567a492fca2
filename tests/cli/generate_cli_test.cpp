// `choreo generate / sample / vary / latent / eval-motion` run as the real executable on tiny
// models trained by `choreo train` on the paper's own dancer.
#include <fmt/format.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

#include "motion/atomic_file.h"
#include "motion/io.h"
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
  // The VAE trains long enough to use its latent (σ 4 then lies farther than σ 0; after 8
  // steps of the conv VAE it did not).
  const std::string steps = family == "seq-vae" ? "40" : "8";
  auto r = test::run_choreo("train " + family + " --data '" + mariel() + "' --out '" + out +
                            "' --preset quick " + sizes + " --steps " + steps + " --threads 1 --device cpu");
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

// Every command refuses a sampling control out of its range before any model loads (none
// exists here), in the words the studio answers with (tests/studio/ml_api_test.cpp).
TEST(GenerateCli, SamplingControlsOutOfRangeAreRefusedInOneMessage) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("gen-cli-controls");
  const std::string none = "--model /nonexistent.choreo --out '" + dir + "/o'";
  const std::pair<std::string, std::string> cases[] = {
      {"vary " + none + " --input '" + mariel() + "' --sigma 101",
       "sigma must be in [0, 100], got 101"},
      {"vary " + none + " --input '" + mariel() + "' --sweep 1,300",
       "sigma must be in [0, 100], got 300"},
      {"sample " + none + " --sigma=-1", "sigma must be in [0, 100], got -1"},
      {"generate " + none + " --temperature 101", "temperature must be in [0, 100], got 101"},
      {"generate " + none + " --sigma-scale=-2", "sigma_scale must be in [0, 100], got -2"},
      {"generate " + none + " --drift-seconds 4000",
       "drift_seconds must be in [0, 3600], got 4000"},
      {"fill " + none + " --input '" + mariel() + "' --gap 10:20 --temperature 200",
       "temperature must be in [0, 100], got 200"},
      {"live --model /nonexistent.choreo --osc-out 127.0.0.1:9000 --temperature 101",
       "temperature must be in [0, 100], got 101"},
      {"live --model /nonexistent.choreo --osc-out 127.0.0.1:9000 --sigma=-1",
       "sigma must be in [0, 100], got -1"},
  };
  for (const auto& [args, message] : cases) {
    auto r = test::run_choreo(args);
    EXPECT_EQ(r.exit_code, 3) << args << "\n" << r.output;
    EXPECT_NE(r.output.find(message), std::string::npos) << args << "\n" << r.output;
  }
  EXPECT_FALSE(fs::exists(dir + "/o"));
}

// --sweep encodes the phrase once and decodes it per σ: each σ's takes are byte for byte what a
// run at that σ alone writes.
TEST(GenerateCli, VarySweepWritesWhatEachSigmaAloneWrites) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("gen-cli-sweep");
  const std::string common = "vary --model '" + tiny("seq-vae") + "' --input '" + mariel() +
                             "' --start 150 --frames 40 --count 2 --seed 7 --out '" + dir;
  auto r = test::run_choreo(common + "/sweep' --sweep 0.5,2");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto bytes = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    return std::string(std::istreambuf_iterator<char>(in), {});
  };
  const char* sigmas[] = {"0.5", "2"};
  for (int s = 0; s < 2; ++s) {
    r = test::run_choreo(common + "/alone" + sigmas[s] + "' --sigma " + sigmas[s]);
    ASSERT_EQ(r.exit_code, 0) << r.output;
    for (int k = 0; k < 2; ++k) {
      const std::string alone = fmt::format("{}/alone{}/take_{:03d}.npy", dir, sigmas[s], k);
      const std::string swept = fmt::format("{}/sweep/take_{:03d}.npy", dir, 2 * s + k);
      EXPECT_FALSE(bytes(alone).empty()) << alone;
      EXPECT_EQ(bytes(swept), bytes(alone)) << swept << " against " << alone;
    }
  }
  std::ifstream in(dir + "/sweep/takes.json");
  const nlohmann::json index = nlohmann::json::parse(in);
  ASSERT_EQ(index["takes"].size(), 4u);
  EXPECT_EQ(index["takes"][2]["kind"], "vary");
  EXPECT_EQ(index["takes"][2]["sigma"], 2);
  EXPECT_EQ(index["takes"][3]["seed"], 8);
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
  // σ's one range, in the words the studio and OSC use too.
  EXPECT_NE(r.output.find("sigma must be in [0, 100], got -1"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/v"));

  r = test::run_choreo("generate --model '" + tiny("rnn") + "' --prompt '" +
                       test::shared_file("cmu/60_10_scaled.bvh") + "' --frames 5 --out '" + dir + "/g.json'");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("the prompt has 43 points, the model has 15"), std::string::npos)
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

// A dancer's take with a named skeleton (what a BVH from Vicon, Rokoko or Mixamo gives): seven
// joints, 240 frames of swinging limbs at 30 fps.
std::string dancer_bvh(const std::string& dir) {
  const std::string path = dir + "/dancer.bvh";
  std::string s =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  auto joint = [](const std::string& name, const std::string& offset, const std::string& inner) {
    return "  JOINT " + name + "\n  {\n    OFFSET " + offset +
           "\n    CHANNELS 3 Zrotation Xrotation Yrotation\n" + inner + "  }\n";
  };
  const std::string end = "    End Site\n    {\n      OFFSET 0 5 0\n    }\n";
  s += joint("Spine", "0 20 0", joint("Head", "0 50 0", end));
  s += joint("LeftUpLeg", "10 -5 0", joint("LeftFoot", "0 -85 0", end));
  s += joint("RightUpLeg", "-10 -5 0", joint("RightFoot", "0 -85 0", end));
  s += "}\nMOTION\nFrames: 240\nFrame Time: 0.0333333\n";
  for (int f = 0; f < 240; ++f) {
    const double t = f / 30.0;
    s += fmt::format("{} 90 {} 0 0 {}", 10 * std::sin(t), 5 * std::cos(t), 20 * std::sin(0.7 * t));
    for (int j = 0; j < 6; ++j)
      s += fmt::format(" {} {} 0", 15 * std::sin(t * (1 + 0.3 * j)),
                       25 * std::cos(t * (1 + 0.2 * j)));
    s += "\n";
  }
  std::ofstream(path) << s;
  return path;
}

const std::vector<std::string> kDancerJoints = {"Hips",     "Spine",      "Head",     "LeftUpLeg",
                                                "LeftFoot", "RightUpLeg", "RightFoot"};

// The issue: generate/vary/sample wrote NPY takes named p0..pN without a skeleton. Now every
// output keeps the dancer's names and skeleton: JSON itself, takes.json's "shape" (which the
// NPY takes beside it pick up), and BVH fitted to the skeleton with the dancer's joint names.
TEST(GenerateCli, TakesKeepTheDancersNamesAndSkeletonInEveryFormat) {
  const std::string dir = test::scratch_dir("gen-cli-skeleton");
  const std::string data = dancer_bvh(dir);
  const std::string model = dir + "/dancer.choreo";
  auto r = test::run_choreo(
      "train rnn --data '" + data + "' --out '" + model +
      "' --preset quick --layers 1 --hidden 16 --steps 8 --threads 1 --device cpu");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::vector<int> parents = {-1, 0, 1, 0, 3, 0, 5};

  r = test::run_choreo("generate --model '" + model + "' --frames 12 --count 2 --out '" + dir +
                       "/npy'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir + "/npy/takes.json");
  const auto index = nlohmann::json::parse(in);
  EXPECT_EQ(index["shape"]["names"].get<std::vector<std::string>>(), kDancerJoints);
  EXPECT_EQ(index["shape"]["skeleton"]["parents"].get<std::vector<int>>(), parents);
  EXPECT_EQ(index["takes"][0]["fps"], 30.0);

  for (const std::string format : {"json", "bvh", "c3d"}) {
    r = test::run_choreo("generate --model '" + model + "' --frames 12 --format " + format +
                         " --out '" + dir + "/" + format + "'");
    ASSERT_EQ(r.exit_code, 0) << format << ": " << r.output;
  }
  EXPECT_EQ(read_motion(dir + "/c3d/take_000.c3d").names, kDancerJoints);
  r = test::run_choreo("generate --model '" + model + "' --frames 12 --out '" + dir + "/one.bvh'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  // GLB, for three.js, Blender, Unity: the same fit in glTF's binary container.
  r = test::run_choreo("generate --model '" + model + "' --frames 12 --out '" + dir + "/one.glb'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(dir + "/one.glb").substr(0, 4), "glTF");
  r = test::run_choreo("generate --model '" + model + "' --frames 12 --format glb --no-mesh --out '" +
                       dir + "/glb'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_file(dir + "/glb/take_000.glb").substr(0, 4), "glTF");

  for (const std::string file :
       {"npy/take_001.npy", "json/take_000.json", "bvh/take_000.bvh", "one.bvh"}) {
    SCOPED_TRACE(file);
    r = test::run_choreo("inspect --json '" + dir + "/" + file + "'");
    ASSERT_EQ(r.exit_code, 0) << r.output;
    const auto j = nlohmann::json::parse(r.output)[0];
    EXPECT_EQ(j["points"].get<std::vector<std::string>>(), kDancerJoints);
    ASSERT_FALSE(j["parents"].is_null());
    EXPECT_EQ(j["parents"].get<std::vector<int>>(), parents);
    EXPECT_EQ(j["frames"], 12);
    EXPECT_EQ(j["fps"], 30.0);
    // NPY and JSON carry the model's up axis; a BVH's is read back from the generated motion.
    if (file.find(".bvh") == std::string::npos) EXPECT_EQ(j["up"], "y");
  }
  // The BVH is a hierarchy Blender imports: the root translates, every joint rotates.
  std::ifstream bvh(dir + "/bvh/take_000.bvh");
  const std::string text((std::istreambuf_iterator<char>(bvh)), std::istreambuf_iterator<char>());
  EXPECT_EQ(text.rfind("HIERARCHY\nROOT Hips\n", 0), 0u) << text.substr(0, 200);
  EXPECT_NE(text.find("JOINT LeftFoot"), std::string::npos);

  // sample (and vary, through the same writer) too.
  const std::string vae = dir + "/dancer.vae.choreo";
  r = test::run_choreo("train seq-vae --data '" + data + "' --out '" + vae +
                       "' --preset quick --layers 1 --hidden 16 --latent 8 --seq-len 16 --steps 8 "
                       "--threads 1 --device cpu");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run_choreo("sample --model '" + vae + "' --count 1 --format bvh --out '" + dir +
                       "/sampled'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = test::run_choreo("inspect --json '" + dir + "/sampled/take_000.bvh'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(nlohmann::json::parse(r.output)[0]["points"].get<std::vector<std::string>>(),
            kDancerJoints);
  // 4 s by default, chained from the model's 16-frame phrases; --frames N that many.
  EXPECT_EQ(nlohmann::json::parse(r.output)[0]["frames"].get<int>(), 120);
  r = test::run_choreo("sample --model '" + vae + "' --frames 70 --format json --out '" + dir + "/seventy.json'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_motion(dir + "/seventy.json").frames, 70);
  r = test::run_choreo("sample --model '" + vae + "' --frames 0 --out '" + dir + "/none.json'");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("--frames must be >= 1, got 0"), std::string::npos) << r.output;
  r = test::run_choreo("sample --model '" + vae + "' --frames 99999999 --out '" + dir + "/none.json'");
  EXPECT_NE(r.output.find("--frames must be 1 to 108000 (an hour at the model's 30 fps)"), std::string::npos) << r.output;
  EXPECT_FALSE(std::filesystem::exists(dir + "/none.json"));
}

TEST(GenerateCli, BvhOfAModelWithoutASkeletonIsAClearErrorAndWritesNothing) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("gen-cli-no-skeleton");
  for (const std::string out :
       {"--format bvh --out '" + dir + "/takes'", "--out '" + dir + "/one.bvh'"}) {
    auto r = test::run_choreo("generate --model '" + tiny("rnn") + "' --frames 5 --count 2 " + out);
    EXPECT_EQ(r.exit_code, 3) << r.output;
    EXPECT_NE(r.output.find(": BVH needs a skeleton, and these takes have none: the model was "
                            "trained on 15 points without a hierarchy, and they are not "
                            "Plug-in-Gait markers ("),
              std::string::npos)
        << r.output;
    EXPECT_NE(r.output.find("`choreo export TAKE OUT.bvh --skeleton SKELETON.bvh`"),
              std::string::npos)
        << r.output;
  }
  EXPECT_FALSE(fs::exists(dir + "/takes"));
  EXPECT_TRUE(fs::is_empty(dir)) << "no take, no temporary file";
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

namespace choreo {
namespace {

// `eval-motion --discriminate`: the classifier test on real takes against themselves (chance),
// and its refusal of too few takes.
TEST(EvalMotionCli, DiscriminatePrintsTheAccuracyBesideTheRealFloor) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("discriminate-cli");
  std::filesystem::create_directories(dir + "/real");
  for (const char* content : {"walk", "run", "kick", "bow", "punch", "slash"})
    std::filesystem::copy_file(
        test::shared_file(std::string("bandai-namco-1/dataset-1_") + content + "_normal_001.bvh"),
        dir + "/real/" + content + ".bvh");
  auto r = test::run_choreo("eval-motion '" + dir + "/real' --reference '" + dir + "/real' --discriminate --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const nlohmann::json j = nlohmann::json::parse(r.output);
  EXPECT_NEAR(j["accuracy"].get<double>(), 0.5, 0.1);
  EXPECT_TRUE(j["real_vs_real"].is_number());
  EXPECT_EQ(j["kinds"].size(), 4u);
  r = test::run_choreo("eval-motion '" + dir + "/real/walk.bvh' --reference '" + dir + "/real' --discriminate");
  EXPECT_NE(r.exit_code, 0);
  EXPECT_NE(r.output.find("the classifier test needs at least 2 generated takes"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace choreo
