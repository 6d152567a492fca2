// read_motion / write_motion dispatch: extensions, directory expansion, presets applied on read,
// and writes that never leave a partial file.
#include "motion/io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/json_io.h"
#include "motion/presets.h"
#include "test_support.h"

namespace choreo {
namespace {
namespace fs = std::filesystem;

using test::error_of;

std::vector<std::string> directory_listing(const std::string& dir) {
  std::vector<std::string> names;
  for (auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

void touch(const std::string& path) { std::ofstream(path) << "x"; }

TEST(Io, FormatFromPath) {
  EXPECT_EQ(format_from_path("a/take.bvh"), Format::Bvh);
  EXPECT_EQ(format_from_path("take.C3D"), Format::C3d);
  EXPECT_EQ(format_from_path("take.npy"), Format::Npy);
  EXPECT_EQ(format_from_path("dir.v2/take.Json"), Format::Json);
  EXPECT_EQ(format_from_path("take.csv"), Format::Csv);
  EXPECT_STREQ(to_string(Format::C3d), "c3d");
  EXPECT_EQ(error_of([] { format_from_path("notes/take.txt"); }),
            "notes/take.txt: unknown file type '.txt', expected .bvh, .c3d, .npy, .json or .csv");
  EXPECT_EQ(error_of([] { format_from_path("take"); }),
            "take: unknown file type '', expected .bvh, .c3d, .npy, .json or .csv");
}

TEST(Io, ExpandMotionPaths) {
  const std::string dir = test::scratch_dir("expand");
  fs::create_directories(dir + "/sub/deeper");
  fs::create_directories(dir + "/empty");
  touch(dir + "/b.bvh");
  touch(dir + "/a.npy");
  touch(dir + "/notes.txt");
  touch(dir + "/sub/c.CSV");
  touch(dir + "/sub/deeper/d.json");
  touch(dir + "/sub/deeper/e.c3d");
  const auto found = expand_motion_paths({dir});
  EXPECT_EQ(found,
            (std::vector<std::string>{dir + "/a.npy", dir + "/b.bvh", dir + "/sub/c.CSV",
                                      dir + "/sub/deeper/d.json", dir + "/sub/deeper/e.c3d"}));
  // Files are kept as given, in the order given, before the directory's contents.
  EXPECT_EQ(expand_motion_paths({dir + "/b.bvh", dir + "/sub/deeper"}),
            (std::vector<std::string>{dir + "/b.bvh", dir + "/sub/deeper/d.json",
                                      dir + "/sub/deeper/e.c3d"}));
  EXPECT_EQ(error_of([&] { expand_motion_paths({dir + "/missing.bvh"}); }),
            dir + "/missing.bvh: no such file or directory");
  EXPECT_EQ(error_of([&] { expand_motion_paths({dir + "/empty"}); }),
            dir + "/empty: directory holds no .bvh, .c3d, .npy, .json or .csv file");
}

TEST(Io, ReadMotionAppliesWeb15PresetToMariel) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string path = test::shared_file("mariel/mariel_selected_15x2000.json");
  Motion m = read_motion(path);
  EXPECT_EQ(m.points, 15);
  EXPECT_EQ(m.frames, 2000);
  EXPECT_EQ(m.fps, 35.0f);
  EXPECT_EQ(m.up, UpAxis::Z);
  ASSERT_EQ(m.edges.size(), 20u);
  EXPECT_EQ(m.edges[0].from, std::vector<int>{0});  // the web page's first edge is [0, 10]
  EXPECT_EQ(m.edges[0].to, std::vector<int>{10});
  EXPECT_EQ(m.names[14], "v14");
  ReadOptions plain;
  plain.apply_presets = false;
  Motion raw = read_motion(path, plain);
  EXPECT_TRUE(raw.edges.empty());
  EXPECT_EQ(raw.names[14], "p14");
}

TEST(Io, ReadMotionAppliesVicon53PresetToCsv) {
  const auto& preset = vicon53_preset();
  ASSERT_EQ(preset.names.size(), 53u);
  std::string text = "frame";
  for (const auto& n : preset.names) text += "," + n + "_x," + n + "_y," + n + "_z";
  text += "\n";
  for (int f = 0; f < 5; ++f) {
    text += std::to_string(f);
    for (size_t p = 0; p < preset.names.size(); ++p)
      text += "," + std::to_string(p) + "," + std::to_string(f) + ",1000";
    text += "\n";
  }
  const std::string path = test::scratch_dir("vicon_csv") + "/vicon.csv";
  write_file_atomically(path, text);
  Motion m = read_motion(path);
  EXPECT_EQ(m.points, 53);
  EXPECT_EQ(m.frames, 5);
  EXPECT_EQ(m.names, preset.names);
  EXPECT_FALSE(m.edges.empty());
  EXPECT_EQ(m.edges.size(), preset.edges.size());
  EXPECT_EQ(m.at(4, 52)[0], 52.0f);
  EXPECT_EQ(m.at(4, 52)[1], 4.0f);
}

TEST(Io, WriteMotionToBvhIsRefused) {
  const std::string dir = test::scratch_dir("write_bvh");
  Motion m(3, 2, 30.0f);
  EXPECT_EQ(error_of([&] { write_motion(dir + "/out.bvh", m); }),
            dir +
                "/out.bvh: BVH output needs joint rotations; use `choreo export` (it fits a "
                "skeleton to the positions)");
  EXPECT_TRUE(directory_listing(dir).empty());
}

TEST(Io, WriteMotionNeverLeavesAPartialFile) {
  const std::string dir = test::scratch_dir("write_invalid");
  Motion bad(3, 2, 30.0f);
  bad.positions.pop_back();  // inconsistent sizes
  for (const char* ext : {".npy", ".json", ".csv", ".c3d"}) {
    const std::string path = dir + "/out" + ext;
    EXPECT_EQ(error_of([&] { write_motion(path, bad); }),
              path + ": holds 17 values, expected frames*points*3 = 18");
    EXPECT_FALSE(fs::exists(path)) << path;
  }
  // A motion that validates but cannot be encoded (a CSV name with a comma) fails the same way,
  // and an existing destination keeps its old content.
  Motion comma(3, 2, 30.0f);
  comma.names[1] = "a,b";
  const std::string existing = dir + "/keep.csv";
  write_file_atomically(existing, std::string("old"));
  EXPECT_THROW(write_motion(existing, comma), Error);
  EXPECT_EQ(read_file(existing), "old");
  EXPECT_EQ(directory_listing(dir), std::vector<std::string>{"keep.csv"});  // no temporary files
}

TEST(Io, WriteThenReadEachFormat) {
  const std::string dir = test::scratch_dir("write_read");
  Motion m(6, 3, 30.0f);
  for (size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = float(i) * 0.37f - 2.0f;
  m.names = {"a", "b", "c"};
  m.set_valid(2, 1, false);
  std::fill_n(m.at(2, 1), 3, 0.0f);
  ReadOptions o;
  o.npy_layout = "frames-points-xyz";
  for (const char* ext : {".npy", ".json", ".csv"}) {
    const std::string path = dir + "/take" + ext;
    write_motion(path, m);
    Motion back = read_motion(path, o);
    EXPECT_EQ(back.frames, 6) << ext;
    EXPECT_EQ(back.points, 3) << ext;
    EXPECT_EQ(back.positions, m.positions) << ext;
    EXPECT_EQ(back.valid, m.valid) << ext;
    EXPECT_EQ(back.fps, 30.0f) << ext;
  }
  EXPECT_EQ(directory_listing(dir),
            (std::vector<std::string>{"take.csv", "take.json", "take.npy"}));
}

// Bytes in memory go through the same format code as files: what write_motion writes is
// encode_motion's bytes, and parse_motion reads them back as read_motion does.
TEST(Io, BytesAndFilesAreOneFormatCode) {
  const std::string dir = test::scratch_dir("bytes_files");
  Motion m(4, 2, 25.0f);
  for (size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = float(i) * 0.5f;
  m.names = {"a", "b"};
  for (Format f : {Format::Npy, Format::Json, Format::Csv, Format::C3d}) {
    const std::string path = dir + "/take." + to_string(f);
    write_motion(path, m);
    const std::string bytes = encode_motion(m, f, path);
    EXPECT_EQ(read_file(path), bytes) << to_string(f);
    const Motion a = parse_motion(bytes, path);
    const Motion b = read_motion(path);
    EXPECT_EQ(a.positions, b.positions) << to_string(f);
    EXPECT_EQ(a.names, b.names) << to_string(f);
    EXPECT_EQ(parse_format(to_string(f)), f);
  }
  EXPECT_EQ(error_of([&] { encode_motion(m, Format::Bvh, "t.bvh"); }),
            "t.bvh: BVH output needs joint rotations; use `choreo export` (it fits a skeleton to "
            "the positions)");
  EXPECT_EQ(error_of([&] { parse_format("gif"); }),
            "unknown format 'gif', expected bvh, c3d, npy, json or csv");
  EXPECT_EQ(error_of([&] { parse_motion("HIERARCHY\n", "bad.bvh"); }).rfind("bad.bvh:", 0), 0u);
}

TEST(Io, OneSamePointsCheck) {
  Motion take(2, 3, 30.0f);
  take.names = {"LTOE", "RTOE", "HEAD"};
  EXPECT_NO_THROW(require_same_points(take, 3, {"LTOE", "RTOE", "HEAD"}, "the take", "the model"));
  EXPECT_NO_THROW(require_same_points(take, 3, {"p0", "p1", "p2"}, "the take", "the model"));
  EXPECT_EQ(
      error_of([&] { require_same_points(take, 4, {}, "generated take", "the reference"); }),
      "generated take has 3 points, the reference has 4");
  EXPECT_EQ(error_of([&] {
              require_same_points(take, 3, {"LTOE", "LTOE", "HEAD"}, "the prompt", "the model");
            }),
            "the prompt: point 1 is 'RTOE', the model's is 'LTOE'");
}

// What generate, vary and sample write into a directory: takes.json's "shape" carries the
// model's names and skeleton, which NPY (and CSV) cannot hold.
TEST(Io, NpyAndCsvTakesGetTheNamesAndSkeletonOfTheirTakesIndex) {
  const std::string dir = test::scratch_dir("take-index");
  Motion like(0, 3, 35.0f);
  like.names = {"Hips", "Spine", "Head"};
  like.skeleton = Skeleton{{-1, 0, 1}, {Vec3{0, 0, 0}, Vec3{0, 20, 0}, Vec3{0, 30, 0}}, {}};
  like.up = UpAxis::Z;
  like.unit = Unit::Centimetre;
  Motion take = test::swinging_phrase(12, 3, 35.0f);
  write_motion(dir + "/take_000.npy", take);
  write_motion(dir + "/take_001.csv", [&] {
    Motion named = take;
    named.names = like.names;
    return named;
  }());
  write_motion(dir + "/other.npy", take);
  nlohmann::json index = {
      {"shape", motion_to_json(like)},
      {"takes",
       {{{"file", "take_000.npy"}, {"fps", 35.0}}, {{"file", "take_001.csv"}, {"fps", 35.0}}}}};
  write_file_atomically(dir + "/takes.json", index.dump());

  for (const char* file : {"take_000.npy", "take_001.csv"}) {
    SCOPED_TRACE(file);
    const Motion m = read_motion(dir + "/" + file);
    EXPECT_EQ(m.names, like.names);
    ASSERT_TRUE(m.skeleton.has_value());
    EXPECT_EQ(m.skeleton->parents, (std::vector<int>{-1, 0, 1}));
    EXPECT_EQ(m.fps, 35.0f);
    EXPECT_EQ(m.up, UpAxis::Z);
    EXPECT_EQ(m.unit, Unit::Centimetre);
    EXPECT_EQ(m.positions, take.positions);
  }
  ReadOptions at_25;
  at_25.fps = 25.0f;  // an explicit rate still wins
  EXPECT_EQ(read_motion(dir + "/take_000.npy", at_25).fps, 25.0f);
  // A file the index does not list is read as it is.
  const Motion other = read_motion(dir + "/other.npy");
  EXPECT_EQ(other.names[2], "p2");
  EXPECT_FALSE(other.skeleton.has_value());

  // A damaged index is a warning naming it; the take itself still reads.
  write_file_atomically(dir + "/takes.json", "{\"shape\": ");
  testing::internal::CaptureStderr();
  const Motion plain = read_motion(dir + "/take_000.npy");
  const std::string warning = testing::internal::GetCapturedStderr();
  EXPECT_EQ(warning.rfind(dir + "/takes.json: warning: not valid JSON (", 0), 0u) << warning;
  EXPECT_NE(warning.find("; reading take_000.npy without its names and skeleton\n"),
            std::string::npos)
      << warning;
  EXPECT_EQ(plain.names[0], "p0");
  // An index whose shape has other points than the take: a warning, the take as it is.
  index["shape"]["names"] = {"a", "b"};
  index["shape"]["skeleton"] = nullptr;
  write_file_atomically(dir + "/takes.json", index.dump());
  testing::internal::CaptureStderr();
  EXPECT_EQ(read_motion(dir + "/take_000.npy").names[0], "p0");
  EXPECT_EQ(testing::internal::GetCapturedStderr(),
            dir +
                "/takes.json: warning: its shape has 2 points, take_000.npy has 3; reading "
                "take_000.npy without its names and skeleton\n");
}

}  // namespace
}  // namespace choreo
