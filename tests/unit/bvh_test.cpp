// BVH reader: forward kinematics checked against positions worked out by hand, the exact error
// text for each malformed case, and the real CMU and Bandai-Namco takes.
#include "motion/bvh.h"

#include <gtest/gtest.h>

#include <charconv>
#include <cmath>
#include <filesystem>
#include <string>
#include <vector>

#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {

// Three joints with three different rotation orders, translation channels on the root only,
// and an End Site. Line numbers are given because the error tests below depend on them.
const std::string kTiny =
    "HIERARCHY\n"                                                                   // 1
    "ROOT root\n"                                                                   // 2
    "{\n"                                                                           // 3
    "  OFFSET 0 0 0\n"                                                              // 4
    "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n"    // 5
    "  JOINT a\n"                                                                   // 6
    "  {\n"                                                                         // 7
    "    OFFSET 1 0 0\n"                                                            // 8
    "    CHANNELS 3 Zrotation Yrotation Xrotation\n"                                // 9
    "    JOINT b\n"                                                                 // 10
    "    {\n"                                                                       // 11
    "      OFFSET 0 2 0\n"                                                          // 12
    "      CHANNELS 3 Xrotation Zrotation Yrotation\n"                              // 13
    "      End Site\n"                                                              // 14
    "      {\n"                                                                     // 15
    "        OFFSET 0 0 3\n"                                                        // 16
    "      }\n"                                                                     // 17
    "    }\n"                                                                       // 18
    "  }\n"                                                                         // 19
    "}\n"                                                                           // 20
    "MOTION\n"                                                                      // 21
    "Frames: 5\n"                                                                   // 22
    "Frame Time: 0.04\n"                                                            // 23
    // root: x y z Zrot Xrot Yrot | a: Zrot Yrot Xrot | b: Xrot Zrot Yrot
    "0 0 0 0 0 0 0 0 0 0 0 0\n"                                                     // 24
    "10 20 30 90 0 0 0 0 0 0 0 0\n"                                                 // 25
    "0 0 0 0 0 0 90 90 0 90 0 0\n"                                                  // 26
    "0 0 0 0 0 90 0 0 0 0 0 0\n"                                                    // 27
    "0 0 0 0 90 0 0 0 0 0 0 0\n";                                                   // 28

std::string fmt_offset(double x, double y, double z) {
  return std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z);
}

std::string replace_once(std::string text, const std::string& from, const std::string& to) {
  const size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << "fixture lacks '" << from << "'";
  if (at != std::string::npos) text.replace(at, from.size(), to);
  return text;
}

// The error text of parsing `text` as "t.bvh", or "no error".
std::string parse_error(const std::string& text) {
  try {
    parse_bvh(text, "t.bvh");
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadInput);
    return e.what();
  }
  return "no error";
}

void expect_point(const Motion& m, int frame, int point, float x, float y, float z) {
  const float* p = m.at(frame, point);
  EXPECT_NEAR(p[0], x, 1e-5) << "frame " << frame << " point " << m.names[point];
  EXPECT_NEAR(p[1], y, 1e-5) << "frame " << frame << " point " << m.names[point];
  EXPECT_NEAR(p[2], z, 1e-5) << "frame " << frame << " point " << m.names[point];
}

