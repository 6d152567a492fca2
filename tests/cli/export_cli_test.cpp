// `choreo export` and `choreo render` run as a user would: BVH round trips through the real
// executable, delegation to write_motion, flag errors, and the HTML player opened in headless
// Chromium with its frame counter advancing.
#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <regex>

#include "motion/atomic_file.h"
#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {

namespace fs = std::filesystem;
using choreo::test::run_choreo;

std::string quote(const std::string& s) { return "'" + s + "'"; }

TEST(ExportCli, BandaiTakeToBvhAndBack) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string in = choreo::test::shared_file("bandai-namco-1/dataset-1_dance-short_normal_001.bvh");
  const std::string out = choreo::test::scratch_dir("export-bandai") + "/dance.bvh";
  const auto r = run_choreo("export " + quote(in) + " " + quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("1901 frames, 22 joints; translation channels kept on Hips"), std::string::npos)
      << r.output;
  std::smatch m;
  ASSERT_TRUE(std::regex_search(r.output, m, std::regex(R"(error: mean ([0-9.]+) mm, max ([0-9.]+) mm)")))
      << r.output;
  EXPECT_LT(std::stod(m[2]), 0.01);
  const Motion a = read_motion(in), b = read_motion(out);
  ASSERT_EQ(a.frames, b.frames);
  ASSERT_EQ(a.names, b.names);
  double worst = 0;
  for (size_t k = 0; k < a.positions.size(); ++k)
    worst = std::max(worst, double(std::abs(a.positions[k] - b.positions[k])));
  EXPECT_LT(worst, 1e-3);  // cm
}

TEST(ExportCli, OrderUnitAndSkeletonFlags) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = choreo::test::scratch_dir("export-flags");
  const std::string cmu = choreo::test::shared_file("cmu/60_10_scaled.bvh");
  // A positions-only copy (as a model would generate) takes its hierarchy from --skeleton.
  auto r = run_choreo("export " + quote(cmu) + " " + quote(dir + "/take.npy"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_choreo("export " + quote(dir + "/take.npy") + " " + quote(dir + "/take.bvh") +
                 " --skeleton " + quote(cmu) + " --order XYZ --unit cm");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  const std::string text = read_file(dir + "/take.bvh");
  EXPECT_NE(text.find("CHANNELS 6 Xposition Yposition Zposition Xrotation Yrotation Zrotation"),
            std::string::npos);
  EXPECT_EQ(text.find("Zrotation Xrotation Yrotation"), std::string::npos);
  // Without --skeleton the .npy has nothing to fit.
  r = run_choreo("export " + quote(dir + "/take.npy") + " " + quote(dir + "/bad.bvh"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("has no skeleton and no Plug-in-Gait marker names"), std::string::npos)
      << r.output;
  EXPECT_FALSE(fs::exists(dir + "/bad.bvh"));
  r = run_choreo("export " + quote(cmu) + " " + quote(dir + "/x.bvh") + " --order XXY");
  EXPECT_EQ(r.exit_code, 3) << r.output;
}

TEST(ExportCli, MissingJointsListed) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = choreo::test::scratch_dir("export-missing");
  const std::string bandai = choreo::test::shared_file("bandai-namco-1/dataset-1_bow_active_001.bvh");
  const std::string cmu = choreo::test::shared_file("cmu/60_10_scaled.bvh");
  const auto r = run_choreo("export " + quote(bandai) + " " + quote(dir + "/x.bvh") +
                            " --skeleton " + quote(cmu));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("does not match the skeleton: missing 43 of its 43 joints: hip, abdomen"),
            std::string::npos)
      << r.output;
}

TEST(ExportCli, GlbOnARigListsWhatItLeftOut) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = choreo::test::scratch_dir("export-glb");
  const std::string bandai = choreo::test::shared_file("bandai-namco-1/dataset-1_bow_active_001.bvh");
  auto r = run_choreo("export " + quote(bandai) + " " + quote(dir + "/bow.glb") + " --rig mixamo");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("mixamo rig: 1 source joint not mapped (not written): joint_Root"),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("mixamo rig: 1 bone without a source joint (not written): mixamorig:Spine1"),
            std::string::npos) << r.output;
  EXPECT_NE(r.output.find("bow.glb: 128 frames, 21 joints"), std::string::npos) << r.output;
  const std::string glb = read_file(dir + "/bow.glb");
  EXPECT_EQ(glb.substr(0, 4), "glTF");
  EXPECT_NE(glb.find("\"mixamorig:LeftForeArm\""), std::string::npos);
  // The same rig's positions as JSON: what the GLB reproduces, under the rig's names.
  r = run_choreo("export " + quote(bandai) + " " + quote(dir + "/bow.json") + " --rig vrm");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(read_motion(dir + "/bow.json").names[0], "hips");
}

