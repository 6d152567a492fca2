// Inputs that broke an importer under the fuzz harness (fuzz/fuzz_*.cpp, ASan + UBSan) or in
// review of it, each embedded as the few bytes that did it. Every case runs the importer the way
// the fuzz target does and asserts the outcome: a motion that validates, or the exact
// choreo::Error. Any other exception fails the test. docs/reliability.md lists where each came
// from. New findings: save the crash file's bytes here once the importer is fixed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <string>

#include "motion/bvh.h"
#include "motion/c3d.h"
#include "motion/csv.h"
#include "motion/error.h"
#include "motion/json_io.h"
#include "motion/npy.h"
#include "motion/presets.h"

namespace choreo {
namespace {

// "ok F×P" for an accepted input (after the checks read_motion applies), else the error text.
template <typename F>
std::string outcome(F&& parse, const std::string& name) {
  try {
    Motion m = parse();
    apply_matching_preset(m);
    m.validate(name);
    for (float v : m.positions)
      if (!std::isfinite(v)) return "non-finite position";
    return "ok " + std::to_string(m.frames) + "x" + std::to_string(m.points);
  } catch (const Error& e) {
    return e.what();
  } catch (const std::exception& e) {
    return std::string("NOT a choreo::Error: ") + e.what();
  }
}

void put_u16(std::string& s, size_t at, uint16_t v) {
  s[at] = char(v & 0xff);
  s[at + 1] = char(v >> 8);
}
void put_f32(std::string& s, size_t at, float v) { std::memcpy(&s[at], &v, 4); }

// A group-1 parameter record: name, next-record offset, type, no dims, data, no description.
std::string c3d_scalar(const std::string& name, int type, const std::string& data) {
  std::string body = {char(type), 0};
  body += data + '\0';
  std::string r = {char(name.size()), 1};
  r += name;
  r += char(2 + body.size());
  r += '\0';
  return r + body;
}

// A one-point Intel float C3D whose only parameter besides the POINT group is `param`.
std::string c3d_with_param(const std::string& param, uint16_t header_data_start) {
  std::string s(512, '\0');
  s[0] = 2;
  s[1] = 0x50;
  put_u16(s, 2, 1);
  put_u16(s, 6, 1);
  put_u16(s, 8, 1);
  put_f32(s, 12, -1.0f);
  put_u16(s, 16, header_data_start);
  put_f32(s, 20, 100.0f);
  std::string section = {1, 0x50, 1, 84};
  section += std::string("\x05\xff" "POINT\x03\x00\x00", 10);
  section += param;
  section.resize(512, '\0');
  return s + section + std::string(512, '\0');
}

// ---------------------------------------------------------------- BVH

// Review of the fuzz target's UBSan surface: a rotation of 1e300 degrees made
// sincos_degrees cast nearbyint(1e300 / 90) to int64 (float-cast-overflow, undefined) and the
// unreduced remainder turned the child's position into NaN.
TEST(FuzzRegressions, BvhRotationOf1e300Degrees) {
  const std::string text =
      "HIERARCHY\nROOT r\n{\nOFFSET 0 0 0\nCHANNELS 1 Zrotation\nJOINT c\n{\nOFFSET 1 0 0\n}\n}\n"
      "MOTION\nFrames: 1\nFrame Time: 0.01\n1e300\n";
  EXPECT_EQ(outcome([&] { return parse_bvh(text, "f.bvh"); }, "f.bvh"), "ok 1x2");
}

// ---------------------------------------------------------------- C3D

// POINT:DATA_START as a float parameter holding 1e30 (or NaN) with the header's DATA_START 0:
// uint16_t(int(1e30)) was undefined behaviour.
TEST(FuzzRegressions, C3dFloatDataStartParameterOutOfRange) {
  std::string value(4, '\0');
  put_f32(value, 0, 1e30f);
  const std::string bytes = c3d_with_param(c3d_scalar("DATA_START", 4, value), 0);
  EXPECT_EQ(outcome([&] { return parse_c3d(bytes, "f.c3d"); }, "f.c3d"),
            "f.c3d: byte 16: data section starts at block 0, expected a block after the header "
            "(2 or more)");
}

// POINT:FRAMES as a float 1e30: the comparison with the header's count cast it to int first.
TEST(FuzzRegressions, C3dFloatFramesParameterOutOfRange) {
  std::string value(4, '\0');
  put_f32(value, 0, -1e30f);
  const std::string bytes = c3d_with_param(c3d_scalar("FRAMES", 4, value), 3);
  testing::internal::CaptureStderr();
  EXPECT_EQ(outcome([&] { return parse_c3d(bytes, "f.c3d"); }, "f.c3d"), "ok 1x1");
  EXPECT_NE(testing::internal::GetCapturedStderr().find(
                "f.c3d: warning: POINT:FRAMES is 0 but the header (bytes 6-9) says 1 frames; "
                "using the header\n"),
            std::string::npos);
}

// ---------------------------------------------------------------- JSON

// Review: the bare web layout sized the Motion by track [0] × the number of tracks before it
// checked the other tracks, so [[2e5 nulls], [], [] ...] asked for gigabytes. The few-byte
// form of the same input: track [1] is short.
TEST(FuzzRegressions, JsonWebLayoutShortSecondTrack) {
  EXPECT_EQ(outcome([] { return parse_json_motion("[[null,null],[]]", "f.json"); }, "f.json"),
            "f.json: [1] has 0 frames, expected 2 like [0]");
  EXPECT_EQ(outcome([] { return parse_json_motion("[[null,null],7]", "f.json"); }, "f.json"),
            "f.json: [1] is a number, expected an array");
}

// fuzz_json, round 2 (90 s, found after ~11,000 runs): a number beyond double's range makes
// nlohmann throw out_of_range.406 rather than parse_error, which escaped parse_json_motion.
TEST(FuzzRegressions, JsonNumberOverflow) {
  EXPECT_EQ(outcome([] { return parse_json_motion("[1e30077]", "f.json"); }, "f.json"),
            "f.json: invalid JSON: number overflow parsing '1e30077'");
  EXPECT_EQ(outcome([] { return parse_json_motion("{\"fps\":-1e400}", "f.json"); }, "f.json"),
            "f.json: invalid JSON: number overflow parsing '-1e400'");
}

// fuzz_json, 2026-12-17 (15 s of CI's fuzz stage): an fps within double's range but beyond
// float's (6.7e79) read as inf, and the writer's null for it did not read back.
TEST(FuzzRegressions, JsonFpsBeyondFloat) {
  const std::string take =
      R"({"format": "choreo-motion", "version": 1, "fps": 6.7e79, "frames": [[0, 0, 0]]})";
  EXPECT_EQ(outcome([&] { return parse_json_motion(take, "f.json"); }, "f.json"),
            "f.json: fps must be positive and below 3.4e38, got 6.7e+79");
}

// fuzz_json, 2026-12-25 (15 s of the fuzz stage): frames of no points indexed an empty
// positions vector (UBSan: operator[] past the end).
TEST(FuzzRegressions, JsonFramesOfNoPoints) {
  const std::string take = R"({"format":"choreo-motion","version":1,"frames":[[]]})";
  EXPECT_EQ(outcome([&] { return parse_json_motion(take, "f.json"); }, "f.json"), "ok 1x0");
}

// fuzz_json, 2026-12-22 (15 s of CI's fuzz stage): a skeleton offset within double's range but
// beyond float's read as inf, and the writer's null for it did not read back. Positions too.
TEST(FuzzRegressions, JsonOffsetAndPositionBeyondFloat) {
  const std::string take =
      R"({"format": "choreo-motion", "version": 1, "names": ["a", "b"],
          "frames": [[0, 0, 0, 1, 1, 1]],
          "skeleton": {"parents": [-1, 0], "offsets": [[0, 0, 0], [1, 0, 7e77]],
                       "channels": [{"order": "ZXY", "translation": true, "names": []},
                                    {"order": "ZXY", "translation": false, "names": []}]}})";
  EXPECT_EQ(outcome([&] { return parse_json_motion(take, "f.json"); }, "f.json"),
            "f.json: skeleton.offsets[1][2] is 7e+77, beyond a 32-bit float's range");
  const std::string position = R"({"format": "choreo-motion", "version": 1, "frames": [[0, 1e39, 0]]})";
  EXPECT_EQ(outcome([&] { return parse_json_motion(position, "f.json"); }, "f.json"),
            "f.json: frames[0][1] is 1e+39, beyond a 32-bit float's range");
  const std::string web =
      outcome([] { return parse_json_motion("[[[0, 0, -1e40]]]", "f.json"); }, "f.json");
  EXPECT_NE(web.find("is -1e+40, beyond a 32-bit float's range"), std::string::npos) << web;
}

}  // namespace
}  // namespace choreo