TEST(Bvh, ForwardKinematicsMatchesHandComputedPositions) {
  ReadOptions options;
  options.bvh_end_sites = true;
  const Motion m = parse_bvh(kTiny, "t.bvh", options);
  ASSERT_EQ(m.frames, 5);
  ASSERT_EQ(m.points, 4);
  EXPECT_EQ(m.names, (std::vector<std::string>{"root", "a", "b", "b_end"}));

  // Frame 0, rest pose: offsets add up.
  expect_point(m, 0, 0, 0, 0, 0);
  expect_point(m, 0, 1, 1, 0, 0);
  expect_point(m, 0, 2, 1, 2, 0);
  expect_point(m, 0, 3, 1, 2, 3);
  // Frame 1: root at (10,20,30) turned 90° about Z, which takes x to y and y to -x.
  expect_point(m, 1, 0, 10, 20, 30);
  expect_point(m, 1, 1, 10, 21, 30);
  expect_point(m, 1, 2, 8, 21, 30);
  expect_point(m, 1, 3, 8, 21, 33);
  // Frame 2: a = Rz(90)·Ry(90) (listed Z then Y), b = Rx(90).
  //   b   = a + Rz·Ry·(0,2,0) = (1,0,0) + Rz·(0,2,0) = (1,0,0) + (-2,0,0)
  //   end = b + Rz·Ry·Rx·(0,0,3) = b + Rz·Ry·(0,-3,0) = b + Rz·(0,-3,0) = b + (3,0,0)
  // (Ry·Rz would put b at (1,0,2) instead: the order as written matters.)
  expect_point(m, 2, 1, 1, 0, 0);
  expect_point(m, 2, 2, -1, 0, 0);
  expect_point(m, 2, 3, 2, 0, 0);
  // Frame 3: root 90° about Y, which takes z to x and x to -z.
  expect_point(m, 3, 1, 0, 0, -1);
  expect_point(m, 3, 2, 0, 2, -1);
  expect_point(m, 3, 3, 3, 2, -1);
  // Frame 4: root 90° about X, which takes y to z and z to -y.
  expect_point(m, 4, 1, 1, 0, 0);
  expect_point(m, 4, 2, 1, 0, 2);
  expect_point(m, 4, 3, 1, -3, 2);
}

TEST(Bvh, FillsSkeletonChannelsAndMetadata) {
  const Motion m = parse_bvh(kTiny, "t.bvh");
  ASSERT_EQ(m.points, 3);  // End Sites only on request
  EXPECT_EQ(m.names, (std::vector<std::string>{"root", "a", "b"}));
  EXPECT_FLOAT_EQ(m.fps, 25.0f);
  EXPECT_EQ(m.up, UpAxis::Y);
  EXPECT_EQ(m.unit, Unit::Metre);  // rest height 2
  ASSERT_TRUE(m.skeleton.has_value());
  const Skeleton& s = *m.skeleton;
  EXPECT_EQ(s.parents, (std::vector<int>{-1, 0, 1}));
  EXPECT_EQ(s.offsets[1], (Vec3{1, 0, 0}));
  EXPECT_EQ(s.offsets[2], (Vec3{0, 2, 0}));
  ASSERT_EQ(s.channels.size(), 3u);
  EXPECT_EQ(s.channels[0].rotation_order, "ZXY");
  EXPECT_TRUE(s.channels[0].has_translation);
  EXPECT_EQ(s.channels[0].names.size(), 6u);
  EXPECT_EQ(s.channels[1].rotation_order, "ZYX");
  EXPECT_FALSE(s.channels[1].has_translation);
  EXPECT_EQ(s.channels[2].rotation_order, "XZY");
  EXPECT_EQ(s.channels[2].names, (std::vector<std::string>{"Xrotation", "Zrotation", "Yrotation"}));
  EXPECT_NO_THROW(m.validate());

  ReadOptions options;
  options.bvh_end_sites = true;
  const Motion e = parse_bvh(kTiny, "t.bvh", options);
  EXPECT_EQ(e.skeleton->parents, (std::vector<int>{-1, 0, 1, 2}));
  EXPECT_TRUE(e.skeleton->channels[3].names.empty());
  EXPECT_EQ(e.skeleton->offsets[3], (Vec3{0, 0, 3}));
}

TEST(Bvh, AnglesWrapAndMultiTurnAnglesGiveTheSamePose) {
  // 450 = -270 = 3690 = 90 degrees (mod 360).
  const std::string base = replace_once(kTiny, "Frames: 5", "Frames: 7");
  const std::string text = base +
                           "0 0 0 450 0 0 -270 0 0 3690 0 0\n"
                           "0 0 0 90 0 0 90 0 0 90 0 0\n";
  const Motion m = parse_bvh(text, "t.bvh");
  for (int p = 0; p < m.points; ++p)
    for (int c = 0; c < 3; ++c) EXPECT_NEAR(m.at(5, p)[c], m.at(6, p)[c], 1e-5);
  // Root and a both 90° about Z: a = Rz(90)·(1,0,0) = (0,1,0), b = a + Rz(180)·(0,2,0).
  expect_point(m, 6, 1, 0, 1, 0);
  expect_point(m, 6, 2, 0, -1, 0);
}

