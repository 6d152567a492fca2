// C3D reader and writer: the three c3d.org encodings of one trial, round trips of every
// processor/storage flavour, and the exact text of each bad-input error (files built in memory
// by mutating an encoded valid file, like ninja's manifest_parser_test).
#include "motion/c3d.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>

#include "motion/error.h"
#include "test_support.h"
#include "unit/c3d_bytes.h"

namespace choreo {
namespace {

const C3dProcessor kProcessors[] = {C3dProcessor::Intel, C3dProcessor::Dec, C3dProcessor::Mips};

std::string error_of(std::string_view bytes, ErrorKind* kind = nullptr) {
  try {
    parse_c3d(bytes, "bad.c3d");
  } catch (const Error& e) {
    if (kind) *kind = e.kind();
    return e.what();
  }
  return "(no error)";
}

// A take with fractional coordinates of both signs, a few gaps, cm units and Y up.
Motion hand_built(int frames, int points) {
  Motion m(frames, points, 120.0f);
  m.unit = Unit::Centimetre;
  m.up = UpAxis::Y;
  for (int p = 0; p < points; ++p) m.names[p] = "MK" + std::to_string(p);
  for (int f = 0; f < frames; ++f)
    for (int p = 0; p < points; ++p)
      for (int k = 0; k < 3; ++k)
        m.at(f, p)[k] = std::sin(0.37f * f + 1.3f * p + 2.1f * k) * (150.0f + 10.0f * k) + 0.123f;
  for (int f = 1; f < frames; f += 3) {
    const int p = (f * 7) % points;
    std::fill_n(m.at(f, p), 3, 0.0f);  // C3D stores gaps as zeros
    m.set_valid(f, p, false);
  }
  return m;
}

// `tolerance` 0 means bit-exact positions.
void expect_same(const Motion& expected, const Motion& actual, float tolerance) {
  ASSERT_EQ(expected.frames, actual.frames);
  ASSERT_EQ(expected.points, actual.points);
  EXPECT_EQ(expected.fps, actual.fps);
  EXPECT_EQ(expected.names, actual.names);
  EXPECT_EQ(expected.unit, actual.unit);
  EXPECT_EQ(expected.up, actual.up);
  EXPECT_EQ(expected.missing_samples(), actual.missing_samples());
  float worst = 0.0f;
  int mask_differences = 0;
  for (int f = 0; f < expected.frames; ++f)
    for (int p = 0; p < expected.points; ++p) {
      mask_differences += expected.is_valid(f, p) != actual.is_valid(f, p);
      for (int k = 0; k < 3; ++k)
        worst = std::max(worst, std::abs(expected.at(f, p)[k] - actual.at(f, p)[k]));
    }
  EXPECT_EQ(mask_differences, 0);
  EXPECT_LE(worst, tolerance);
}

size_t find_or_fail(const std::string& bytes, const std::string& what) {
  const size_t at = bytes.find(what);
  EXPECT_NE(at, std::string::npos) << what;
  return at;
}

TEST(C3dOrg, ThreeEncodingsDecodeToTheSameTrial) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion pc = read_c3d(test::shared_file("c3d-org/pc_real.c3d"));
  const Motion sgi = read_c3d(test::shared_file("c3d-org/sgi_real.c3d"));
  const Motion dec = read_c3d(test::shared_file("c3d-org/dec_int.c3d"));
  for (const Motion* m : {&pc, &sgi, &dec}) {
    EXPECT_EQ(m->points, 36);  // POINT:USED; POINT:LABELS has 75 entries
    EXPECT_EQ(m->frames, 89);
    EXPECT_EQ(m->fps, 50.0f);
    EXPECT_EQ(m->unit, Unit::Millimetre);
    EXPECT_EQ(m->up, UpAxis::Z);
    EXPECT_EQ(m->missing_samples(), 228u);
    EXPECT_EQ(m->valid.size(), 3204u);
    EXPECT_EQ(m->names.front(), "RFT1");
    EXPECT_EQ(m->names[3], "RSK1");
    EXPECT_EQ(m->names.back(), "LFA3");
    for (int f = 0; f < m->frames; ++f)
      for (int p = 0; p < m->points; ++p)
        if (!m->is_valid(f, p)) {
          ASSERT_EQ(m->at(f, p)[0], 0.0f);
          ASSERT_EQ(m->at(f, p)[2], 0.0f);
        }
  }
  // A marker value checked by hand: RSK1 at frame 0 is 1446 steps of the DEC file's scale.
  EXPECT_FLOAT_EQ(pc.at(0, 3)[0], 406.58899f);
  // MIPS is the Intel file byte-swapped; the Intel floats are the DEC integers times the scale
  // (computed in double and rounded once), so all three agree exactly.
  expect_same(pc, sgi, 0.0f);
  expect_same(pc, dec, 0.0f);
}

TEST(C3dOrg, RealTrialRoundTripsInEveryFlavour) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion pc = read_c3d(test::shared_file("c3d-org/pc_real.c3d"));
  for (C3dProcessor processor : kProcessors) {
    SCOPED_TRACE(int(processor));
    expect_same(pc, parse_c3d(encode_c3d(pc, {processor}), "float.c3d"), 0.0f);
    const float scale = 0.25f;
    const Motion as_int = parse_c3d(encode_c3d(pc, {processor, true, scale}), "int.c3d");
    expect_same(pc, as_int, scale / 2 * 1.0001f);
  }
}

