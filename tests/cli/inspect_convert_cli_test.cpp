// The real `choreo` executable: inspect and convert on real takes, help text, and bad input
// (clear message, non-zero exit, no partial output).
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "models/model_file.h"  // kChoreoVersion
#include "motion/io.h"
#include "test_support.h"
#include "unit/c3d_bytes.h"

namespace fs = std::filesystem;
using choreo::test::run_choreo;
using choreo::test::scratch_dir;
using choreo::test::shared_file;

namespace {

std::string quote(const std::string& s) { return "'" + s + "'"; }

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

// `inspect --json` output, after any warnings the readers printed (run_choreo merges stderr).
nlohmann::json inspect_json(const std::string& args, const std::string& what) {
  auto r = run_choreo("inspect --json " + args);
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const size_t start = r.output.find("[\n");
  EXPECT_NE(start, std::string::npos) << what << ": " << r.output;
  return start == std::string::npos ? nlohmann::json::array()
                                    : nlohmann::json::parse(r.output.substr(start));
}

}  // namespace

TEST(CliHelp, EverySubcommandExplainsItsFlags) {
  auto top = run_choreo("--help");
  EXPECT_EQ(top.exit_code, 0) << top.output;
  for (const char* sub : {"inspect", "convert"}) {
    EXPECT_NE(top.output.find(sub), std::string::npos) << sub;
    auto help = run_choreo(std::string(sub) + " --help");
    EXPECT_EQ(help.exit_code, 0) << help.output;
    EXPECT_NE(help.output.find("--"), std::string::npos) << help.output;
  }
  auto convert = run_choreo("convert --help");
  EXPECT_NE(convert.output.find("--fill-gaps"), std::string::npos);
  EXPECT_NE(convert.output.find("none"), std::string::npos) << "defaults are shown";
}

// One version: what `choreo --version` says is what model files record.
TEST(CliHelp, VersionIsTheModelFilesVersion) {
  auto r = run_choreo("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.output, std::string("choreo ") + choreo::kChoreoVersion + "\n");
}

TEST(CliHelp, UnknownFlagIsAnArgumentError) {
  auto r = run_choreo("inspect --no-such-flag x.bvh");
  EXPECT_EQ(r.exit_code, 3) << r.output;
}

TEST(CliInspect, JsonDescribesRealTakes) {
  CHOREO_REQUIRE_SHARED_DATA();
  auto r = run_choreo("inspect --json " + quote(shared_file("cmu/60_10_scaled.bvh")) + " " +
                      quote(shared_file("c3d-org/pc_real.c3d")) + " " +
                      quote(shared_file("mariel/mariel_selected_15x2000.json")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  auto j = nlohmann::json::parse(r.output);
  ASSERT_EQ(j.size(), 3u);
  EXPECT_EQ(j[0]["frames"], 1197);
  EXPECT_NEAR(j[0]["fps"].get<double>(), 120.0, 1e-3);
  EXPECT_EQ(j[0]["points"].size(), 43u);
  EXPECT_EQ(j[0]["parents"].size(), 43u);
  EXPECT_EQ(j[0]["up"], "y");
  EXPECT_EQ(j[1]["frames"], 89);
  EXPECT_EQ(j[1]["points"].size(), 36u);
  EXPECT_TRUE(j[1]["parents"].is_null());
  EXPECT_EQ(j[1]["unit"], "mm");
  EXPECT_EQ(j[1]["up"], "z");
  EXPECT_EQ(j[1]["missing_samples"], 228);
  EXPECT_FALSE(j[1]["gaps"].empty());
  EXPECT_EQ(j[2]["frames"], 2000);
  EXPECT_EQ(j[2]["points"].size(), 15u);
  EXPECT_EQ(j[2]["edges"], 20);
}

TEST(CliInspect, HumanReportNamesGaps) {
  CHOREO_REQUIRE_SHARED_DATA();
  auto r = run_choreo("inspect " + quote(shared_file("c3d-org/dec_int.c3d")));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("89 at 50 fps"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("228 of 3204 samples"), std::string::npos) << r.output;
}

// Two markers labelled 100000 used to share one key: 29 markers gave 19 keys and gaps that did
// not add up to missing_samples. Every marker keeps its own key now, in C3D and in a choreo
// JSON with repeated names alike.
TEST(CliInspect, RepeatedLabelsKeepEveryMarkersGaps) {
  const std::string dir = scratch_dir("inspect-repeats");
  choreo::test::C3dBytes spec;
  spec.labels = {"100000", "LKNE", "100000"};
  spec.gaps = {{0, 0}, {1, 0}, {1, 1}, {2, 2}, {3, 2}};
  write_text(dir + "/dup.c3d", spec.build());
  write_text(dir + "/dup.json",
             R"({"format": "choreo-motion", "version": 1, "names": ["a", "a"],
                 "frames": [[0, 0, 0, null, null, null], [1, 1, 1, 2, 2, 2]]})");
  auto j = inspect_json(quote(dir + "/dup.c3d") + " " + quote(dir + "/dup.json"), "repeats");
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["points"], (nlohmann::json{"100000", "LKNE", "100000~2"}));
  EXPECT_EQ(j[0]["gaps"]["100000"], nlohmann::json::parse("[[0, 2]]"));
  EXPECT_EQ(j[0]["gaps"]["LKNE"], nlohmann::json::parse("[[1, 1]]"));
  EXPECT_EQ(j[0]["gaps"]["100000~2"], nlohmann::json::parse("[[2, 2]]"));
  EXPECT_EQ(j[0]["missing_samples"], 5);
  EXPECT_EQ(j[1]["points"], (nlohmann::json{"a", "a"}));  // JSON names are the file's own
  EXPECT_EQ(j[1]["gaps"].size(), 1u);
  EXPECT_EQ(j[1]["gaps"]["a~2"], nlohmann::json::parse("[[0, 1]]"));
}

// Plug-in Gait's angles, forces and powers are stored as points; their values are not
// positions and used to widen `bounds`.
TEST(CliInspect, ModelOutputsAreSkippedAndCountedUnlessAskedFor) {
  const std::string dir = scratch_dir("inspect-model-outputs");
  choreo::test::C3dBytes spec;
  spec.labels = {"LASI", "RASI", "LHipAngles"};
  spec.point_strings = {{"ANGLES", {"LHipAngles"}}};
  write_text(dir + "/pig.c3d", spec.build());
  auto j = inspect_json(quote(dir + "/pig.c3d"), "default");
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["points"], (nlohmann::json{"LASI", "RASI"}));
  EXPECT_EQ(j[0]["model_outputs_skipped"], 1);
  EXPECT_EQ(j[0]["bounds"]["max"][0], choreo::test::C3dBytes::x(3, 1));

  j = inspect_json("--model-outputs " + quote(dir + "/pig.c3d"), "--model-outputs");
  ASSERT_EQ(j.size(), 1u);
  EXPECT_EQ(j[0]["point_count"], 3);
  EXPECT_EQ(j[0]["model_outputs_skipped"], 0);
  EXPECT_EQ(j[0]["bounds"]["max"][0], choreo::test::C3dBytes::x(3, 2));

  auto human = run_choreo("inspect " + quote(dir + "/pig.c3d"));
  ASSERT_EQ(human.exit_code, 0) << human.output;
  EXPECT_NE(human.output.find("skipped   1 model outputs"), std::string::npos) << human.output;
}