TEST(Bvh, TranslationChannelsReplaceTheOffsetPerAxis) {
  // a: all three position channels (the offset is ignored); b: Yposition only (x, z from OFFSET).
  std::string text = replace_once(kTiny, "    CHANNELS 3 Zrotation Yrotation Xrotation\n",
                                  "    CHANNELS 6 Xposition Yposition Zposition Zrotation "
                                  "Yrotation Xrotation\n");
  text = replace_once(text, "      OFFSET 0 2 0\n", "      OFFSET 7 2 9\n");
  text = replace_once(text, "      CHANNELS 3 Xrotation Zrotation Yrotation\n",
                      "      CHANNELS 4 Xrotation Zrotation Yposition Yrotation\n");
  text = text.substr(0, text.find("Frames:")) +
         "Frames: 1\nFrame Time: 0.0333333\n"
         "0 0 0 0 0 0  0 5 0 0 0 0  0 0 4 0\n";
  const Motion m = parse_bvh(text, "t.bvh");
  EXPECT_FLOAT_EQ(m.fps, 30.0f);
  expect_point(m, 0, 1, 0, 5, 0);
  expect_point(m, 0, 2, 7, 9, 9);
  EXPECT_TRUE(m.skeleton->channels[2].has_translation);
  EXPECT_EQ(m.skeleton->channels[2].rotation_order, "XZY");
}

TEST(Bvh, CrlfLineEndingsAndBlankLinesParseTheSame) {
  std::string crlf;
  for (char c : kTiny) {
    if (c == '\n') crlf += '\r';
    crlf += c;
  }
  crlf += "\r\n\r\n";
  const Motion a = parse_bvh(kTiny, "t.bvh");
  const Motion b = parse_bvh(crlf, "t.bvh");
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(parse_error(replace_once(crlf, "Frames: 5", "Frames: 6")),
            "t.bvh:31: file ends after 5 of the 6 frames declared by 'Frames:' on line 22");
}

TEST(Bvh, FrameRateFromFrameTime) {
  auto fps_of = [](const std::string& frame_time) {
    return parse_bvh(replace_once(kTiny, "Frame Time: 0.04", "Frame Time: " + frame_time), "t.bvh").fps;
  };
  EXPECT_FLOAT_EQ(fps_of("0.0333333"), 30.0f);
  EXPECT_FLOAT_EQ(fps_of("0.008333"), 120.0f);
  EXPECT_FLOAT_EQ(fps_of("0.0166667"), 60.0f);
  EXPECT_NEAR(fps_of("0.0333667"), 29.97f, 1e-3);  // NTSC stays NTSC
}

TEST(Bvh, UnitGuessFromRestHeight) {
  auto unit_of = [](const std::string& b_offset) {
    return parse_bvh(replace_once(kTiny, "OFFSET 0 2 0", "OFFSET " + b_offset), "t.bvh").unit;
  };
  EXPECT_EQ(unit_of("0 170 0"), Unit::Centimetre);
  EXPECT_EQ(unit_of("0 1.7 0"), Unit::Metre);
  EXPECT_EQ(unit_of("0 1700 0"), Unit::Millimetre);
  EXPECT_EQ(unit_of("0 10 0"), Unit::Unknown);
  EXPECT_EQ(unit_of("0 0.1 0"), Unit::Unknown);
}

// A seven-joint figure 160 units tall, head above the feet along `up` ('X', 'Y' or 'Z') in the rest
// pose; every frame turns the root by `root_x` degrees about X and `root_z` about Z.
std::string figure(char up, double root_x = 0, double root_z = 0,
                   const std::string& head = "Head") {
  auto offset = [&](double side, double height) {
    return up == 'X'   ? fmt_offset(height, side, 0)
           : up == 'Y' ? fmt_offset(side, height, 0)
                       : fmt_offset(side, 0, height);
  };
  std::string s =
      "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0 0\n"
      "  CHANNELS 6 Xposition Yposition Zposition Zrotation Xrotation Yrotation\n";
  auto joint = [&](const std::string& name, const std::string& off, const std::string& inner) {
    return "  JOINT " + name + "\n  {\n    OFFSET " + off +
           "\n    CHANNELS 3 Zrotation Xrotation Yrotation\n" + inner + "  }\n";
  };
  const std::string end = "    End Site\n    {\n      OFFSET 0 0 0\n    }\n";
  s += joint("Spine", offset(0, 20), joint(head, offset(0, 50), end));
  s += joint("LeftLeg", offset(10, -45), joint("LeftFoot", offset(0, -45), end));
  s += joint("RightLeg", offset(-10, -45), joint("RightFoot", offset(0, -45), end));
  s += "}\nMOTION\nFrames: 3\nFrame Time: 0.04\n";
  for (int f = 0; f < 3; ++f) {
    s += "0 0 0 " + std::to_string(root_z) + " " + std::to_string(root_x) + " 0";
    for (int j = 0; j < 6; ++j) s += " 0 0 0";
    s += "\n";
  }
  return s;
}