TEST(C3dWriter, HandBuiltMotionsRoundTrip) {
  const Motion m = hand_built(40, 7);
  for (C3dProcessor processor : kProcessors) {
    SCOPED_TRACE(int(processor));
    expect_same(m, parse_c3d(encode_c3d(m, {processor}), "float.c3d"), 0.0f);
    const float scale = 0.01f;
    expect_same(m, parse_c3d(encode_c3d(m, {processor, true, scale}), "int.c3d"),
                scale / 2 * 1.001f);
    // Automatic scale: the largest |coordinate| becomes 32000 steps.
    float max_abs = 0.0f;
    for (float v : m.positions) max_abs = std::max(max_abs, std::abs(v));
    const float auto_scale = max_abs / 32000.0f;
    expect_same(m, parse_c3d(encode_c3d(m, {processor, true}), "auto.c3d"), auto_scale * 0.6f);
  }
}

TEST(C3dWriter, MoreThan255LabelsContinueInLabels2) {
  const Motion m = hand_built(3, 300);
  const std::string bytes = encode_c3d(m, {C3dProcessor::Mips, false, 0.0f, true});
  find_or_fail(bytes, "LABELS2");
  find_or_fail(bytes, "DESCRIPTIONS2");
  expect_same(m, parse_c3d(bytes, "many.c3d"), 0.0f);
}

TEST(C3dWriter, WritesAndReadsFiles) {
  const std::string path = test::scratch_dir("c3d") + "/take.c3d";
  const Motion m = hand_built(5, 2);
  write_c3d(path, m, {C3dProcessor::Dec});
  expect_same(m, read_c3d(path), 0.0f);
}

TEST(C3dWriter, RejectsTakesC3dCannotHold) {
  auto message = [](const Motion& m, const C3dWriteOptions& o = {}) {
    try {
      encode_c3d(m, o);
    } catch (const Error& e) {
      EXPECT_EQ(e.kind(), ErrorKind::BadArgument);
      return std::string(e.what());
    }
    return std::string("(no error)");
  };
  EXPECT_EQ(message(Motion(65536, 1, 30.0f)),
            "C3D output: 65536 frames; C3D holds 1 to 65535 (the header's frame numbers are "
            "16-bit)");
  Motion wide = hand_built(4, 2);
  wide.at(0, 0)[0] = -500.5f;
  EXPECT_EQ(message(wide, {C3dProcessor::Intel, true, 0.001f}),
            "C3D output: coordinate 500.5 does not fit 16-bit integers with scale 0.001; use a "
            "larger scale or float storage");
  Motion nan = hand_built(2, 2);
  nan.at(0, 1)[2] = std::nanf("");
  EXPECT_EQ(message(nan),
            "C3D output: point 'MK1' at frame 0 has coordinate nan, expected a "
            "finite value below 1e30");
}

