// CSV motion: header variants, gaps, the time column, bit-exact round trips and exact errors.
#include "motion/csv.h"

#include <gtest/gtest.h>

#include <bit>
#include <cmath>
#include <cstring>
#include <random>

#include "motion/error.h"
#include "test_support.h"

namespace choreo {
namespace {

std::string error_of(const std::string& text, const ReadOptions& options = {}) {
  try {
    parse_csv(text, "t.csv", options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Csv, ReadsFrameColumnAndPoints) {
  Motion m = parse_csv(
      "frame,LKNE_x,LKNE_y,LKNE_z,RKNE_x,RKNE_y,RKNE_z\n"
      "0,1,2,3,4,5,6\n"
      "1,-1.5,2e-3,+3,4,5,6\r\n"
      "\n",
      "t.csv");
  EXPECT_EQ(m.frames, 2);
  EXPECT_EQ(m.points, 2);
  EXPECT_EQ(m.names, (std::vector<std::string>{"LKNE", "RKNE"}));
  EXPECT_EQ(m.fps, 30.0f);
  EXPECT_EQ(m.up, UpAxis::Y);
  EXPECT_FALSE(m.has_mask());
  EXPECT_EQ(m.at(1, 0)[0], -1.5f);
  EXPECT_EQ(m.at(1, 0)[1], 2e-3f);
  EXPECT_EQ(m.at(1, 0)[2], 3.0f);
  EXPECT_EQ(m.at(1, 1)[2], 6.0f);
}

TEST(Csv, HeaderVariants) {
  const char* headers[] = {"a_X,a_Y,a_Z,b_x,b_y,b_z", "a:X,a:Y,a:Z,b:x,b:y,b:z",
                           "a.x,a.y,a.z,b.X,b.Y,b.Z", "a x,a y,a z,b x,b y,b z",
                           "\"a_x\", \"a_y\" , \"a_z\",b_x,b_y,b_z"};
  for (const char* header : headers) {
    Motion m = parse_csv(std::string(header) + "\n1,2,3,4,5,6\n", "t.csv");
    EXPECT_EQ(m.names, (std::vector<std::string>{"a", "b"})) << header;
    EXPECT_EQ(m.at(0, 1)[0], 4.0f) << header;
  }
  // The name is split at its last separator, so names may hold separators themselves.
  Motion m = parse_csv("Frame,L_KNE_x,L_KNE_y,L_KNE_z\n0,1,2,3\n", "t.csv");
  EXPECT_EQ(m.names, std::vector<std::string>{"L_KNE"});
}

TEST(Csv, ExtraChannelsOfAPointAreIgnored) {
  Motion m = parse_csv("a_x,a_y,a_z,a_residual,b_x,b_y,b_z\n1,2,3,0.5,4,5,6\n", "t.csv");
  EXPECT_EQ(m.points, 2);
  EXPECT_EQ(m.at(0, 1)[0], 4.0f);
}

TEST(Csv, EmptyAndNanCellsAreGaps) {
  Motion m =
      parse_csv("a_x,a_y,a_z,b_x,b_y,b_z\n1,,3,4,5,6\n1,2,3,NaN,nan,NAN\n1,2,3,4,5,6\n", "t.csv");
  EXPECT_EQ(m.frames, 3);
  EXPECT_TRUE(m.has_mask());
  EXPECT_EQ(m.missing_samples(), 2u);
  EXPECT_FALSE(m.is_valid(0, 0));
  EXPECT_TRUE(m.is_valid(0, 1));
  EXPECT_FALSE(m.is_valid(1, 1));
  EXPECT_EQ(m.at(0, 0)[0], 0.0f);  // a gap's position is 0
  EXPECT_EQ(m.at(0, 0)[2], 0.0f);
}

TEST(Csv, RowOfEmptyCellsIsAFrameOfGaps) {
  Motion m = parse_csv("a_x,a_y,a_z\n1,2,3\n,,\n  \n", "t.csv");
  EXPECT_EQ(m.frames, 2);  // the whitespace-only line is skipped, the empty cells are not
  EXPECT_FALSE(m.is_valid(1, 0));
}

TEST(Csv, TimeColumnGivesTheFrameRate) {
  std::string text = "time,a_x,a_y,a_z\n";
  for (int f = 0; f < 241; ++f) text += std::to_string(f / 120.0).substr(0, 7) + ",1,2,3\n";
  EXPECT_EQ(parse_csv(text, "t.csv").fps, 120.0f);
  ReadOptions o;
  o.fps = 60;
  EXPECT_EQ(parse_csv(text, "t.csv", o).fps, 60.0f);
  EXPECT_FLOAT_EQ(parse_csv("time,a_x,a_y,a_z\n0,1,2,3\n0.04,1,2,3\n0.08,1,2,3\n", "t.csv").fps,
                  25.0f);
  EXPECT_EQ(parse_csv("time,a_x,a_y,a_z\n0,1,2,3\n", "t.csv").fps, 30.0f);  // one row: the default
  EXPECT_EQ(error_of("time,a_x,a_y,a_z\n0,1,2,3\n0.5,1,2,3\n0.5,1,2,3\n"),
            "t.csv:4: time 0.5 is not after the time on line 3");
  EXPECT_EQ(error_of("time,a_x,a_y,a_z\n0,1,2,3\n,1,2,3\n"),
            "t.csv:3: column 1 (time): '' is not a number");
}

TEST(Csv, NonNumericCell) {
  EXPECT_EQ(
      error_of("frame,LHEL_x,LHEL_y,LHEL_z,LKNE_x,LKNE_y,LKNE_z\n0,1,2,3,4,5,6\n1,1,2,3,4,abc,6\n"),
      "t.csv:3: column 6 (LKNE_y): 'abc' is not a number");
  EXPECT_EQ(error_of("a_x,a_y,a_z\n1,2,3x\n"), "t.csv:2: column 3 (a_z): '3x' is not a number");
  EXPECT_EQ(error_of("a_x,a_y,a_z\n1,inf,3\n"),
            "t.csv:2: column 2 (a_y): 'inf' is not a finite number");
  EXPECT_EQ(error_of("a_x,a_y,a_z\n1,1e999,3\n"),
            "t.csv:2: column 2 (a_y): '1e999' is not a number");
}

TEST(Csv, WrongColumnCount) {
  EXPECT_EQ(error_of("frame,a_x,a_y,a_z\n0,1,2,3\n1,1,2\n"),
            "t.csv:3: row has 3 columns, expected 4 like the header");
  EXPECT_EQ(error_of("frame,a_x,a_y,a_z\n0,1,2,3,4\n"),
            "t.csv:2: row has 5 columns, expected 4 like the header");
}

TEST(Csv, HeaderErrors) {
  EXPECT_EQ(error_of(""), "t.csv:1: expected a header row like frame,NAME_x,NAME_y,NAME_z");
  EXPECT_EQ(error_of("frame\n0\n"),
            "t.csv:1: the header names no point columns, expected frame,NAME_x,NAME_y,NAME_z,...");
  EXPECT_EQ(
      error_of("frame,a_x,a_z,a_y\n"),
      "t.csv:1: column 3 (a_z): expected a_y (a point's columns come as name_x, name_y, name_z)");
  EXPECT_EQ(error_of("frame,a_x,a_y\n"), "t.csv:1: point 'a' has no z column");
  EXPECT_EQ(error_of("a_x\n"), "t.csv:1: point 'a' has no y and z columns");
  EXPECT_EQ(error_of("frame,speed\n"),
            "t.csv:1: column 2 (speed): expected a point column named like NAME_x, NAME_y, NAME_z");
  EXPECT_EQ(error_of("a_x,a_y,a_z,a_x,a_y,a_z\n"),
            "t.csv:1: column 4 (a_x): point 'a' appears twice");
}

Motion awkward_motion() {
  Motion m(50, 4, 30.0f);
  std::mt19937 rng(99);
  for (float& v : m.positions) {
    do v = std::bit_cast<float>(uint32_t(rng()));
    while (!std::isfinite(v));
  }
  m.positions[0] = -0.0f;
  m.positions[1] = 1e-45f;
  m.positions[2] = 0.1f;
  m.names = {"LKNE", "R KNE", "a.b", "c_d"};
  m.set_valid(7, 2, false);
  std::fill_n(m.at(7, 2), 3, 0.0f);
  return m;
}

TEST(Csv, RoundTripIsBitExact) {
  const Motion m = awkward_motion();
  const std::string text = encode_csv(m);
  EXPECT_EQ(
      text.substr(0, text.find('\n')),
      "frame,LKNE_x,LKNE_y,LKNE_z,R KNE_x,R KNE_y,R KNE_z,a.b_x,a.b_y,a.b_z,c_d_x,c_d_y,c_d_z");
  const Motion back = parse_csv(text, "t.csv");
  EXPECT_EQ(back.names, m.names);
  ASSERT_EQ(back.positions.size(), m.positions.size());
  EXPECT_EQ(
      std::memcmp(back.positions.data(), m.positions.data(), m.positions.size() * sizeof(float)),
      0);
  EXPECT_EQ(back.valid, m.valid);
}

TEST(Csv, WriterFormat) {
  Motion m(2, 1, 30.0f);
  m.names = {"a"};
  m.positions = {0.1f, -2.0f, 3.5f, 1, 2, 3};
  m.set_valid(1, 0, false);
  EXPECT_EQ(encode_csv(m), "frame,a_x,a_y,a_z\n0,0.1,-2,3.5\n1,,,\n");
  m.names = {"a,b"};
  try {
    encode_csv(m);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(
        std::string(e.what()),
        "point name 'a,b' cannot be written to CSV (it is empty, holds a comma, quote or line "
        "break, or starts or ends with a space)");
  }
}

TEST(Csv, WriteAndReadAFile) {
  const std::string path = test::scratch_dir("csv_file") + "/take.csv";
  const Motion m = awkward_motion();
  write_csv(path, m);
  ReadOptions o;
  o.fps = 35;
  const Motion back = read_csv(path, o);
  EXPECT_EQ(back.fps, 35.0f);
  EXPECT_EQ(
      std::memcmp(back.positions.data(), m.positions.data(), m.positions.size() * sizeof(float)),
      0);
}

}  // namespace
}  // namespace choreo