TEST(BvhUp, HeadAboveTheFeetGivesTheUpAxis) {
  const Motion y = parse_bvh(figure('Y'), "y.bvh");
  EXPECT_EQ(y.up, UpAxis::Y);
  EXPECT_TRUE(y.up_known);
  const Motion z = parse_bvh(figure('Z'), "z.bvh");
  EXPECT_EQ(z.up, UpAxis::Z);
  EXPECT_TRUE(z.up_known);
  // The unit comes from the height along that axis (160): centimetres, for both.
  EXPECT_EQ(y.unit, Unit::Centimetre);
  EXPECT_EQ(z.unit, Unit::Centimetre);
}

// The positions are the animated ones: a Y-up rest pose turned 90 degrees about X in every frame
// stands along Z, and the other way round.
TEST(BvhUp, TheAnimationDecidesOverTheRestPose) {
  EXPECT_EQ(parse_bvh(figure('Y', /*root_x=*/90), "t.bvh").up, UpAxis::Z);
  EXPECT_EQ(parse_bvh(figure('Z', /*root_x=*/-90), "t.bvh").up, UpAxis::Y);
  // Lying along X all take long (head towards -X) says nothing: the rest pose decides.
  const Motion lying = parse_bvh(figure('Y', 0, /*root_z=*/90), "t.bvh");
  EXPECT_EQ(lying.up, UpAxis::Y);
  EXPECT_TRUE(lying.up_known);
  // Standing along X in the rest pose and in every frame: neither Y nor Z, so unknown.
  EXPECT_FALSE(parse_bvh(figure('X'), "t.bvh").up_known);
}

TEST(BvhUp, WithoutAHeadOrFeetTheUpAxisIsUnknown) {
  const Motion m = parse_bvh(kTiny, "t.bvh");  // joints root, a, b
  EXPECT_FALSE(m.up_known);
  EXPECT_EQ(m.up, UpAxis::Y);  // the BVH convention, for code that needs an axis
  const Motion no_head = parse_bvh(figure('Z', 0, 0, "Neck"), "t.bvh");
  EXPECT_FALSE(no_head.up_known);
}

TEST(BvhUp, RealTakesAreYUp) {
  CHOREO_REQUIRE_SHARED_DATA();
  for (const char* file :
       {"cmu/60_10_scaled.bvh", "bandai-namco-1/dataset-1_dance-short_normal_001.bvh"}) {
    const Motion m = read_bvh(test::shared_file(file));
    EXPECT_EQ(m.up, UpAxis::Y) << file;
    EXPECT_TRUE(m.up_known) << file;
  }
}

TEST(Bvh, NonPrintableBytesAreEscapedInMessages) {
  EXPECT_EQ(parse_error(replace_once(kTiny, "Zrotation Yrotation Xrotation",
                                     std::string("Zrot\0ation Yrotation Xrotation", 30))),
            "t.bvh:9: unknown channel 'Zrot\\x00ation', expected Xposition, Yposition, "
            "Zposition, Xrotation, Yrotation or Zrotation");
  std::string bad = replace_once(kTiny, "JOINT a", std::string("JOINT a\x01\0", 9));
  bad = replace_once(bad, "OFFSET 1 0 0", "OFSET 1 0 0");
  EXPECT_EQ(parse_error(bad),
            "t.bvh:8: unexpected 'OFSET' in joint 'a\\x01\\x00', expected OFFSET, CHANNELS, "
            "JOINT, End Site or '}'");
}