// A float32 rate is printed as the number the file means, not the float's binary expansion.
TEST(CliInspect, FrameRatesPrintAsTheFileMeansThem) {
  const std::string dir = scratch_dir("inspect-rates");
  choreo::test::C3dBytes spec;
  spec.rate = std::nextafter(25.0f, 26.0f);  // 25.0000019
  write_text(dir + "/a.c3d", spec.build());
  spec.rate = 29.97f;
  write_text(dir + "/b.c3d", spec.build());
  auto r = run_choreo("inspect --json " + quote(dir + "/a.c3d") + " " + quote(dir + "/b.c3d"));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("\"fps\": 25.0,"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("\"fps\": 29.97,"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("25.000001"), std::string::npos) << r.output;
}

// BVH has no up field: a Z-up file (head above the feet along Z) says "z", a file with no head
// or feet to tell by says "unknown" rather than guessing "y".
TEST(CliInspect, BvhUpAxisIsDetectedOrUnknown) {
  const std::string dir = scratch_dir("inspect-bvh-up");
  const std::string motion = "}\nMOTION\nFrames: 2\nFrame Time: 0.04\n" +
                             std::string("0 0 0 0 0 0 0 0 0 0 0 0\n") + "0 0 0 0 0 0 0 0 0 0 0 0\n";
  auto joint = [](const std::string& name, const std::string& offset) {
    return "  JOINT " + name + "\n  {\n    OFFSET " + offset +
           "\n    CHANNELS 3 Zrotation Xrotation Yrotation\n    End Site\n    {\n      OFFSET 0 0 "
           "0\n    }\n  }\n";
  };
  const std::string root =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Xrotation Yrotation\n";
  write_text(dir + "/z_up.bvh",
             root + joint("Head", "0 0 70") + joint("LeftFoot", "10 0 -90") + motion);
  write_text(dir + "/nameless.bvh", root + joint("a", "0 0 70") + joint("b", "10 0 -90") + motion);
  auto j = inspect_json(quote(dir + "/z_up.bvh") + " " + quote(dir + "/nameless.bvh"), "bvh up");
  ASSERT_EQ(j.size(), 2u);
  EXPECT_EQ(j[0]["up"], "z");
  EXPECT_EQ(j[0]["unit"], "cm");  // 160 tall along z
  EXPECT_EQ(j[1]["up"], "unknown");
}

TEST(CliConvert, C3dThroughEveryFormatKeepsMarkersAndGaps) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = scratch_dir("convert-roundtrip");
  const std::string src = shared_file("c3d-org/pc_real.c3d");
  choreo::Motion original = choreo::read_motion(src);
  for (const char* ext : {".npy", ".json", ".csv", ".c3d"}) {
    const std::string out = dir + "/take" + ext;
    auto r = run_choreo("convert -q " + quote(src) + " " + quote(out));
    ASSERT_EQ(r.exit_code, 0) << ext << ": " << r.output;
    choreo::Motion back = choreo::read_motion(out, {.fps = 50.0f});
    ASSERT_EQ(back.frames, original.frames) << ext;
    ASSERT_EQ(back.points, original.points) << ext;
    EXPECT_EQ(back.missing_samples(), original.missing_samples()) << ext;
    for (int f = 0; f < back.frames; ++f)
      for (int p = 0; p < back.points; ++p)
        if (original.is_valid(f, p))
          for (int k = 0; k < 3; ++k) ASSERT_EQ(back.at(f, p)[k], original.at(f, p)[k]) << ext;
  }
}