TEST(ExportCli, GlbFlagErrorsWriteNothing) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = choreo::test::scratch_dir("export-glb-errors");
  const std::string bandai = choreo::test::shared_file("bandai-namco-1/dataset-1_bow_active_001.bvh");
  write_file_atomically(dir + "/map.json", R"({"LeftElbow": "mixamorig:LeftForeArm"})");
  auto r = run_choreo("export " + quote(bandai) + " " + quote(dir + "/a.glb") + " --rig mixamo --rig-map " +
                      quote(dir + "/map.json"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("map.json: \"LeftElbow\": " + bandai + " has no joint of that name"),
            std::string::npos) << r.output;
  r = run_choreo("export " + quote(bandai) + " " + quote(dir + "/b.glb") + " --rig maya");
  EXPECT_NE(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("--rig"), std::string::npos) << r.output;
  r = run_choreo("export " + quote(bandai) + " " + quote(dir + "/c.bvh") + " --no-mesh");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("--no-mesh applies to GLB output only"), std::string::npos) << r.output;
  r = run_choreo("export " + quote(bandai) + " " + quote(dir + "/d.glb") + " --unit mm");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  for (const char* f : {"a.glb", "b.glb", "c.bvh", "d.glb"}) EXPECT_FALSE(fs::exists(dir + "/" + f)) << f;
}

TEST(RenderCli, PlayerAdvancesInHeadlessChromium) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = choreo::test::scratch_dir("render");
  const std::string html = dir + "/player.html";
  const auto r = run_choreo(
      "render " + quote(choreo::test::shared_file("cmu/60_10_scaled.bvh")) + " " +
      quote(choreo::test::shared_file("bandai-namco-1/dataset-1_dance-short_normal_001.bvh")) +
      " " + quote(html));
  if (r.exit_code == 4 && r.output.find("three.module.js") != std::string::npos)
    GTEST_SKIP() << "three.js is not installed (npm ci --prefix web): " << r.output;
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("2 takes, 1901 frames"), std::string::npos) << r.output;
  const std::string page = read_file(html);
  EXPECT_NE(page.find("id=\"frame\""), std::string::npos);
  EXPECT_EQ(page.find("src=\"http"), std::string::npos);  // nothing fetched from the network

  if (std::system("command -v chromium >/dev/null 2>&1") != 0)
    GTEST_SKIP() << "chromium is absent: the player was written but not opened";
  const std::string dom = dir + "/dom.html";
  const std::string cmd =
      "timeout 60 chromium --headless --no-sandbox --disable-gpu --disable-background-networking "
      "--virtual-time-budget=3000 --dump-dom " + quote("file://" + html) + " > " + quote(dom) +
      " 2>/dev/null";
  ASSERT_EQ(std::system(cmd.c_str()), 0) << cmd;
  const std::string after = read_file(dom);
  std::smatch m;
  ASSERT_TRUE(std::regex_search(after, m, std::regex(R"re(<span id="frame">(\d+)</span>)re")))
      << after.substr(0, 2000);
  EXPECT_GT(std::stoi(m[1]), 0);
  EXPECT_NE(after.find("data-renderer="), std::string::npos);  // the player script ran to the end
}

TEST(RenderCli, RejectsOtherOutputs) {
  CHOREO_REQUIRE_SHARED_DATA();
  const auto r = run_choreo("render " + quote(choreo::test::shared_file("cmu/60_10_scaled.bvh")) +
                            " out.gif");
  EXPECT_EQ(r.exit_code, 3) << r.output;
  EXPECT_NE(r.output.find("out.gif: render writes .html"), std::string::npos) << r.output;
}

}  // namespace
}  // namespace choreo