TEST(Bvh, ErrorsNameFileLineAndWhatWasExpected) {
  EXPECT_EQ(parse_error(""), "t.bvh:1: expected 'HIERARCHY', got end of file");
  EXPECT_EQ(parse_error(replace_once(kTiny, "HIERARCHY\n", "")),
            "t.bvh:1: expected 'HIERARCHY', got 'ROOT'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "MOTION\n", "")),
            "t.bvh:21: expected 'MOTION' after the hierarchy, got 'Frames:'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "Zrotation Yrotation Xrotation", "Zrotation Wrotation Xrotation")),
            "t.bvh:9: unknown channel 'Wrotation', expected Xposition, Yposition, Zposition, "
            "Xrotation, Yrotation or Zrotation");
  EXPECT_EQ(parse_error(replace_once(kTiny, "CHANNELS 3 Zrotation", "CHANNELS 4 Zrotation")),
            "t.bvh:9: CHANNELS declares 4 channels but lists 3");
  EXPECT_EQ(parse_error(replace_once(kTiny, "CHANNELS 3 Zrotation", "CHANNELS 2 Zrotation")),
            "t.bvh:9: CHANNELS declares 2 channels but lists 3");
  EXPECT_EQ(parse_error(replace_once(kTiny, "CHANNELS 3 Zrotation", "CHANNELS three Zrotation")),
            "t.bvh:9: expected a channel count after CHANNELS, got 'three'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "Zrotation Yrotation Xrotation", "Zrotation Yrotation Zrotation")),
            "t.bvh:9: channel 'Zrotation' is listed twice");
  EXPECT_EQ(parse_error(replace_once(kTiny, "Frames: 5\n", "")),
            "t.bvh:22: expected 'Frames:', got 'Frame'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "Frames: 5", "Frames: -5")),
            "t.bvh:22: expected a frame count after 'Frames:', got '-5'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "Frames: 5", "Frames: 2.5")),
            "t.bvh:22: expected a frame count after 'Frames:', got '2.5'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "Frame Time: 0.04\n", "")),
            "t.bvh:23: expected 'Frame Time:', got '0'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "Frame Time: 0.04", "Frame Time: 0")),
            "t.bvh:23: expected a positive frame time in seconds after 'Frame Time:', got '0'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "Frame Time: 0.04", "Frame Time: fast")),
            "t.bvh:23: expected a positive frame time in seconds after 'Frame Time:', got 'fast'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "Frame Time: 0.04", "Frame Time: 0.04 0")),
            "t.bvh:23: unexpected '0' after the frame time");
}

TEST(Bvh, FrameLineErrors) {
  const std::string frame3 = "0 0 0 0 0 0 90 90 0 90 0 0\n";
  EXPECT_EQ(parse_error(replace_once(kTiny, frame3, "0 0 0 0 0 0 90 90 0 90 0\n")),
            "t.bvh:26: frame 3 has 11 values, expected 12");
  EXPECT_EQ(parse_error(replace_once(kTiny, frame3, "0 0 0 0 0 0 90 90 0 90 0 0 0\n")),
            "t.bvh:26: frame 3 has 13 values, expected 12");
  EXPECT_EQ(parse_error(replace_once(kTiny, frame3, "0 0 0 x 0 0 90 90 0 90 0 0\n")),
            "t.bvh:26: frame 3, value 4: expected a number, got 'x'");
  EXPECT_EQ(parse_error(replace_once(kTiny, frame3, "0 0 0 0 1.5.2 0 90 90 0 90 0 0\n")),
            "t.bvh:26: frame 3, value 5: expected a number, got '1.5.2'");
  EXPECT_EQ(parse_error(replace_once(kTiny, frame3, "0 0 0 0 0 nan 90 90 0 90 0 0\n")),
            "t.bvh:26: frame 3, value 6: expected a number, got 'nan'");
  EXPECT_EQ(parse_error(replace_once(kTiny, frame3, "0 0 0 0 0 1e999 90 90 0 90 0 0\n")),
            "t.bvh:26: frame 3, value 6: expected a number, got '1e999'");
  // Truncated: fewer frame lines than declared, or a last line cut short.
  EXPECT_EQ(parse_error(replace_once(kTiny, "Frames: 5", "Frames: 7")),
            "t.bvh:29: file ends after 5 of the 7 frames declared by 'Frames:' on line 22");
  EXPECT_EQ(parse_error(kTiny.substr(0, kTiny.size() - 8)),
            "t.bvh:28: frame 5 has 8 values, expected 12");
  EXPECT_EQ(parse_error(replace_once(kTiny, "Frames: 5", "Frames: 4")),
            "t.bvh:28: more frame lines than the 4 declared by 'Frames:' on line 22");
  // A header that declares far more frames than the file could hold is still a truncation.
  EXPECT_EQ(parse_error(replace_once(kTiny, "Frames: 5", "Frames: 9000000")),
            "t.bvh:29: file ends after 5 of the 9000000 frames declared by 'Frames:' on line 22");
}