TEST(CliConvert, PreprocessingFlagsApply) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = scratch_dir("convert-preprocess");
  const std::string out = dir + "/salsa.npy";
  auto r = run_choreo("convert -q --fps 30 --unit m --up z --center " +
                      quote(shared_file("cmu/60_10_scaled.bvh")) + " " + quote(out));
  // The CMU take's unit may be unknown (a rescaled figure): then --unit must refuse clearly.
  if (r.exit_code != 0) {
    EXPECT_NE(r.output.find("unit"), std::string::npos) << r.output;
    EXPECT_FALSE(fs::exists(out));
    r = run_choreo("convert -q --fps 30 --up z --center " +
                   quote(shared_file("cmu/60_10_scaled.bvh")) + " " + quote(out));
  }
  ASSERT_EQ(r.exit_code, 0) << r.output;
  choreo::Motion m = choreo::read_motion(out, {.fps = 30.0f});
  EXPECT_NEAR(m.frames, 1197 / 4, 2);
  // Centred: every frame's mean horizontal (x, y for Z-up) position is ~0.
  for (int f = 0; f < m.frames; f += 37) {
    double sx = 0, sy = 0;
    for (int p = 0; p < m.points; ++p) sx += m.at(f, p)[0], sy += m.at(f, p)[1];
    EXPECT_NEAR(sx / m.points, 0.0, 1e-4);
    EXPECT_NEAR(sy / m.points, 0.0, 1e-4);
  }
}

TEST(CliConvert, PointSelectionByName) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string out = scratch_dir("convert-points") + "/feet.json";
  auto r = run_choreo("convert -q --points v0,v1,v2 " +
                      quote(shared_file("mariel/mariel_selected_15x2000.json")) + " " + quote(out));
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_EQ(choreo::read_motion(out).points, 3);
  auto bad = run_choreo("convert -q --points v0,nose " +
                        quote(shared_file("mariel/mariel_selected_15x2000.json")) + " " + quote(out + ".x.json"));
  EXPECT_EQ(bad.exit_code, 3) << bad.output;
  EXPECT_NE(bad.output.find("no point named nose"), std::string::npos) << bad.output;
}

TEST(CliBadInput, TruncatedBvhNamesTheLineAndWritesNothing) {
  const std::string dir = scratch_dir("bad-bvh");
  write_text(dir + "/bad.bvh",
             "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n  CHANNELS 6 Xposition Yposition Zposition "
             "Zrotation Xrotation Yrotation\n  End Site\n  {\n    OFFSET 0 1 0\n  }\n}\nMOTION\n"
             "Frames: 2\nFrame Time: 0.0333333\n0 0 0 0 0 0\n0 0 0 0\n");
  auto r = run_choreo("convert " + quote(dir + "/bad.bvh") + " " + quote(dir + "/out.npy"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.bvh:15:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/out.npy"));
  for (auto& e : fs::directory_iterator(dir))
    EXPECT_EQ(e.path().filename().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(CliBadInput, WrongMagicAndMissingFiles) {
  const std::string dir = scratch_dir("bad-magic");
  write_text(dir + "/fake.npy", "this is not numpy");
  auto r = run_choreo("inspect " + quote(dir + "/fake.npy"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("fake.npy"), std::string::npos) << r.output;

  auto missing = run_choreo("inspect " + quote(dir + "/nope.bvh"));
  EXPECT_EQ(missing.exit_code, 4) << missing.output;
  EXPECT_NE(missing.output.find("nope.bvh"), std::string::npos) << missing.output;

  write_text(dir + "/take.txt", "1 2 3");
  auto unknown = run_choreo("inspect " + quote(dir + "/take.txt"));
  EXPECT_EQ(unknown.exit_code, 3) << unknown.output;
  EXPECT_NE(unknown.output.find("unknown file type '.txt'"), std::string::npos) << unknown.output;
}

TEST(CliBadInput, CsvWithTextCellWritesNothing) {
  const std::string dir = scratch_dir("bad-csv");
  write_text(dir + "/bad.csv", "a_x,a_y,a_z\n1,2,3\n4,abc,6\n");
  auto r = run_choreo("convert " + quote(dir + "/bad.csv") + " " + quote(dir + "/out.json"));
  EXPECT_EQ(r.exit_code, 2) << r.output;
  EXPECT_NE(r.output.find("bad.csv:3:"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir + "/out.json"));
}
