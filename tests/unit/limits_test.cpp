// Limits (src/motion/limits.h): files whose headers or counts claim absurd sizes end in a clear
// choreo::Error before anything that size is allocated — no bad_alloc, no OOM kill, no stack
// overflow. Each test states the size the file claims and the few bytes it really holds.
#include "motion/limits.h"

#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>

#include "motion/bvh.h"
#include "motion/c3d.h"
#include "motion/csv.h"
#include "motion/error.h"
#include "motion/io.h"
#include "motion/json_io.h"
#include "motion/npy.h"
#include "test_support.h"

namespace choreo {
namespace {

// The message of the choreo::Error `parse` throws; fails the test for anything else.
template <typename F>
std::string error_of(F&& parse, ErrorKind* kind = nullptr) {
  try {
    parse();
  } catch (const Error& e) {
    if (kind) *kind = e.kind();
    return e.what();
  } catch (const std::exception& e) {
    ADD_FAILURE() << "expected choreo::Error, got " << typeid(e).name() << ": " << e.what();
    return "";
  }
  ADD_FAILURE() << "expected choreo::Error, nothing was thrown";
  return "";
}

void put_u16(std::string& s, size_t at, uint16_t v) {
  s[at] = char(v & 0xff);
  s[at + 1] = char(v >> 8);
}
void put_f32(std::string& s, size_t at, float v) { std::memcpy(&s[at], &v, 4); }

// ---------------------------------------------------------------- the helpers themselves

TEST(Limits, CheckMotionSizeNamesTheLimit) {
  EXPECT_NO_THROW(check_motion_size("a.bvh", kMaxFrames, 1));
  EXPECT_EQ(error_of([] { check_motion_size("a.bvh", kMaxFrames + 1, 1); }),
            "a.bvh: 10,000,001 frames exceeds choreo's limit of 10,000,000 frames");
  EXPECT_EQ(error_of([] { check_motion_size("a.c3d", 10, kMaxPoints + 1); }),
            "a.c3d: 100,001 points exceeds choreo's limit of 100,000 points");
  // Each count is allowed, the product is not: 1e7 × 100 × 12 bytes = 12 GB.
  EXPECT_EQ(error_of([] { check_motion_size("a.npy", 10'000'000, 100); }),
            "a.npy: 10,000,000 frames × 100 points need 12,000,000,000 bytes of positions, "
            "more than choreo's limit of 2,147,483,648 bytes");
}

TEST(Limits, JsonDepthPrescanSkipsBracketsInStrings) {
  EXPECT_NO_THROW(check_json_depth(R"({"a": "[[[[[[[[[[[[", "b": [[1]]})", "x.json", 3));
  EXPECT_EQ(error_of([] { check_json_depth(R"({"a": [[["\"]"]]]})", "x.json", 3); }),
            "x.json: byte 8: JSON nests deeper than 3 levels (choreo's limit)");
}

// A file over 4 GiB is refused from its size alone; the file is sparse, so it costs no disk.
TEST(Limits, MotionFileOverFourGibIsRefusedBeforeReading) {
  const std::string path = test::scratch_dir("limits_big") + "/huge.bvh";
  {
    std::ofstream out(path, std::ios::binary);
    ASSERT_TRUE(out.good());
  }
  ASSERT_EQ(::truncate(path.c_str(), off_t(kMaxFileBytes + 1)), 0) << std::strerror(errno);
  ErrorKind kind = ErrorKind::BadInput;
  EXPECT_EQ(error_of([&] { read_motion(path); }, &kind),
            path + ": is 4,294,967,297 bytes, more than choreo's limit of 4,294,967,296 bytes for a "
                   "motion file");
  EXPECT_EQ(kind, ErrorKind::Io);
  std::filesystem::remove(path);
}

// ---------------------------------------------------------------- NPY

std::string npy_with_shape(const std::string& shape, const std::string& data) {
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape + ", }";
  header.append((64 - (10 + header.size() + 1) % 64) % 64, ' ');
  header += '\n';
  std::string s = "\x93NUMPY\x01";
  s.push_back('\0');
  s.push_back(char(header.size() & 0xff));
  s.push_back(char(header.size() >> 8));
  return s + header + data;
}

TEST(Limits, NpyShapeClaimingATrillionFramesFailsOnTheByteCount) {
  const std::string bytes = npy_with_shape("(1000000000000, 53, 3)", std::string(12, '\0'));
  EXPECT_EQ(error_of([&] { parse_npy(bytes, "big.npy"); }),
            "big.npy: byte 128: data holds 12 bytes, shape (1000000000000, 53, 3) needs "
            "636000000000000");
}

TEST(Limits, NpyShapeWhoseProductWrapsFailsCleanly) {
  const std::string bytes = npy_with_shape("(4294967296, 4294967296, 3)", "");
  EXPECT_EQ(error_of([&] { parse_npy(bytes, "wrap.npy"); }),
            "wrap.npy: byte 128: data holds 0 bytes, shape (4294967296, 4294967296, 3) needs more "
            "than 2^64");
}

// Zero points hold zero bytes, so the byte check passes: the frame limit must catch it (the
// reader would otherwise loop twenty million times over nothing).
TEST(Limits, NpyEmptyArrayClaimingTwentyMillionFramesHitsTheFrameLimit) {
  const std::string bytes = npy_with_shape("(20000000, 0, 3)", "");
  EXPECT_EQ(error_of([&] { parse_npy(bytes, "empty.npy"); }),
            "empty.npy: 20,000,000 frames exceeds choreo's limit of 10,000,000 frames");
}

// ---------------------------------------------------------------- C3D

// One point, float storage, Intel; `params` are raw parameter records after the POINT group.
// The header's frame range is 1..last_frame; `data_bytes` zero bytes of frames follow.
std::string c3d_file(uint16_t last_frame, size_t data_bytes, const std::string& params = "",
                     uint16_t header_data_start = 3) {
  std::string s(512, '\0');
  s[0] = 2;
  s[1] = 0x50;
  put_u16(s, 2, 1);  // points
  put_u16(s, 6, 1);
  put_u16(s, 8, last_frame);
  put_f32(s, 12, -1.0f);  // float storage
  put_u16(s, 16, header_data_start);
  put_f32(s, 20, 100.0f);
  std::string section = {1, 0x50, 1, 84};
  section += std::string("\x05\xff" "POINT\x03\x00\x00", 10);  // group 1, no description
  section += params;
  section.resize(512, '\0');
  return s + section + std::string(data_bytes, '\0');
}

// A parameter record of group 1: name, next-record offset, type, dims, data, no description.
std::string c3d_param(const std::string& name, int type, const std::string& dims,
                      const std::string& data) {
  std::string body;
  body += char(type);
  body += char(dims.size());
  body += dims + data + '\0';
  std::string r;
  r += char(name.size());
  r += char(1);
  r += name;
  const uint16_t next = uint16_t(2 + body.size());
  r += char(next & 0xff);
  r += char(next >> 8);
  return r + body;
}

// The header claims 65535 frames; 1 KB of data holds 64 frames of one float point (16 bytes
// each). The reader takes the frames present (with a warning) and never sizes anything by the
// claim.
TEST(Limits, C3dHeaderClaiming65535FramesWithOneKilobyteReadsThePresentFrames) {
  const std::string bytes = c3d_file(65535, 1024);
  Motion m = parse_c3d(bytes, "short.c3d");
  EXPECT_EQ(m.frames, 64);
  EXPECT_EQ(m.points, 1);
  EXPECT_EQ(m.positions.size(), 64u * 3);
}

TEST(Limits, C3dHeaderClaiming65535FramesWithNoDataFails) {
  const std::string bytes = c3d_file(65535, 0);
  EXPECT_EQ(error_of([&] { parse_c3d(bytes, "empty.c3d"); }),
            "empty.c3d: byte 16: data section starts at block 3 (byte 1024) but the file has only "
            "1024 bytes");
}

// Nine dimensions of 255 multiply to 4.6e21 elements: the count saturates instead of wrapping
// to a small number that would pass the bounds check.
TEST(Limits, C3dParameterWithNineMaximalDimensionsFails) {
  const std::string bytes =
      c3d_file(1, 512, c3d_param("LABELS", -1, std::string(9, '\xff'), ""));
  EXPECT_EQ(error_of([&] { parse_c3d(bytes, "dims.c3d"); }),
            "dims.c3d: byte 526: parameter record 'LABELS' runs past the end of the parameter "
            "section (byte 1024)");
}

// POINT:DATA_START stored as a float NaN (type 4) with the header's DATA_START 0: converting
// NaN to an integer was undefined behaviour; now it reads as block 0 and fails by name.
TEST(Limits, C3dNanDataStartParameterFailsCleanly) {
  std::string nan(4, '\0');
  put_f32(nan, 0, std::nanf(""));
  const std::string bytes = c3d_file(1, 512, c3d_param("DATA_START", 4, "", nan), 0);
  EXPECT_EQ(error_of([&] { parse_c3d(bytes, "nan.c3d"); }),
            "nan.c3d: byte 16: data section starts at block 0, expected a block after the header "
            "(2 or more)");
}

// ---------------------------------------------------------------- BVH

std::string bvh_motion(int frames, int values) {
  std::string s = "MOTION\nFrames: " + std::to_string(frames) + "\nFrame Time: 0.01\n";
  for (int i = 0; i < values; ++i) s += "0 ";
  return s + "\n";
}

// 10,000 nested joints: the parser is iterative, so no stack overflow either way; the limit
// names the line of the joint 256 levels down.
TEST(Limits, BvhTenThousandNestedJointsFailsAtTheDepthLimit) {
  std::string text = "HIERARCHY\nROOT r\n{\n";
  for (int i = 1; i <= 10000; ++i) text += "JOINT j" + std::to_string(i) + "\n{\n";
  EXPECT_EQ(error_of([&] { parse_bvh(text, "deep.bvh"); }),
            "deep.bvh:515: joints nest deeper than 256 levels (choreo's limit)");
}

TEST(Limits, BvhWithMoreThanAHundredThousandJointsFails) {
  std::string text = "HIERARCHY\nROOT r\n{\n";
  for (int i = 0; i < 100000; ++i) text += "JOINT j\n{\n}\n";
  EXPECT_EQ(error_of([&] { parse_bvh(text, "wide.bvh"); }),
            "wide.bvh:300001: more than 100000 joints and End Sites (choreo's limit)");
}

TEST(Limits, BvhFramesOverTheLimitFailsOnThatLine) {
  const std::string text = "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Xrotation\n}\n" +
                           bvh_motion(20'000'000, 1);
  EXPECT_EQ(error_of([&] { parse_bvh(text, "long.bvh"); }),
            "long.bvh:8: 'Frames: 20000000' exceeds choreo's limit of 10000000 frames");
}

// Frames within the frame limit whose positions would not fit the 2 GiB limit: 9,000,000
// frames × 100 joints × 12 bytes = 10.8 GB.
TEST(Limits, BvhFramesTimesJointsOverThePositionLimitFails) {
  std::string text = "HIERARCHY\nROOT r\n{\nCHANNELS 1 Xrotation\n";
  for (int i = 0; i < 99; ++i) text += "JOINT j\n{\n}\n";
  text += "}\n" + bvh_motion(9'000'000, 1);
  EXPECT_EQ(error_of([&] { parse_bvh(text, "many.bvh"); }),
            "many.bvh: 9,000,000 frames × 100 points need 10,800,000,000 bytes of positions, "
            "more than choreo's limit of 2,147,483,648 bytes");
}

// An angle of 1e300 degrees: the quadrant cast overflowed int64 (undefined behaviour) and the
// positions came out NaN; now the angle is reduced exactly and the positions are finite.
TEST(Limits, BvhHugeRotationGivesFinitePositions) {
  const std::string text =
      "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\nJOINT c\n{\nOFFSET 1 0 0\n"
      "}\n}\nMOTION\nFrames: 2\nFrame Time: 0.01\n1e300\n-1.7e308\n";
  Motion m = parse_bvh(text, "spin.bvh");
  ASSERT_EQ(m.frames, 2);
  for (float v : m.positions) EXPECT_TRUE(std::isfinite(v)) << v;
  // |child| stays the bone length whatever the angle.
  for (int f = 0; f < 2; ++f) EXPECT_NEAR(std::hypot(m.at(f, 1)[0], m.at(f, 1)[1]), 1.0, 1e-6);
}

// ---------------------------------------------------------------- JSON

TEST(Limits, JsonNestedAHundredThousandDeepFailsAtTheDepthLimit) {
  const std::string text = std::string(100000, '[') + std::string(100000, ']');
  EXPECT_EQ(error_of([&] { parse_json_motion(text, "deep.json"); }),
            "deep.json: byte 64: JSON nests deeper than 64 levels (choreo's limit)");
}

// [[200,000 nulls], [], [], ...]: 200,000 frames × 50,001 points would be 120 GB; the short
// track [1] fails first.
TEST(Limits, JsonWebLayoutWithOneLongTrackFailsBeforeAllocating) {
  std::string text = "[[null";
  for (int i = 1; i < 200000; ++i) text += ",null";
  text += "]";
  for (int i = 0; i < 50000; ++i) text += ",[]";
  text += "]";
  EXPECT_EQ(error_of([&] { parse_json_motion(text, "web.json"); }),
            "web.json: [1] has 0 frames, expected 200000 like [0]");
}

// 50,000 names and 100,000 empty frames: 100,000 × 50,000 × 12 bytes = 60 GB before the rows
// were checked; now frames[0] fails first.
TEST(Limits, JsonObjectWithManyNamesAndEmptyRowsFailsBeforeAllocating) {
  std::string text = "{\"format\":\"choreo-motion\",\"version\":1,\"names\":[";
  for (int i = 0; i < 50000; ++i) text += std::string(i ? "," : "") + "\"\"";
  text += "],\"frames\":[[]";
  for (int i = 1; i < 100000; ++i) text += ",[]";
  text += "]}";
  EXPECT_EQ(error_of([&] { parse_json_motion(text, "names.json"); }),
            "names.json: frames[0] has 0 numbers, expected 150000 (50000 points × 3)");
}

// ---------------------------------------------------------------- CSV

TEST(Limits, CsvHeaderWithTooManyColumnsFails) {
  const std::string text = "frame" + std::string(kMaxCsvColumns, ',') + "\n";
  EXPECT_EQ(error_of([&] { parse_csv(text, "wide.csv"); }),
            "wide.csv:1: the header has 500002 columns, more than choreo's limit of 500001");
}

TEST(Limits, CsvHeaderWithTooManyPointsFails) {
  std::string text = "frame";
  for (uint64_t i = 0; i <= kMaxPoints; ++i) {
    const std::string n = "m" + std::to_string(i);
    text += "," + n + "_x," + n + "_y," + n + "_z";
  }
  text += "\n";
  EXPECT_EQ(error_of([&] { parse_csv(text, "points.csv"); }),
            "points.csv: 100,001 points exceeds choreo's limit of 100,000 points");
}

// A data row of a million commas is counted, not split into a million cells.
TEST(Limits, CsvRowWithAMillionCommasFailsOnTheColumnCount) {
  const std::string text = "a_x,a_y,a_z\n1,2,3\n" + std::string(1'000'000, ',') + "\n";
  EXPECT_EQ(error_of([&] { parse_csv(text, "row.csv"); }),
            "row.csv:3: row has 1000001 columns, expected 3 like the header");
}

}  // namespace
}  // namespace choreo