TEST(Bvh, HierarchyStructureErrors) {
  // A missing '}' is found where the next section starts (or at the end of the file).
  EXPECT_EQ(parse_error(replace_once(kTiny, "    }\n  }\n", "    }\n")),
            "t.bvh:20: expected '}' to close joint 'root' (opened on line 2), got 'MOTION'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "}\nMOTION", "}\n}\nMOTION")),
            "t.bvh:21: unbalanced '}': no joint is open");
  EXPECT_EQ(parse_error(kTiny.substr(0, kTiny.find("      CHANNELS 3 X"))),
            "t.bvh:13: expected '}' to close joint 'b' (opened on line 10), got end of file");
  EXPECT_EQ(parse_error(replace_once(kTiny, "  JOINT a\n  {\n", "  JOINT a\n")),
            "t.bvh:7: expected '{' after 'JOINT a', got 'OFFSET'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "      End Site\n      {\n", "      End Site\n")),
            "t.bvh:15: expected '{' after 'End Site', got 'OFFSET'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "OFFSET 1 0 0", "OFFSET 1 0")),
            "t.bvh:9: expected 3 numbers after OFFSET, got 'CHANNELS'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "OFFSET 1 0 0", "OFSET 1 0 0")),
            "t.bvh:8: unexpected 'OFSET' in joint 'a', expected OFFSET, CHANNELS, JOINT, End Site or '}'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "        OFFSET 0 0 3\n", "        CHANNELS 1 Xrotation\n")),
            "t.bvh:16: an End Site cannot have CHANNELS");
  EXPECT_EQ(parse_error(replace_once(kTiny, "ROOT root", "ROOT")),
            "t.bvh:2: expected a joint name after 'ROOT'");
  EXPECT_EQ(parse_error(replace_once(kTiny, "HIERARCHY\n", "HIERARCHY\nJOINT x\n")),
            "t.bvh:2: expected 'ROOT' after 'HIERARCHY', got 'JOINT'");
}

TEST(Bvh, ReadBvhNamesThePathInErrors) {
  const std::string dir = test::scratch_dir("bvh_errors");
  const std::string path = dir + "/bad.bvh";
  write_file_atomically(path, replace_once(kTiny, "Frames: 5", "Frames: 6"));
  try {
    read_bvh(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              path + ":29: file ends after 5 of the 6 frames declared by 'Frames:' on line 22");
  }
  EXPECT_THROW(read_bvh(dir + "/missing.bvh"), Error);
}

// Largest relative change over all frames of each bone's length. Skips a joint whose own
// translation channels sit directly under a root: that is the body's travel (the Bandai-Namco
// "Hips" under the static "joint_Root"), not a bone.
double worst_bone_length_change(const Motion& m) {
  double worst = 0;
  const Skeleton& s = *m.skeleton;
  for (int j = 0; j < m.points; ++j) {
    const int parent = s.parents[j];
    if (parent < 0) continue;
    if (s.parents[parent] < 0 && s.channels[j].has_translation) continue;
    double lo = INFINITY, hi = 0;
    for (int f = 0; f < m.frames; ++f) {
      const float* a = m.at(f, j);
      const float* b = m.at(f, parent);
      const double d = std::hypot(double(a[0]) - b[0], double(a[1]) - b[1], double(a[2]) - b[2]);
      lo = std::min(lo, d);
      hi = std::max(hi, d);
    }
    if (hi > 1e-6) worst = std::max(worst, (hi - lo) / hi);
  }
  return worst;
}

