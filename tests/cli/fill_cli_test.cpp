// `choreo fill` and `choreo vary --joints` run as the real executable: OUT keeps the input's
// frames, names and skeleton and equals it outside the gaps and the region; every bad request is
// a clear error that writes nothing.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {
namespace fs = std::filesystem;

std::string mariel() { return test::shared_file("mariel/mariel_selected_15x2000.json"); }
std::string cmu() { return test::shared_file("cmu/60_10_scaled.bvh"); }

std::string tiny_vae() {
  static std::string path;
  if (!path.empty()) return path;
  path = test::scratch_dir("fill-cli-model") + "/vae.choreo";
  auto r = test::run_choreo("train seq-vae --data '" + mariel() + "' --out '" + path +
                            "' --preset quick --layers 1 --hidden 16 --latent 8 --seq-len 16 "
                            "--steps 40 --threads 1 --device cpu");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  return path;
}

// The largest distance, in mm, between two takes' points over frames [start, end) for the points
// `keep` says (every point when empty).
double largest_mm(const Motion& a, const Motion& b, int start, int end, const std::vector<bool>& keep = {}) {
  double worst = 0;
  for (int t = start; t < end; ++t)
    for (int p = 0; p < a.points; ++p) {
      if (!keep.empty() && !keep[size_t(p)]) continue;
      double d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += double(a.at(t, p)[c] - b.at(t, p)[c]) * (a.at(t, p)[c] - b.at(t, p)[c]);
      // An unknown unit (the paper's JSON) is compared as it is.
      const double mm = millimetres_per_unit(a.unit) > 0 ? millimetres_per_unit(a.unit) : 1.0;
      worst = std::max(worst, std::sqrt(d2) * mm);
    }
  return worst;
}

TEST(FillCli, BvhInBvhOutKeepsTheInputOutsideTheGapAndTheRegion) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("fill-cli-bvh");
  auto r = test::run_choreo("fill --input '" + cmu() + "' --method smooth --gap 300:420 --joints arms --out '" +
                            dir + "/arms.bvh'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Motion in = read_motion(cmu()), out = read_motion(dir + "/arms.bvh");
  ASSERT_EQ(out.frames, in.frames);
  ASSERT_EQ(out.names, in.names);
  ASSERT_TRUE(out.skeleton);
  EXPECT_EQ(out.skeleton->parents, in.skeleton->parents);
  EXPECT_LT(largest_mm(out, in, 0, 300), 1e-3);
  EXPECT_LT(largest_mm(out, in, 420, in.frames), 1e-3);
  std::vector<bool> not_arms(size_t(in.points), true);
  for (const char* arm : {"lShldr", "lForeArm", "lHand", "rShldr", "rForeArm", "rHand"})
    not_arms[size_t(in.point_index(arm))] = false;
  for (int p = 0; p < in.points; ++p)  // fingers too
    if (in.names[size_t(p)].find("Thumb") != std::string::npos || in.names[size_t(p)].find("Index") != std::string::npos ||
        in.names[size_t(p)].find("Mid") != std::string::npos || in.names[size_t(p)].find("Ring") != std::string::npos ||
        in.names[size_t(p)].find("Pinky") != std::string::npos)
      not_arms[size_t(p)] = false;
  EXPECT_LT(largest_mm(out, in, 300, 420, not_arms), 1e-3);
  EXPECT_GT(largest_mm(out, in, 300, 420), 1.0);  // the arms were made anew
}