TEST(C3dWriter, Exactly65535FramesUseTheHeaderFields) {
  Motion m(65535, 1, 100.0f);
  for (int f = 0; f < m.frames; ++f) m.at(f, 0)[0] = float(f);
  const Motion back = parse_c3d(encode_c3d(m, {C3dProcessor::Mips}), "long.c3d");
  ASSERT_EQ(back.frames, 65535);
  EXPECT_EQ(back.at(65534, 0)[0], 65534.0f);
}

// Analog samples sit between point frames; the reader must skip exactly that many values.
TEST(C3dReader, SkipsInterleavedAnalogSamples) {
  const Motion m = hand_built(6, 3);
  const std::string plain = encode_c3d(m);  // Intel float
  const size_t data_start = (uint8_t(plain[16]) - 1) * 512;
  const size_t frame_bytes = 3 * 4 * 4, analog_values = 5;
  std::string bytes = plain.substr(0, data_start);
  bytes[4] = char(analog_values);  // header word 3: analog values per point frame
  bytes[18] = 1;                   // analog samples per point frame (5 channels × 1)
  for (int f = 0; f < m.frames; ++f) {
    bytes += plain.substr(data_start + f * frame_bytes, frame_bytes);
    bytes += std::string(analog_values * 4, char(0x7f));  // junk that would wreck a misread
  }
  expect_same(m, parse_c3d(bytes, "analog.c3d"), 0.0f);
}

TEST(C3dReader, HeaderWinsOverContradictingParameters) {
  const Motion m = hand_built(10, 2);
  std::string bytes = encode_c3d(m);
  // A parameter record: name, int16 next offset, type, ndims (0: a scalar), value.
  bytes[find_or_fail(bytes, "DATA_START") + 10 + 4] = 9;
  bytes[find_or_fail(bytes, "FRAMES") + 6 + 4] = 99;
  testing::internal::CaptureStderr();
  const Motion back = parse_c3d(bytes, "odd.c3d");
  EXPECT_EQ(testing::internal::GetCapturedStderr(),
            "odd.c3d: warning: POINT:FRAMES is 99 but the header (bytes 6-9) says 10 frames; "
            "using the header\n"
            "odd.c3d: warning: POINT:DATA_START is 9 but the header (byte 16) says 3; using the "
            "header\n");
  expect_same(m, back, 0.0f);
}

TEST(C3dReader, ShortFileYieldsTheCompleteFrames) {
  const Motion m = hand_built(10, 2);
  const std::string bytes = encode_c3d(m);
  const size_t data_start = (uint8_t(bytes[16]) - 1) * 512, frame_bytes = 2 * 4 * 4;
  testing::internal::CaptureStderr();
  const Motion back = parse_c3d(bytes.substr(0, data_start + 3 * frame_bytes + 5), "short.c3d");
  EXPECT_EQ(testing::internal::GetCapturedStderr(),
            "short.c3d: warning: file holds 3 complete frames but the header says 10; reading 3\n");
  expect_same(m.slice(0, 3), back, 0.0f);
  EXPECT_EQ(error_of(bytes.substr(0, data_start + frame_bytes - 1)),
            "bad.c3d: byte 1024: file ends before the first complete frame (32 bytes per frame)");
}