TEST(BvhRealData, CmuSalsaTake) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = read_bvh(test::shared_file("cmu/60_10_scaled.bvh"));
  EXPECT_EQ(m.frames, 1197);
  EXPECT_EQ(m.points, 43);
  EXPECT_FLOAT_EQ(m.fps, 120.0f);
  EXPECT_EQ(m.unit, Unit::Metre);
  EXPECT_EQ(m.names[0], "hip");
  const Skeleton& s = *m.skeleton;
  EXPECT_EQ(s.channels[0].rotation_order, "ZYX");
  EXPECT_TRUE(s.channels[0].has_translation);
  for (int j = 1; j < m.points; ++j) {
    EXPECT_EQ(s.channels[j].rotation_order, "ZXY") << m.names[j];
    EXPECT_FALSE(s.channels[j].has_translation) << m.names[j];
  }
  // Wrapping and multi-turn root angles must not bend the skeleton.
  EXPECT_LT(worst_bone_length_change(m), 1e-3);
  // The figure is about 1.19 units tall: the vertical extent of one frame is in that range.
  float lo = INFINITY, hi = -INFINITY;
  for (int p = 0; p < m.points; ++p) {
    lo = std::min(lo, m.at(0, p)[1]);
    hi = std::max(hi, m.at(0, p)[1]);
  }
  EXPECT_GT(hi - lo, 0.8f);
  EXPECT_LT(hi - lo, 1.4f);

  ReadOptions options;
  options.bvh_end_sites = true;
  const Motion e = read_bvh(test::shared_file("cmu/60_10_scaled.bvh"), options);
  EXPECT_EQ(e.points, 43 + 14);
  EXPECT_NE(e.point_index("leftEye_end"), -1);
  EXPECT_LT(worst_bone_length_change(e), 1e-3);
}

// "Frames:" as written in the header, read independently of the reader.
int declared_frames(const std::string& path) {
  const std::string text = read_file(path);
  const size_t at = text.find("Frames:");
  if (at == std::string::npos) return -1;
  size_t p = at + 7;
  while (p < text.size() && (text[p] == ' ' || text[p] == '\t')) ++p;
  int n = -1;
  std::from_chars(text.data() + p, text.data() + text.size(), n);
  return n;
}

TEST(BvhRealData, AllBandaiNamcoTakesLoadWithRigidBones) {
  CHOREO_REQUIRE_SHARED_DATA();
  std::vector<std::string> files;
  for (const auto& entry : std::filesystem::directory_iterator(test::shared_file("bandai-namco-1")))
    if (entry.path().extension() == ".bvh") files.push_back(entry.path().string());
  ASSERT_EQ(files.size(), 174u);
  long total = 0;
  double worst = 0;
  for (const std::string& f : files) {
    const Motion m = read_bvh(f);
    ASSERT_EQ(m.frames, declared_frames(f)) << f;
    ASSERT_EQ(m.points, 22) << f;
    ASSERT_FLOAT_EQ(m.fps, 30.0f) << f;
    ASSERT_EQ(m.unit, Unit::Centimetre) << f;
    ASSERT_EQ(m.skeleton->channels[5].rotation_order, "ZXY") << f;
    ASSERT_TRUE(m.skeleton->channels[5].has_translation) << f;
    total += m.frames;
    worst = std::max(worst, worst_bone_length_change(m));
  }
  EXPECT_EQ(total, 31914);
  EXPECT_LT(worst, 1e-3);
}

TEST(BvhRealData, BandaiNamcoTranslationChannelsGiveBoneLengthsOfTheOffsets) {
  CHOREO_REQUIRE_SHARED_DATA();
  // In these files a non-root joint's position channels repeat its OFFSET, so replacing the
  // offset by the channels (not adding to it) keeps every bone at its rest length.
  const Motion m = read_bvh(test::shared_file("bandai-namco-1/dataset-1_dance-short_normal_001.bvh"));
  EXPECT_EQ(m.frames, 1901);
  const int spine = m.point_index("Spine"), hips = m.point_index("Hips");
  ASSERT_GE(spine, 0);
  ASSERT_GE(hips, 0);
  const Vec3 rest = m.skeleton->offsets[spine];
  const double rest_length = std::hypot(rest[0], rest[1], rest[2]);
  for (int f = 0; f < m.frames; f += 100) {
    const float* a = m.at(f, spine);
    const float* b = m.at(f, hips);
    EXPECT_NEAR(std::hypot(a[0] - b[0], a[1] - b[1], a[2] - b[2]), rest_length, 1e-3 * rest_length);
  }
  // The hips stand about a metre above the floor, not two (which adding would give).
  EXPECT_GT(m.at(0, hips)[1], 70.0f);
  EXPECT_LT(m.at(0, hips)[1], 120.0f);
}

TEST(BvhRealData, ReadMotionDispatchesBvh) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion m = read_motion(test::shared_file("cmu/60_10_scaled.bvh"));
  EXPECT_EQ(m.frames, 1197);
  EXPECT_TRUE(m.skeleton.has_value());
}

}  // namespace
}  // namespace choreo