TEST(FillCli, ModelFillWritesChoicesWithTheirSettings) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("fill-cli-model-out");
  const std::string keys = dir + "/keys.csv";
  std::ofstream(keys) << "# a pinned pose and a hand where the dancer had it\n120, *\n5.5s, v11\n";
  auto r = test::run_choreo("fill --model '" + tiny_vae() + "' --input '" + mariel() +
                            "' --gap 100:140 --gap 5s:6s --keys '" + keys +
                            "' --count 2 --seed 5 --steps 10 --out '" + dir + "/takes'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  std::ifstream in(dir + "/takes/takes.json");
  const auto index = nlohmann::json::parse(in);
  ASSERT_EQ(index["takes"].size(), 2u);
  EXPECT_EQ(index["takes"][1]["kind"], "fill");
  EXPECT_EQ(index["takes"][1]["seed"], 6);
  EXPECT_EQ(index["takes"][0]["gaps"], nlohmann::json::parse("[[100, 140], [175, 210]]"));
  const Motion src = read_motion(mariel()), out = read_motion(dir + "/takes/take_000.npy");
  ASSERT_EQ(out.frames, src.frames);
  EXPECT_EQ(largest_mm(out, src, 0, 100), 0.0);
  EXPECT_EQ(largest_mm(out, src, 120, 121), 0.0);  // the pinned pose
}

TEST(FillCli, BadRequestsAreClearErrorsThatWriteNothing) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("fill-cli-errors");
  const std::string out = dir + "/out.npy";
  const auto fails = [&](const std::string& args, const std::string& words) {
    auto r = test::run_choreo(args + " --out '" + out + "'");
    EXPECT_NE(r.exit_code, 0) << args;
    EXPECT_NE(r.output.find(words), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out)) << args;
  };
  const std::string base = "fill --input '" + cmu() + "' --method linear";
  fails(base + " --gap 1100:1300", "gap 1100:1300 is outside the take, which has 1197 frames");
  fails(base + " --gap 50:50", "gap 50:50 is empty");
  fails(base + " --gap 100:200 --gap 150:250", "overlap or touch: ask for one gap 100:250");
  fails(base + " --gap 10", "expected S:E");
  fails(base + " --gap 100:200 --joints wings",
        "unknown body region or joint 'wings': this take has the groups arms, left-arm, right-arm, "
        "legs, left-leg, right-leg, head, torso, upper, lower, all");
  const std::string keys = dir + "/keys.csv";
  std::ofstream(keys) << "250, rHand, 0, 1, 0\n";
  fails(base + " --gap 100:200 --keys '" + keys + "'", "keys.csv:1: the key at frame 250 is outside every gap");
  std::ofstream(keys) << "150, tail\n";
  fails(base + " --gap 100:200 --keys '" + keys + "'", "keys.csv:1: unknown joint 'tail'");
  const std::string path = dir + "/path.csv";
  std::ofstream(path) << "time,x,z\n1.0, 0.5\n";
  fails(base + " --gap 100:200 --path '" + path + "'", "path.csv:2: expected TIME, X, Z");
  fails("fill --input '" + cmu() + "' --gap 100:200", "--model is required");
  fails("fill --model '" + tiny_vae() + "' --input '" + cmu() + "' --gap 100:200",
        "the input has 43 points, the model has 15");
}

TEST(FillCli, HelpDocumentsKeysAndGroups) {
  auto r = test::run_choreo("fill --help");
  ASSERT_EQ(r.exit_code, 0);
  for (const char* words : {"Keys file (--keys)", "FRAME_OR_TIME, JOINT [, X, Y, Z]", "left-arm",
                            "upper, lower", "Path file (--path)", "--count", "--seed"})
    EXPECT_NE(r.output.find(words), std::string::npos) << words;
}

TEST(FillCli, VaryJointsVariesOnlyTheRegion) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("fill-cli-vary");
  auto r = test::run_choreo("vary --model '" + tiny_vae() + "' --input '" + mariel() +
                            "' --start 200 --frames 32 --sigma 2 --joints legs --count 1 --out '" + dir + "/v.json'");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const Motion src = read_motion(mariel()).slice(200, 232), v = read_motion(dir + "/v.json");
  ASSERT_EQ(v.frames, 32);
  std::vector<bool> not_legs(15, true);
  for (int p : {6, 7, 12, 13}) not_legs[size_t(p)] = false;
  EXPECT_EQ(largest_mm(v, src, 0, 32, not_legs), 0.0);
  EXPECT_GT(largest_mm(v, src, 0, 32), 0.0);
}

}  // namespace
}  // namespace choreo