TEST(C3dReader, BadHeadersNameTheByte) {
  const std::string good = encode_c3d(hand_built(4, 2));
  ASSERT_EQ(good.size(), 1536u);  // header, one parameter block, one data block
  EXPECT_EQ(error_of(good.substr(0, 100)),
            "bad.c3d: byte 0: file is 100 bytes, a C3D header needs 512");
  std::string bad = good;
  bad[1] = 0x12;
  EXPECT_EQ(error_of(bad), "bad.c3d: byte 1: expected 0x50 (C3D key), got 0x12");
  bad = good;
  bad[0] = char(200);
  EXPECT_EQ(error_of(bad),
            "bad.c3d: byte 0: parameter section starts at block 200 (byte 101888) "
            "but the file has only 1536 bytes");
  bad = good;
  bad[512 + 3] = 99;
  ErrorKind kind = ErrorKind::BadInput;
  EXPECT_EQ(error_of(bad, &kind),
            "bad.c3d: byte 515: unknown processor type 99, expected 84 "
            "(Intel), 85 (DEC) or 86 (MIPS)");
  EXPECT_EQ(kind, ErrorKind::Unsupported);
  bad = good;
  bad[2] = bad[3] = 0;
  EXPECT_EQ(error_of(bad),
            "bad.c3d: byte 2: header declares 0 3D points, expected at least 1 "
            "(choreo reads marker data)");
  bad[2] = bad[3] = char(0xff);
  EXPECT_EQ(error_of(bad),
            "bad.c3d: byte 2: header declares -1 3D points, expected at least 1 "
            "(choreo reads marker data)");
  bad = good;
  bad[16] = char(200);
  testing::internal::CaptureStderr();  // POINT:DATA_START (3) disagrees: a warning each time
  EXPECT_EQ(error_of(bad),
            "bad.c3d: byte 16: data section starts at block 200 (byte 101888) but "
            "the file has only 1536 bytes");
  bad[16] = 1;
  EXPECT_EQ(error_of(bad),
            "bad.c3d: byte 16: data section starts at block 1, expected a block after the header "
            "(2 or more)");
  EXPECT_NE(testing::internal::GetCapturedStderr().find("POINT:DATA_START is 3"),
            std::string::npos);
}

TEST(C3dReader, BadParameterRecordsNameTheByte) {
  const std::string good = encode_c3d(hand_built(4, 2));
  // LABELS is a [len, n] char array; claim 200 × 200 characters, far past the one-block section.
  const size_t labels = find_or_fail(good, "LABELS");
  std::string bad = good;
  bad[labels + 10] = bad[labels + 11] = char(200);
  EXPECT_EQ(error_of(bad), "bad.c3d: byte " + std::to_string(labels - 2) +
                               ": parameter record 'LABELS' runs past the end of the parameter "
                               "section (byte 1024)");
  bad = good;
  bad[labels + 8] = 3;
  EXPECT_EQ(error_of(bad), "bad.c3d: byte " + std::to_string(labels - 2) +
                               ": parameter 'LABELS' has type 3, expected -1 (char), 1 (byte), 2 "
                               "(int16) or 4 (float)");
  bad = good;
  bad[labels + 6] = char(0xfc);  // next offset -4
  bad[labels + 7] = char(0xff);
  EXPECT_EQ(error_of(bad), "bad.c3d: byte " + std::to_string(labels - 2) +
                               ": parameter record 'LABELS' points 4 bytes back for the next "
                               "record, expected a forward offset");
}

// ---------------------------------------------------------------- files other writers make
// Each quirk below was found in files that other readers (BTK, ezc3d) accept; each fixture is
// written byte by byte (tests/unit/c3d_bytes.h).

std::string warnings_of(const std::string& bytes, const std::string& name, Motion* out = nullptr,
                        const ReadOptions& options = {}) {
  testing::internal::CaptureStderr();
  Motion m = parse_c3d(bytes, name, options);
  if (out) *out = std::move(m);
  return testing::internal::GetCapturedStderr();
}

std::vector<std::string> numbered_labels(int n) {
  std::vector<std::string> labels;
  for (int i = 0; i < n; ++i) labels.push_back("MARKER_WITH_A_LONG_LABEL_" + std::to_string(i));
  return labels;
}

