// NPY reader/writer: hand-built files for every version, dtype, byte order and storage order,
// the layout guess, and the exact error text of each malformed case.
#include "motion/npy.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>

#include "motion/error.h"
#include "test_support.h"

namespace choreo {
namespace {

// Raw bytes of one element in the given byte order.
template <typename T>
std::string bytes_of(T value, bool big_endian) {
  char raw[sizeof(T)];
  std::memcpy(raw, &value, sizeof(T));
  std::string s(raw, sizeof(T));
  if (big_endian == (std::endian::native == std::endian::little)) std::reverse(s.begin(), s.end());
  return s;
}

template <typename T>
std::string elements(const std::vector<double>& values, bool big_endian) {
  std::string s;
  for (double v : values) s += bytes_of<T>(T(v), big_endian);
  return s;
}

// Magic, version, little-endian header length (2 bytes for 1.0, 4 for 2.0/3.0), header, data.
std::string npy_file(int major, const std::string& header, const std::string& data) {
  std::string s = "\x93NUMPY";
  s.push_back(char(major));
  s.push_back(char(0));
  const size_t n = header.size();
  s.push_back(char(n & 0xff));
  s.push_back(char((n >> 8) & 0xff));
  if (major >= 2) {
    s.push_back(char((n >> 16) & 0xff));
    s.push_back(char((n >> 24) & 0xff));
  }
  return s + header + data;
}

std::string dict(const std::string& descr, bool fortran, const std::string& shape) {
  return "{'descr': '" + descr + "', 'fortran_order': " + (fortran ? "True" : "False") +
         ", 'shape': " + shape + ", }\n";
}

// 2 frames x 2 points x 3, value = 100*frame + 10*point + channel.
const std::vector<double> kTwoByTwo = {0, 1, 2, 10, 11, 12, 100, 101, 102, 110, 111, 112};

void expect_two_by_two(const Motion& m) {
  ASSERT_EQ(m.frames, 2);
  ASSERT_EQ(m.points, 2);
  for (int f = 0; f < 2; ++f)
    for (int p = 0; p < 2; ++p)
      for (int c = 0; c < 3; ++c) EXPECT_EQ(m.at(f, p)[c], 100 * f + 10 * p + c) << f << p << c;
  EXPECT_FALSE(m.has_mask());
}

ReadOptions layout(const std::string& l) {
  ReadOptions o;
  o.npy_layout = l;
  return o;
}

std::string error_of(const std::string& bytes, const ReadOptions& options = {}) {
  try {
    parse_npy(bytes, "x.npy", options);
  } catch (const Error& e) {
    return e.what();
  }
  return "(no error)";
}

TEST(Npy, Version1LittleFloat32) {
  Motion m =
      parse_npy(npy_file(1, dict("<f4", false, "(2, 2, 3)"), elements<float>(kTwoByTwo, false)),
                "x.npy", layout("frames-points-xyz"));
  expect_two_by_two(m);
  EXPECT_EQ(m.fps, 30.0f);
  EXPECT_EQ(m.names[1], "p1");
}

TEST(Npy, Version2BigFloat32) {
  expect_two_by_two(
      parse_npy(npy_file(2, dict(">f4", false, "(2, 2, 3)"), elements<float>(kTwoByTwo, true)),
                "x.npy", layout("frames-points-xyz")));
}

TEST(Npy, Version3LittleFloat64) {
  expect_two_by_two(
      parse_npy(npy_file(3, dict("<f8", false, "(2, 2, 3)"), elements<double>(kTwoByTwo, false)),
                "x.npy", layout("frames-points-xyz")));
}

TEST(Npy, BigFloat64) {
  expect_two_by_two(
      parse_npy(npy_file(1, dict(">f8", false, "(2, 2, 3)"), elements<double>(kTwoByTwo, true)),
                "x.npy", layout("frames-points-xyz")));
}

TEST(Npy, Integers) {
  expect_two_by_two(
      parse_npy(npy_file(1, dict("<i2", false, "(2, 2, 3)"), elements<int16_t>(kTwoByTwo, false)),
                "x.npy", layout("frames-points-xyz")));
  expect_two_by_two(
      parse_npy(npy_file(1, dict(">i4", false, "(2, 2, 3)"), elements<int32_t>(kTwoByTwo, true)),
                "x.npy", layout("frames-points-xyz")));
}

TEST(Npy, FortranOrder) {
  // Element (f, p, c) of a (2, 2, 3) Fortran array sits at f + 2*p + 4*c.
  std::vector<double> fortran(12);
  for (int f = 0; f < 2; ++f)
    for (int p = 0; p < 2; ++p)
      for (int c = 0; c < 3; ++c) fortran[f + 2 * p + 4 * c] = 100 * f + 10 * p + c;
  expect_two_by_two(
      parse_npy(npy_file(1, dict("<f4", true, "(2, 2, 3)"), elements<float>(fortran, false)),
                "x.npy", layout("frames-points-xyz")));
}

TEST(Npy, PointsFramesLayout) {
  // (points, frames, 3): value = 100*frame + 10*point + channel at [p][f][c].
  std::vector<double> pf;
  for (int p = 0; p < 2; ++p)
    for (int f = 0; f < 2; ++f)
      for (int c = 0; c < 3; ++c) pf.push_back(100 * f + 10 * p + c);
  expect_two_by_two(
      parse_npy(npy_file(1, dict("<f4", false, "(2, 2, 3)"), elements<float>(pf, false)), "x.npy",
                layout("points-frames-xyz")));
  // The same bytes under "auto" with dims[0] >= dims[1] read as frames-first: swapped.
  Motion m =
      parse_npy(npy_file(1, dict("<f4", false, "(2, 2, 3)"), elements<float>(pf, false)), "x.npy");
  EXPECT_EQ(m.at(0, 1)[0], 100.0f);
}

TEST(Npy, AutoLayoutRule) {
  auto shape_of = [](size_t d0, size_t d1) {
    std::string shape = "(" + std::to_string(d0) + ", " + std::to_string(d1) + ", 3)";
    std::vector<double> zeros(d0 * d1 * 3, 0.0);
    Motion m =
        parse_npy(npy_file(1, dict("<f4", false, shape), elements<float>(zeros, false)), "x.npy");
    return std::make_pair(m.frames, m.points);
  };
  EXPECT_EQ(shape_of(53, 100), std::make_pair(100, 53));  // a preset count is the points
  EXPECT_EQ(shape_of(15, 10), std::make_pair(10, 15));
  EXPECT_EQ(shape_of(100, 15), std::make_pair(100, 15));
  EXPECT_EQ(shape_of(10, 53), std::make_pair(10, 53));
  EXPECT_EQ(shape_of(40, 7), std::make_pair(40, 7));  // longer dim first: frames first
  EXPECT_EQ(shape_of(7, 40), std::make_pair(40, 7));  // shorter dim first: points first
  EXPECT_EQ(shape_of(6, 6), std::make_pair(6, 6));
}

TEST(Npy, AutoLayoutFindsTheFramesOfAShortTakeBySmoothness) {
  // 20 frames of 22 points (a short Bandai take): more points than frames, so the size rule
  // alone would read it as (points, frames). Points zig-zag across the body and move smoothly
  // (a fast move: 1.5 cm a frame, while the points sit 30 cm apart).
  auto smooth = [](int frames, int points, bool points_first) {
    std::vector<double> v;
    for (int a = 0; a < (points_first ? points : frames); ++a)
      for (int b = 0; b < (points_first ? frames : points); ++b) {
        const int f = points_first ? b : a, p = points_first ? a : b;
        v.insert(v.end(), {30.0 * (p % 2) + 1.5 * f, 10.0 * (p % 3), 0.01 * f * f});
      }
    return v;
  };
  Motion fp = parse_npy(npy_file(1, dict("<f4", false, "(20, 22, 3)"),
                                 elements<float>(smooth(20, 22, false), false)),
                        "short.npy");
  EXPECT_EQ(fp.frames, 20);
  EXPECT_EQ(fp.points, 22);
  EXPECT_FLOAT_EQ(fp.at(3, 1)[0], 34.5f);
  // And the paper's (points, frames) order of a long take still reads as such.
  Motion pf = parse_npy(npy_file(1, dict("<f4", false, "(22, 300, 3)"),
                                 elements<float>(smooth(300, 22, true), false)),
                        "long.npy");
  EXPECT_EQ(pf.frames, 300);
  EXPECT_EQ(pf.points, 22);
  EXPECT_FLOAT_EQ(pf.at(3, 1)[0], 34.5f);
}

TEST(Npy, TwoDimensionalFramesByPointsTimesThree) {
  Motion m = parse_npy(npy_file(1, dict("<f4", false, "(2, 6)"), elements<float>(kTwoByTwo, false)),
                       "x.npy");
  expect_two_by_two(m);
}

TEST(Npy, ExtraChannelsAreDropped) {
  std::vector<double> four;
  for (size_t i = 0; i < kTwoByTwo.size(); ++i) {
    four.push_back(kTwoByTwo[i]);
    if (i % 3 == 2) four.push_back(-999);  // a fourth channel (e.g. a residual)
  }
  expect_two_by_two(
      parse_npy(npy_file(1, dict("<f4", false, "(2, 2, 4)"), elements<float>(four, false)), "x.npy",
                layout("frames-points-xyz")));
  ReadOptions two_d;
  two_d.channels = 4;
  expect_two_by_two(parse_npy(
      npy_file(1, dict("<f4", false, "(2, 8)"), elements<float>(four, false)), "x.npy", two_d));
}

TEST(Npy, NanMarksTheSampleInvalid) {
  std::vector<double> v = kTwoByTwo;
  v[3 * 3 + 1] = NAN;  // frame 1, point 1, y
  Motion m =
      parse_npy(npy_file(1, dict("<f8", false, "(2, 2, 3)"), elements<double>(v, false)), "x.npy");
  EXPECT_TRUE(m.has_mask());
  EXPECT_EQ(m.missing_samples(), 1u);
  EXPECT_FALSE(m.is_valid(1, 1));
  EXPECT_TRUE(m.is_valid(1, 0));
  EXPECT_EQ(m.at(1, 1)[0], 0.0f);
  EXPECT_EQ(m.at(1, 1)[1], 0.0f);
  EXPECT_EQ(m.at(1, 1)[2], 0.0f);
}

TEST(Npy, FpsOption) {
  ReadOptions o;
  o.fps = 35;
  EXPECT_EQ(
      parse_npy(npy_file(1, dict("<f4", false, "(2, 2, 3)"), elements<float>(kTwoByTwo, false)),
                "x.npy", o)
          .fps,
      35.0f);
}

TEST(Npy, HeaderToleratesSpacingQuotesAndKeyOrder) {
  const std::string header = "{ \"shape\" :(2,2,3) ,'fortran_order':False,  'descr':'<f4'   }   \n";
  expect_two_by_two(parse_npy(npy_file(1, header, elements<float>(kTwoByTwo, false)), "x.npy"));
  const std::string no_trailing = "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2, 3,)}";
  expect_two_by_two(
      parse_npy(npy_file(1, no_trailing, elements<float>(kTwoByTwo, false)), "x.npy"));
}

TEST(Npy, PythonTwoLongsInShape) {
  expect_two_by_two(
      parse_npy(npy_file(1, dict("<f4", false, "(2L, 2L, 3L)"), elements<float>(kTwoByTwo, false)),
                "x.npy", layout("frames-points-xyz")));
}

TEST(Npy, BadMagic) {
  EXPECT_EQ(error_of("PK\x03\x04 not numpy"),
            "x.npy: byte 0: not an NPY file (expected the magic \\x93NUMPY)");
  EXPECT_EQ(error_of(""), "x.npy: byte 0: not an NPY file (expected the magic \\x93NUMPY)");
}

TEST(Npy, BadVersion) {
  EXPECT_EQ(error_of(npy_file(4, dict("<f4", false, "(2, 2, 3)"), "")),
            "x.npy: byte 6: NPY format version 4.0 is not supported, expected 1.0, 2.0 or 3.0");
}

TEST(Npy, TruncatedHeader) {
  const std::string whole = npy_file(1, dict("<f4", false, "(2, 2, 3)"), "");
  EXPECT_EQ(error_of(whole.substr(0, 30)),
            "x.npy: byte 10: truncated header: it should hold 63 bytes, the file has 20 left");
  EXPECT_EQ(error_of(whole.substr(0, 9)),
            "x.npy: byte 9: truncated header: the file ends before the header length");
  EXPECT_EQ(
      error_of(npy_file(1, "{'descr': '<f4', 'fortran_order': False, 'shape': (2, 2, 3)", "")),
      "x.npy: byte 69: expected ',' or '}' in the header, got the end of the header");
}

TEST(Npy, TruncatedData) {
  const std::string header = dict("<f4", false, "(2, 2, 3)");  // 63 bytes: data at byte 73
  EXPECT_EQ(error_of(npy_file(1, header, elements<float>({1, 2, 3, 4, 5}, false))),
            "x.npy: byte 73: data holds 20 bytes, shape (2, 2, 3) needs 48");
  EXPECT_EQ(
      error_of(npy_file(1, dict("<f4", false, "(4294967296, 4294967296, 3)"), "")),
      "x.npy: byte 91: data holds 0 bytes, shape (4294967296, 4294967296, 3) needs more than 2^64");
}

TEST(Npy, BadDtype) {
  // The descr value's opening quote is header byte 10, file byte 20.
  EXPECT_EQ(error_of(npy_file(1, dict("<u1", false, "(2, 2, 3)"), std::string(12, '\0'))),
            "x.npy: byte 20: dtype '<u1' is not supported, expected float32 or float64 ('<f4', "
            "'>f4', '<f8', '>f8') or int16/int32 ('<i2', '<i4')");
  EXPECT_EQ(
      error_of(npy_file(1, "{'descr': [('x', '<f4')], 'fortran_order': False, 'shape': (1,)}", "")),
      "x.npy: byte 20: expected a quoted string in the header, got '['");
}

TEST(Npy, BadHeaderKeyAndBool) {
  EXPECT_EQ(error_of(npy_file(1, "{'descr': '<f4', 'order': False, 'shape': (1,)}", "")),
            "x.npy: byte 27: unexpected header key 'order', expected 'descr', 'fortran_order' or "
            "'shape'");
  EXPECT_EQ(error_of(npy_file(1, "{'descr': '<f4', 'fortran_order': 0, 'shape': (1,)}", "")),
            "x.npy: byte 44: expected True or False for 'fortran_order', got '0'");
  EXPECT_EQ(error_of(npy_file(1, "{'descr': '<f4', 'fortran_order': False}", "")),
            "x.npy: byte 49: the header has no 'shape' key");
}

TEST(Npy, BadShape) {
  EXPECT_EQ(error_of(npy_file(1, dict("<f4", false, "(100, 53, 2)"),
                              std::string(100 * 53 * 2 * 4, '\0'))),
            "x.npy: shape (100, 53, 2) is not (frames, points, >=3)");
  EXPECT_EQ(error_of(npy_file(1, dict("<f4", false, "(7,)"), std::string(28, '\0'))),
            "x.npy: shape (7,) is not (frames, points, >=3)");
  EXPECT_EQ(error_of(npy_file(1, dict("<f4", false, "(4, 7)"), std::string(112, '\0'))),
            "x.npy: shape (4, 7) is not (frames, points*3)");
  EXPECT_EQ(error_of(npy_file(1, dict("<f4", false, "(2, -2, 3)"), "")),
            "x.npy: byte 64: expected a non-negative integer in 'shape', got '-'");
}

TEST(Npy, BadOptions) {
  const std::string ok =
      npy_file(1, dict("<f4", false, "(2, 2, 3)"), elements<float>(kTwoByTwo, false));
  EXPECT_EQ(error_of(ok, layout("xyz")),
            "npy layout must be auto, frames-points-xyz or points-frames-xyz, got 'xyz'");
  ReadOptions two;
  two.channels = 2;
  EXPECT_EQ(error_of(ok, two), "channels must be at least 3 (x, y, z), got 2");
}

TEST(Npy, EncodeWritesVersion1AlignedHeader) {
  const std::string bytes = encode_npy_array({1, 2, 3, 4, 5}, {5});
  ASSERT_GE(bytes.size(), 10u);
  EXPECT_EQ(bytes.substr(0, 8), std::string("\x93NUMPY\x01\x00", 8));
  const size_t header_len = uint8_t(bytes[8]) | size_t(uint8_t(bytes[9])) << 8;
  EXPECT_EQ((10 + header_len) % 64, 0u);
  const std::string header = bytes.substr(10, header_len);
  EXPECT_EQ(header.substr(0, header.find('}') + 1),
            "{'descr': '<f4', 'fortran_order': False, 'shape': (5,), }");
  EXPECT_EQ(header.back(), '\n');
  EXPECT_EQ(bytes.size(), 10 + header_len + 20);
  EXPECT_EQ(error_of(bytes), "x.npy: shape (5,) is not (frames, points, >=3)");
  EXPECT_THROW(encode_npy_array({1, 2, 3}, {2, 2}), Error);
}

TEST(Npy, RoundTripIsBitExact) {
  Motion m(3, 4, 30.0f);
  uint32_t bits = 0x3f8ccccdu;
  for (float& v : m.positions) v = std::bit_cast<float>(bits += 0x01234567u & 0x807fffffu);
  for (float& v : m.positions)
    if (!std::isfinite(v)) v = 0.5f;
  m.set_valid(2, 1, false);
  std::fill_n(m.at(2, 1), 3, 0.0f);
  Motion back = parse_npy(encode_npy(m), "x.npy", layout("frames-points-xyz"));
  ASSERT_EQ(back.frames, 3);
  ASSERT_EQ(back.points, 4);
  EXPECT_EQ(std::memcmp(back.positions.data(), m.positions.data(), m.positions.size() * 4), 0);
  EXPECT_EQ(back.valid, m.valid);
}

TEST(Npy, WriteAndReadAFile) {
  const std::string dir = test::scratch_dir("npy_file");
  const std::string path = dir + "/take.npy";
  Motion m(20, 5, 30.0f);
  for (size_t i = 0; i < m.positions.size(); ++i) m.positions[i] = float(i) * 0.25f - 3.0f;
  write_npy(path, m);
  Motion back = read_npy(path);
  EXPECT_EQ(back.frames, 20);
  EXPECT_EQ(back.points, 5);
  EXPECT_EQ(back.positions, m.positions);
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir),
                          std::filesystem::directory_iterator()),
            1);
}

