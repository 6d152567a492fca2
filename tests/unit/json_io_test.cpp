// JSON motion: the paper's web layout (real data), choreo's own object, bit-exact float round
// trips, and the exact text of each error (which names the JSON path).
#include "motion/json_io.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <limits>
#include <nlohmann/json.hpp>
#include <random>

#include "motion/error.h"
#include "test_support.h"

namespace choreo {
namespace {

std::string error_of(const std::string& text, const ReadOptions& options = {}) {
  try {
    parse_json_motion(text, "t.json", options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

const char* kTwoPoints =
    R"({"format":"choreo-motion","version":1,"fps":50,"up":"z","unit":"mm","names":["a","b"],)"
    R"("edges":[{"from":[0],"to":[1]}],"skeleton":null,"frames":[[1,2,3,4,5,6],[7,8,9,10,11,12]],)"
    R"("valid":null})";

TEST(JsonIo, ReadsThePapersWebLayout) {
  CHOREO_REQUIRE_SHARED_DATA();
  Motion m = read_json(test::shared_file("mariel/mariel_selected_15x2000.json"));
  EXPECT_EQ(m.points, 15);
  EXPECT_EQ(m.frames, 2000);
  EXPECT_EQ(m.fps, 35.0f);
  EXPECT_EQ(m.up, UpAxis::Z);
  EXPECT_EQ(m.unit, Unit::Unknown);
  EXPECT_FALSE(m.has_mask());
  // The file opens with [[[0.01, -0.17, 1.63], [0.01, -0.18, 1.62], ...
  EXPECT_EQ(m.at(0, 0)[0], 0.01f);
  EXPECT_EQ(m.at(0, 0)[1], -0.17f);
  EXPECT_EQ(m.at(0, 0)[2], 1.63f);
  EXPECT_EQ(m.at(1, 0)[1], -0.18f);
  // The README: values span about -0.95..1.98 with z up.
  float lo = 1e9f, hi = -1e9f;
  for (float v : m.positions) lo = std::min(lo, v), hi = std::max(hi, v);
  EXPECT_GT(lo, -1.5f);
  EXPECT_LT(hi, 2.5f);
  ReadOptions o;
  o.fps = 24;
  EXPECT_EQ(read_json(test::shared_file("mariel/mariel_selected_15x2000.json"), o).fps, 24.0f);
}

TEST(JsonIo, WebLayoutNullIsAGap) {
  Motion m = parse_json_motion("[[[1,2,3],null],[[4,5,6],[7,8,9]]]", "t.json");
  EXPECT_EQ(m.points, 2);
  EXPECT_EQ(m.frames, 2);
  EXPECT_FALSE(m.is_valid(1, 0));
  EXPECT_TRUE(m.is_valid(1, 1));
  EXPECT_EQ(m.at(1, 1)[2], 9.0f);
  EXPECT_EQ(m.at(0, 1)[0], 4.0f);
}

TEST(JsonIo, ReadsChoreoObject) {
  Motion m = parse_json_motion(kTwoPoints, "t.json");
  EXPECT_EQ(m.frames, 2);
  EXPECT_EQ(m.points, 2);
  EXPECT_EQ(m.fps, 50.0f);
  EXPECT_EQ(m.up, UpAxis::Z);
  EXPECT_EQ(m.unit, Unit::Millimetre);
  EXPECT_EQ(m.names, (std::vector<std::string>{"a", "b"}));
  ASSERT_EQ(m.edges.size(), 1u);
  EXPECT_EQ(m.edges[0].to, std::vector<int>{1});
  EXPECT_EQ(m.at(1, 1)[2], 12.0f);
  EXPECT_FALSE(m.skeleton.has_value());
  // The file's frame rate wins over the option; the option fills in a missing one.
  ReadOptions o;
  o.fps = 10;
  EXPECT_EQ(parse_json_motion(kTwoPoints, "t.json", o).fps, 50.0f);
  EXPECT_EQ(
      parse_json_motion(R"({"format":"choreo-motion","version":1,"frames":[[1,2,3]]})", "t.json", o)
          .fps,
      10.0f);
}

TEST(JsonIo, MinimalObjectDerivesPointsAndNames) {
  Motion m = parse_json_motion(
      R"({"format":"choreo-motion","version":1,"frames":[[1,2,3,4,5,null]]})", "t.json");
  EXPECT_EQ(m.points, 2);
  EXPECT_EQ(m.names, (std::vector<std::string>{"p0", "p1"}));
  EXPECT_EQ(m.fps, 30.0f);
  EXPECT_EQ(m.up, UpAxis::Y);
  EXPECT_FALSE(m.is_valid(0, 1));  // a null coordinate is a gap
  EXPECT_EQ(m.at(0, 1)[0], 0.0f);
}

Motion awkward_motion() {
  Motion m(4, 3, 119.88f);
  const float specials[] = {0.1f,
                            -0.0f,
                            1e-40f /* subnormal */,
                            std::numeric_limits<float>::max(),
                            std::numeric_limits<float>::min(),
                            16777217.0f,
                            1.0f / 3.0f,
                            -123.456f,
                            std::numeric_limits<float>::denorm_min()};
  std::mt19937 rng(7);
  for (size_t i = 0; i < m.positions.size(); ++i)
    m.positions[i] =
        i < std::size(specials) ? specials[i] : std::bit_cast<float>(uint32_t(rng()) & 0xbfffffffu);
  m.names = {"head", "left hand", "r\u00e9"};
  m.up = UpAxis::Z;
  m.unit = Unit::Centimetre;
  m.edges = {Edge{{0}, {1, 2}}, Edge{{2}, {0}}};
  Skeleton s;
  s.parents = {-1, 0, 1};
  s.offsets = {Vec3{0, 0, 0}, Vec3{0.1f, 1e-7f, -2.5f}, Vec3{3, 4, 5}};
  s.channels = {
      JointChannels{"ZXY",
                    true,
                    {"Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"}},
      JointChannels{"ZYX", false, {"Zrotation", "Yrotation", "Xrotation"}}, JointChannels{}};
  m.skeleton = s;
  m.set_valid(3, 2, false);
  return m;
}

TEST(JsonIo, RoundTripIsBitExact) {
  const Motion m = awkward_motion();
  const Motion back = parse_json_motion(encode_json(m), "t.json");
  ASSERT_EQ(back.positions.size(), m.positions.size());
  EXPECT_EQ(
      std::memcmp(back.positions.data(), m.positions.data(), m.positions.size() * sizeof(float)),
      0);
  EXPECT_EQ(std::bit_cast<uint32_t>(back.fps), std::bit_cast<uint32_t>(m.fps));
  EXPECT_EQ(back.names, m.names);
  EXPECT_EQ(back.valid, m.valid);
  EXPECT_EQ(back.up, m.up);
  EXPECT_EQ(back.unit, m.unit);
  ASSERT_EQ(back.edges.size(), 2u);
  EXPECT_EQ(back.edges[0].to, (std::vector<int>{1, 2}));
  ASSERT_TRUE(back.skeleton.has_value());
  EXPECT_EQ(back.skeleton->parents, m.skeleton->parents);
  EXPECT_EQ(back.skeleton->offsets, m.skeleton->offsets);
  ASSERT_EQ(back.skeleton->channels.size(), 3u);
  EXPECT_EQ(back.skeleton->channels[0].rotation_order, "ZXY");
  EXPECT_TRUE(back.skeleton->channels[0].has_translation);
  EXPECT_FALSE(back.skeleton->channels[1].has_translation);
  EXPECT_EQ(back.skeleton->channels[1].names, m.skeleton->channels[1].names);
  // And through motion_to_json / motion_from_json, as the studio uses them.
  const Motion again = motion_from_json(motion_to_json(m), "request");
  EXPECT_EQ(
      std::memcmp(again.positions.data(), m.positions.data(), m.positions.size() * sizeof(float)),
      0);
}

TEST(JsonIo, RandomFloatsRoundTripBitExact) {
  Motion m(1000, 100, 30.0f);
  std::mt19937 rng(1234);
  for (float& v : m.positions) {
    do v = std::bit_cast<float>(uint32_t(rng()));
    while (!std::isfinite(v));
  }
  const Motion back = parse_json_motion(encode_json(m), "t.json");
  size_t differ = 0;
  for (size_t i = 0; i < m.positions.size(); ++i)
    differ += std::bit_cast<uint32_t>(back.positions[i]) != std::bit_cast<uint32_t>(m.positions[i]);
  EXPECT_EQ(differ, 0u);
}

TEST(JsonIo, NumbersAreShort) {
  Motion m(1, 1, 30.0f);
  m.positions = {0.1f, 1.5f, -2.0f};
  const std::string text = encode_json(m);
  EXPECT_NE(text.find("[0.1,1.5,-2.0]"), std::string::npos) << text;
  const nlohmann::json j = nlohmann::json::parse(text);
  EXPECT_EQ(j["format"], "choreo-motion");
  EXPECT_EQ(j["version"], 1);
  EXPECT_TRUE(j["valid"].is_null());
  EXPECT_TRUE(j["skeleton"].is_null());
}

TEST(JsonIo, NonUtf8NameIsReplacedNotFatal) {
  Motion m(1, 1, 30.0f);
  m.names = {"Kn\xe9"};  // Latin-1, as some old BVH exporters wrote
  const Motion back = parse_json_motion(encode_json(m), "t.json");
  EXPECT_EQ(back.names[0], "Kn\xef\xbf\xbd");  // U+FFFD
}

TEST(JsonIo, WriteAndReadAFile) {
  const std::string path = test::scratch_dir("json_file") + "/take.json";
  const Motion m = awkward_motion();
  write_json(path, m);
  const Motion back = read_json(path);
  EXPECT_EQ(
      std::memcmp(back.positions.data(), m.positions.data(), m.positions.size() * sizeof(float)),
      0);
}

TEST(JsonIo, InvalidJsonNamesTheByte) {
  EXPECT_EQ(
      error_of("{\"format\": choreo}"),
      "t.json: byte 12: invalid JSON: parse error at line 1, column 12: syntax error while parsing "
      "value - invalid literal; last read: '\"format\": c'");
  EXPECT_EQ(
      error_of("[[[1,2,3]]"),
      "t.json: byte 11: invalid JSON: parse error at line 1, column 11: syntax error while parsing "
      "array - unexpected end of input; expected ']'");
}

TEST(JsonIo, WebLayoutErrors) {
  EXPECT_EQ(error_of("[[[1,2,3],[4,5,6]],[[1,2,3]]]"),
            "t.json: [1] has 1 frames, expected 2 like [0]");
  EXPECT_EQ(error_of("[[[1,2,3],[4,5]]]"), "t.json: [0][1] has 2 numbers, expected 3 (x, y, z)");
  EXPECT_EQ(error_of("[[[1,2,\"3\"]]]"), "t.json: [0][0][2] is a string, expected a number");
  EXPECT_EQ(error_of("[[[1,2,3]], 7]"), "t.json: [1] is a number, expected an array");
  EXPECT_EQ(error_of("[[{\"x\":1}]]"), "t.json: [0][0] is an object, expected an array");
}

TEST(JsonIo, ObjectErrors) {
  EXPECT_EQ(error_of("{\"fps\":30}"),
            "t.json: the object has no \"format\": \"choreo-motion\" (nor is it a bare "
            "[point][frame][xyz] array)");
  EXPECT_EQ(error_of("\"hello\""), "t.json: expected a JSON object or array, got string");
  EXPECT_EQ(error_of(R"({"format":"other","version":1,"frames":[]})"),
            "t.json: format is 'other', expected 'choreo-motion'");
  EXPECT_EQ(error_of(R"({"format":"choreo-motion","version":2,"frames":[]})"),
            "t.json: version is 2, expected 1 (written by a newer choreo?)");
  EXPECT_EQ(error_of(R"({"format":"choreo-motion","version":1})"),
            "t.json: the object has no \"frames\"");
  EXPECT_EQ(error_of(R"({"format":"choreo-motion","version":1,"fps":"fast","frames":[]})"),
            "t.json: fps is a string, expected a number");
  EXPECT_EQ(error_of(R"({"format":"choreo-motion","version":1,"fps":0,"frames":[]})"),
            "t.json: fps must be positive and below 3.4e38, got 0");
  EXPECT_EQ(error_of(R"({"format":"choreo-motion","version":1,"up":"x","frames":[]})"),
            "t.json: up is invalid: up axis must be 'y' or 'z', got 'x'");
  EXPECT_EQ(error_of(R"({"format":"choreo-motion","version":1,"names":["a",3],"frames":[]})"),
            "t.json: names[1] is a number, expected a string");
  EXPECT_EQ(error_of(R"({"format":"choreo-motion","version":1,"frames":[[1,2,3,4]]})"),
            "t.json: frames[0] has 4 numbers, not a multiple of 3 (x, y, z)");
}

TEST(JsonIo, FrameErrorsNameThePath) {
  // 53 points, frame 12 short by one point.
  nlohmann::json j = {{"format", "choreo-motion"}, {"version", 1}};
  std::vector<std::string> names;
  for (int i = 0; i < 53; ++i) names.push_back("m" + std::to_string(i));
  j["names"] = names;
  j["frames"] = nlohmann::json::array();
  for (int f = 0; f < 13; ++f) j["frames"].push_back(std::vector<float>(f == 12 ? 150 : 159, 1.0f));
  EXPECT_EQ(error_of(j.dump()), "t.json: frames[12] has 150 numbers, expected 159 (53 points × 3)");
  j["frames"][12] = std::vector<float>(159, 1.0f);
  j["frames"][3][7] = "x";
  EXPECT_EQ(error_of(j.dump()), "t.json: frames[3][7] is a string, expected a number");
}

TEST(JsonIo, MaskEdgeAndSkeletonErrors) {
  const std::string head =
      R"({"format":"choreo-motion","version":1,"names":["a","b"],"frames":[[1,2,3,4,5,6]],)";
  EXPECT_EQ(error_of(head + R"("valid":[[1,1],[1,0]]})"),
            "t.json: valid has 2 rows, expected 1 (one per frame)");
  EXPECT_EQ(error_of(head + R"("valid":[[1]]})"),
            "t.json: valid[0] has 1 entries, expected 2 (one per point)");
  EXPECT_EQ(error_of(head + R"("valid":[[1,2]]})"),
            "t.json: valid[0][1] is a number, expected 0 or 1");
  EXPECT_EQ(error_of(head + R"("edges":[{"from":[0],"to":[2]}]})"),
            "t.json: edges[0] refers to point 2, expected 0..1");
  EXPECT_EQ(error_of(head + R"("edges":[[0,1]]})"),
            "t.json: edges[0] must be an object {\"from\": [..], \"to\": [..]}");
  EXPECT_EQ(error_of(head + R"("skeleton":{"parents":[-1],"offsets":[]}})"),
            "t.json: skeleton.parents has 1 entries, expected 2 (one per point)");
  EXPECT_EQ(error_of(head + R"("skeleton":{"parents":[-1,0],"offsets":[[0,0,0],[1,2]]}})"),
            "t.json: skeleton.offsets[1] has 2 numbers, expected 3 (x, y, z)");
  EXPECT_EQ(error_of(head + R"("skeleton":{"parents":[-1,1],"offsets":[[0,0,0],[1,2,3]]}})"),
            "t.json: skeleton parent of point 1 must come before it");
  Motion m = parse_json_motion(head + R"("valid":[[true,false]]})", "t.json");
  EXPECT_FALSE(m.is_valid(0, 1));
  EXPECT_TRUE(m.is_valid(0, 0));
}

}  // namespace
}  // namespace choreo