// PhoeniX Technologies' files: the section's block count says 1, its records fill 3 blocks and
// the data starts at block 8. BTK reads them; so does choreo now, with a warning.
TEST(C3dQuirks, ParameterSectionPastItsDeclaredBlocksReadsUpToTheDataStart) {
  test::C3dBytes spec;
  spec.labels = numbered_labels(40);
  spec.declared_blocks = 1;
  spec.empty_blocks = 3;
  const std::string bytes = spec.build();
  const size_t labels = find_or_fail(bytes, "LABELS");
  // The labels' data: after the name, next offset, type, dims count and 2 dims; 40 × 27 bytes.
  const size_t records_end = labels + 6 + 2 + 2 + 2 + 40 * 27;
  ASSERT_GT(records_end, 1024u) << "the records must run past the declared block";
  Motion m;
  EXPECT_EQ(warnings_of(bytes, "phoenix.c3d", &m),
            "phoenix.c3d: warning: the parameter section declares 1 block(s), up to byte 1024, "
            "but its records continue to byte " +
                std::to_string(records_end) + "; reading them up to the data start, as BTK does\n");
  ASSERT_EQ(m.points, 40);
  EXPECT_EQ(m.names[0], "MARKER_WITH_A_LONG_LABEL_0");
  EXPECT_EQ(m.names[39], "MARKER_WITH_A_LONG_LABEL_39");
  EXPECT_EQ(m.frames, 4);
  EXPECT_EQ(m.fps, 50.0f);
  EXPECT_EQ(m.at(3, 39)[0], test::C3dBytes::x(3, 39));

  // Records that run past even the data start are still an error, which says so.
  test::C3dBytes tight = spec;
  tight.empty_blocks = 0;
  std::string bad = tight.build();
  bad[16] = 3;  // the header's DATA_START: block 3, inside the labels
  EXPECT_EQ(error_of(bad), "bad.c3d: byte " + std::to_string(labels - 2) +
                               ": parameter record 'LABELS' runs past the end of the parameter "
                               "section (byte 1024)");
  bad[16] = 4;  // block 4 (byte 1536): past the declared block, still inside the labels
  EXPECT_EQ(error_of(bad), "bad.c3d: byte " + std::to_string(labels - 2) +
                               ": parameter record 'LABELS' runs past the data start (byte 1536)");
}

// A NUL inside a parameter name used to end the message there ("parameter record '").
TEST(C3dQuirks, NonPrintableBytesInParameterNamesAreEscapedInMessages) {
  const std::string good = encode_c3d(hand_built(4, 2));
  const size_t labels = find_or_fail(good, "LABELS");
  std::string bad = good;
  bad[labels + 2] = '\0';  // LA?ELS
  bad[labels + 10] = bad[labels + 11] = char(200);
  EXPECT_EQ(error_of(bad), "bad.c3d: byte " + std::to_string(labels - 2) +
                               ": parameter record 'LA\\x00ELS' runs past the end of the parameter "
                               "section (byte 1024)");
  bad = good;
  bad[labels + 2] = '\n';
  bad[labels + 3] = char(0xff);
  bad[labels + 8] = 3;
  EXPECT_EQ(error_of(bad), "bad.c3d: byte " + std::to_string(labels - 2) +
                               ": parameter 'LA\\x0A\\xFFLS' has type 3, expected -1 (char), 1 "
                               "(byte), 2 (int16) or 4 (float)");
}