// Plain arrays (latent paths): every dtype and order the Motion reader takes, as C-order floats.
TEST(NpyArray, AnyDtypeAndOrderAsCOrderFloats) {
  // (2, 3) with value 10*row + column, stored Fortran order (columns first), big-endian float64.
  const std::string fortran =
      npy_file(1, dict(">f8", true, "(2, 3)"), elements<double>({0, 10, 1, 11, 2, 12}, true));
  NpyArray a = parse_npy_array(fortran, "f.npy");
  EXPECT_EQ(a.shape, (std::vector<size_t>{2, 3}));
  EXPECT_EQ(a.data, (std::vector<float>{0, 1, 2, 10, 11, 12}));
  const std::string ints =
      npy_file(2, dict("<i2", false, "(4,)"), elements<int16_t>({-1, 0, 7, 300}, false));
  EXPECT_EQ(parse_npy_array(ints, "i.npy").data, (std::vector<float>{-1, 0, 7, 300}));
  // What encode_npy_array writes reads back.
  const std::vector<float> values = {1.5f, -2.0f, 3.25f, 4.0f, 5.0f, 6.0f};
  NpyArray back = parse_npy_array(encode_npy_array(values, {3, 2}), "w.npy");
  EXPECT_EQ(back.shape, (std::vector<size_t>{3, 2}));
  EXPECT_EQ(back.data, values);
  // The errors are the Motion reader's, naming the byte.
  const std::string short_data =
      npy_file(1, dict("<f4", false, "(2, 3)"), elements<float>({1, 2}, false));
  try {
    parse_npy_array(short_data, "s.npy");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("data holds 8 bytes, shape (2, 3) needs 24"),
              std::string::npos)
        << e.what();
  }
}

}  // namespace
}  // namespace choreo