// Unlabelled trajectories often share a label: every marker is kept and the repeats get
// LABEL~2, LABEL~3 (the scheme of unique_names), so names stay keys in inspect and the studio.
TEST(C3dQuirks, RepeatedLabelsKeepEveryMarkerUnderAUniqueName) {
  test::C3dBytes spec;
  spec.labels = {"100000", "LKNE", "100000", "100000"};
  Motion m;
  EXPECT_EQ(warnings_of(spec.build(), "dup.c3d", &m),
            "dup.c3d: warning: POINT:LABELS repeats labels; renamed 2 point(s): 100000 -> "
            "100000~2, 100000 -> 100000~3\n");
  EXPECT_EQ(m.names, (std::vector<std::string>{"100000", "LKNE", "100000~2", "100000~3"}));
  for (int p = 0; p < 4; ++p) EXPECT_EQ(m.at(1, p)[0], test::C3dBytes::x(1, p)) << p;
}

TEST(MotionNames, UniqueNamesNumbersRepeatsAndSkipsTakenNames) {
  EXPECT_EQ(unique_names({"a", "b"}), (std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(unique_names({"a", "a", "a~2", "b", "a", "b"}),
            (std::vector<std::string>{"a", "a~3", "a~2", "b", "a~4", "b~2"}));
  EXPECT_EQ(unique_names({"", ""}), (std::vector<std::string>{"", "~2"}));
}

// Vicon's Plug-in Gait stores angles, forces, moments and powers as points, listed by
// POINT:ANGLES etc. They are not positions: skipped by default (counted, with a warning), kept
// with ReadOptions::c3d_model_outputs.
TEST(C3dQuirks, ModelOutputsStoredAsPointsAreSkippedUnlessAskedFor) {
  test::C3dBytes spec;
  spec.labels = {"LASI", "LHipAngles", "RASI", "LKneeForce", "LHipPower", "LKneeMoment"};
  spec.point_strings = {{"ANGLES", {"LHipAngles", "RHipAngles"}},
                        {"FORCES", {"LKneeForce"}},
                        {"MOMENTS", {"LKneeMoment"}},
                        {"POWERS", {"LHipPower"}}};
  Motion m;
  EXPECT_EQ(warnings_of(spec.build(), "pig.c3d", &m),
            "pig.c3d: warning: skipped 4 model outputs stored as points (POINT:ANGLES 1, "
            "FORCES 1, MOMENTS 1, POWERS 1; e.g. 'LHipAngles'); reading the 2 markers "
            "(--model-outputs reads them too)\n");
  EXPECT_EQ(m.names, (std::vector<std::string>{"LASI", "RASI"}));
  EXPECT_EQ(m.skipped_model_outputs, 4);
  EXPECT_EQ(m.at(2, 1)[0], test::C3dBytes::x(2, 2));  // RASI is the file's third point

  ReadOptions all;
  all.c3d_model_outputs = true;
  EXPECT_EQ(warnings_of(spec.build(), "pig.c3d", &m, all), "");
  EXPECT_EQ(m.points, 6);
  EXPECT_EQ(m.skipped_model_outputs, 0);
  EXPECT_EQ(m.names[1], "LHipAngles");

  spec.labels = {"LHipAngles"};
  EXPECT_EQ(error_of(spec.build()),
            "bad.c3d: all 1 points are model outputs (POINT:ANGLES 1), not marker positions; "
            "--model-outputs reads them as points");
}

// 25 Hz computed in float32 is stored as 25.0000019 (one float step above 25).
TEST(C3dQuirks, AFloatRateOneStepFromAnIntegerIsThatInteger) {
  test::C3dBytes spec;
  spec.rate = std::nextafter(25.0f, 26.0f);
  ASSERT_NE(spec.rate, 25.0f);
  Motion m;
  warnings_of(spec.build(), "rate.c3d", &m);
  EXPECT_EQ(m.fps, 25.0f);
  spec.rate = 29.97f;  // a real non-integer rate stays
  warnings_of(spec.build(), "rate.c3d", &m);
  EXPECT_EQ(m.fps, 29.97f);
  EXPECT_EQ(as_written(m.fps), 29.97);
  EXPECT_EQ(as_written(std::nextafter(25.0f, 26.0f)), 25.000002);
}

}  // namespace
}  // namespace choreo
