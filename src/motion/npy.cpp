// NPY reader and writer. The header is a Python dict literal, parsed by hand (the few keys NumPy
// writes: 'descr', 'fortran_order', 'shape'); the data is copied element by element so that any
// byte order, dtype and storage order lands in Motion's (frames, points, 3) float32 layout.
#include "motion/npy.h"

#include <bit>
#include <charconv>
#include <climits>
#include <algorithm>
#include <cmath>
#include <cstring>
#include <optional>

#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/limits.h"

namespace choreo {

namespace {

constexpr char kMagic[] = "\x93NUMPY";
constexpr size_t kMagicSize = 6;
constexpr size_t kHeaderAlign = 64;  // NumPy pads the header so the data starts 64-aligned

enum class ElementType { F4, F8, I2, I4 };

struct NpyHeader {
  ElementType type = ElementType::F4;
  size_t item_size = 4;
  bool big_endian = false;
  bool fortran_order = false;
  std::vector<size_t> shape;
  size_t data_offset = 0;  // byte offset of the first element
};

std::string shape_text(const std::vector<size_t>& shape) {
  std::string s = "(";
  for (size_t i = 0; i < shape.size(); ++i) {
    if (i) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ",";
  return s + ")";
}

// A cursor over the header dict; `base` is the header's offset in the file so errors name the
// byte in the file, not in the header.
class DictParser {
 public:
  DictParser(std::string_view text, size_t base, const std::string& name)
      : text_(text), base_(base), name_(name) {}

  NpyHeader parse() {
    NpyHeader h;
    bool have_descr = false, have_order = false, have_shape = false;
    skip_space();
    expect('{');
    for (;;) {
      skip_space();
      if (peek() == '}') break;
      const size_t key_at = pos_;
      std::string key = parse_string();
      skip_space();
      expect(':');
      skip_space();
      if (key == "descr") {
        const size_t at = pos_;
        parse_descr(parse_string(), at, h);
        have_descr = true;
      } else if (key == "fortran_order") {
        h.fortran_order = parse_bool();
        have_order = true;
      } else if (key == "shape") {
        h.shape = parse_shape();
        have_shape = true;
      } else {
        fail(key_at, "unexpected header key '" + key + "', expected 'descr', 'fortran_order' or 'shape'");
      }
      skip_space();
      if (peek() == ',') {
        ++pos_;  // a trailing comma before '}' is what NumPy itself writes
        continue;
      }
      if (peek() != '}') fail(pos_, std::string("expected ',' or '}' in the header, got ") + describe());
    }
    if (!have_descr) fail(pos_, "the header has no 'descr' key");
    if (!have_order) fail(pos_, "the header has no 'fortran_order' key");
    if (!have_shape) fail(pos_, "the header has no 'shape' key");
    return h;
  }

 private:
  [[noreturn]] void fail(size_t at, const std::string& message) {
    throw_at_byte(name_, base_ + at, message);
  }
  char peek() const { return pos_ < text_.size() ? text_[pos_] : '\0'; }
  std::string describe() const {
    if (pos_ >= text_.size()) return "the end of the header";
    return std::string("'") + text_[pos_] + "'";
  }
  void skip_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r'))
      ++pos_;
  }
  void expect(char c) {
    if (peek() != c) fail(pos_, std::string("expected '") + c + "' in the header, got " + describe());
    ++pos_;
  }
  std::string parse_string() {
    const char quote = peek();
    if (quote != '\'' && quote != '"') fail(pos_, "expected a quoted string in the header, got " + describe());
    const size_t start = ++pos_;
    while (pos_ < text_.size() && text_[pos_] != quote) ++pos_;
    if (pos_ >= text_.size()) fail(start - 1, "unterminated string in the header");
    return std::string(text_.substr(start, pos_++ - start));
  }
  bool parse_bool() {
    if (text_.substr(pos_, 4) == "True") return pos_ += 4, true;
    if (text_.substr(pos_, 5) == "False") return pos_ += 5, false;
    fail(pos_, "expected True or False for 'fortran_order', got " + describe());
  }
  std::vector<size_t> parse_shape() {
    std::vector<size_t> shape;
    expect('(');
    for (;;) {
      skip_space();
      if (peek() == ')') break;
      const size_t at = pos_;
      size_t value = 0;
      auto [end, ec] = std::from_chars(text_.data() + pos_, text_.data() + text_.size(), value);
      if (ec != std::errc() || end == text_.data() + pos_)
        fail(at, "expected a non-negative integer in 'shape', got " + describe());
      pos_ = size_t(end - text_.data());
      if (peek() == 'L') ++pos_;  // Python 2 wrote longs: (100L, 53L, 3L)
      shape.push_back(value);
      skip_space();
      if (peek() == ',') {
        ++pos_;
        continue;
      }
      if (peek() != ')') fail(pos_, "expected ',' or ')' in 'shape', got " + describe());
    }
    ++pos_;
    return shape;
  }
  void parse_descr(const std::string& d, size_t at, NpyHeader& h) {
    auto unsupported = [&] {
      fail(at, "dtype '" + d + "' is not supported, expected float32 or float64 ('<f4', '>f4', "
               "'<f8', '>f8') or int16/int32 ('<i2', '<i4')");
    };
    if (d.size() != 3) unsupported();
    if (d[0] == '<' || d[0] == '=') h.big_endian = false;  // '=' is native: NumPy writes '<' on x86
    else if (d[0] == '>') h.big_endian = true;
    else unsupported();
    const std::string kind = d.substr(1);
    if (kind == "f4") h.type = ElementType::F4, h.item_size = 4;
    else if (kind == "f8") h.type = ElementType::F8, h.item_size = 8;
    else if (kind == "i2") h.type = ElementType::I2, h.item_size = 2;
    else if (kind == "i4") h.type = ElementType::I4, h.item_size = 4;
    else unsupported();
  }

  std::string_view text_;
  size_t base_;
  const std::string& name_;
  size_t pos_ = 0;
};

NpyHeader parse_header(std::string_view bytes, const std::string& name) {
  if (bytes.size() < kMagicSize || bytes.substr(0, kMagicSize) != std::string_view(kMagic, kMagicSize))
    throw_at_byte(name, 0, "not an NPY file (expected the magic \\x93NUMPY)");
  if (bytes.size() < 8) throw_at_byte(name, bytes.size(), "truncated header: the file ends before the format version");
  const int major = static_cast<unsigned char>(bytes[6]);
  const int minor = static_cast<unsigned char>(bytes[7]);
  if ((major != 1 && major != 2 && major != 3) || minor != 0)
    throw_at_byte(name, 6, "NPY format version " + std::to_string(major) + "." + std::to_string(minor) +
                               " is not supported, expected 1.0, 2.0 or 3.0");
  // Version 1 stores the header length in 2 bytes; 2 and 3 in 4 (3 only allows a UTF-8 header,
  // which the dict parser treats as bytes anyway).
  const size_t len_size = major == 1 ? 2 : 4;
  if (bytes.size() < 8 + len_size)
    throw_at_byte(name, bytes.size(), "truncated header: the file ends before the header length");
  size_t header_len = 0;
  for (size_t i = 0; i < len_size; ++i)
    header_len |= size_t(static_cast<unsigned char>(bytes[8 + i])) << (8 * i);
  const size_t header_start = 8 + len_size;
  if (bytes.size() - header_start < header_len)
    throw_at_byte(name, header_start,
                  "truncated header: it should hold " + std::to_string(header_len) +
                      " bytes, the file has " + std::to_string(bytes.size() - header_start) + " left");
  NpyHeader h = DictParser(bytes.substr(header_start, header_len), header_start, name).parse();
  h.data_offset = header_start + header_len;
  return h;
}

template <typename T>
T load(const char* p, bool big_endian) {
  using U = std::conditional_t<sizeof(T) == 2, uint16_t, std::conditional_t<sizeof(T) == 4, uint32_t, uint64_t>>;
  U u;
  std::memcpy(&u, p, sizeof(U));
  if (big_endian != (std::endian::native == std::endian::big)) {
    U r = 0;
    for (size_t i = 0; i < sizeof(U); ++i) r = U(r << 8) | U((u >> (8 * i)) & 0xff);
    u = r;
  }
  T t;
  std::memcpy(&t, &u, sizeof(T));
  return t;
}

float load_element(const char* p, const NpyHeader& h) {
  switch (h.type) {
    case ElementType::F4: return load<float>(p, h.big_endian);
    case ElementType::F8: return float(load<double>(p, h.big_endian));
    case ElementType::I2: return float(load<int16_t>(p, h.big_endian));
    case ElementType::I4: return float(load<int32_t>(p, h.big_endian));
  }
  return 0.0f;
}

bool is_preset_count(size_t n) { return n == 53 || n == 15; }

void put_u32_le(std::string& out, uint32_t v) {
  for (int i = 0; i < 4; ++i) out.push_back(char((v >> (8 * i)) & 0xff));
}

// Motion is smooth in time, markers are not smooth across each other: the second difference
// of a point over three consecutive frames (its acceleration) is small, that of three
// neighbouring points in one frame is not. First differences do not tell a fast take apart (a
// dash moves 17 cm a frame, its joints are 30 cm apart); second differences do (3 cm vs 53 cm).
// Returns the axis (0 or 1) whose second differences are at most half the other's, or -1 when
// the data does not say (too small, linear, or no clear winner).
int smoother_axis(const char* data, const NpyHeader& h, size_t d0, size_t d1, size_t channels) {
  if (d0 < 4 || d1 < 4) return -1;
  const size_t s0 = h.fortran_order ? 1 : d1 * channels;
  const size_t s1 = h.fortran_order ? d0 : channels;
  const size_t s2 = h.fortran_order ? d0 * d1 : 1;
  auto value = [&](size_t i, size_t j, size_t c) {
    return double(load_element(data + (i * s0 + j * s1 + c * s2) * h.item_size, h));
  };
  // At most ~64k triples along each axis: enough to decide, cheap on a long take.
  const size_t step0 = std::max<size_t>(1, d0 / 256), step1 = std::max<size_t>(1, d1 / 256);
  double sum[2] = {0, 0};
  size_t count[2] = {0, 0};
  for (size_t i = 1; i + 1 < d0; i += step0)
    for (size_t j = 1; j + 1 < d1; j += step1) {
      double along0 = 0, along1 = 0;
      for (size_t c = 0; c < 3; ++c) {
        const double v = 2 * value(i, j, c);
        along0 += std::abs(value(i + 1, j, c) - v + value(i - 1, j, c));
        along1 += std::abs(value(i, j + 1, c) - v + value(i, j - 1, c));
      }
      if (std::isfinite(along0)) sum[0] += along0, ++count[0];
      if (std::isfinite(along1)) sum[1] += along1, ++count[1];
    }
  if (!count[0] || !count[1]) return -1;
  const double mean0 = sum[0] / count[0], mean1 = sum[1] / count[1];
  if (mean0 * 2 <= mean1 && mean1 > 0) return 0;
  if (mean1 * 2 <= mean0 && mean0 > 0) return 1;
  return -1;
}

}  // namespace

namespace {

// The header, with the data's size checked against the shape (with overflow checks: a corrupt
// shape must fail cleanly, not wrap around).
NpyHeader parse_checked_header(std::string_view bytes, const std::string& name, size_t* count_out) {
  const NpyHeader h = parse_header(bytes, name);
  size_t count = 1;
  bool overflow = false;
  for (size_t d : h.shape) overflow = overflow || __builtin_mul_overflow(count, d, &count);
  size_t needed = 0;
  overflow = overflow || __builtin_mul_overflow(count, h.item_size, &needed);
  const size_t available = bytes.size() - h.data_offset;
  if (overflow || needed != available)
    throw_at_byte(name, h.data_offset,
                  "data holds " + std::to_string(available) + " bytes, shape " + shape_text(h.shape) +
                      " needs " + (overflow ? std::string("more than 2^64") : std::to_string(needed)));
  if (count_out) *count_out = count;
  return h;
}

}  // namespace

NpyArray parse_npy_array(std::string_view bytes, const std::string& name) {
  size_t count = 0;
  const NpyHeader h = parse_checked_header(bytes, name, &count);
  NpyArray a;
  a.shape = h.shape;
  a.data.resize(count);
  const char* data = bytes.data() + h.data_offset;
  if (!h.fortran_order || h.shape.size() < 2) {
    for (size_t i = 0; i < count; ++i) a.data[i] = load_element(data + i * h.item_size, h);
    return a;
  }
  // Fortran order: the first index varies fastest. Walk the C-order index and find its element.
  const size_t dims = h.shape.size();
  std::vector<size_t> index(dims, 0);
  for (size_t i = 0; i < count; ++i) {
    size_t at = 0, stride = 1;
    for (size_t d = 0; d < dims; ++d) at += index[d] * stride, stride *= h.shape[d];
    a.data[i] = load_element(data + at * h.item_size, h);
    for (size_t d = dims; d-- > 0;) {
      if (++index[d] < h.shape[d]) break;
      index[d] = 0;
    }
  }
  return a;
}

Motion parse_npy(std::string_view bytes, const std::string& name, const ReadOptions& options) {
  if (options.channels < 3)
    throw_bad_argument("channels must be at least 3 (x, y, z), got " +
                       std::to_string(options.channels));
  const std::string& layout = options.npy_layout;
  if (layout != "auto" && layout != "frames-points-xyz" && layout != "points-frames-xyz")
    throw_bad_argument("npy layout must be auto, frames-points-xyz or points-frames-xyz, got '" +
                       layout + "'");

  const NpyHeader h = parse_checked_header(bytes, name, nullptr);

  // View the array as (d0, d1, C); a 2-D (frames, points*C) array is split by `channels`.
  size_t d0 = 0, d1 = 0, channels = 0;
  bool points_first = false;
  if (h.shape.size() == 3 && h.shape[2] >= size_t(options.channels)) {
    d0 = h.shape[0], d1 = h.shape[1], channels = h.shape[2];
    if (layout == "points-frames-xyz") {
      points_first = true;
    } else if (layout == "auto") {
      if (is_preset_count(d1)) points_first = false;
      else if (is_preset_count(d0)) points_first = true;
      else if (d0 < d1)
        // Longer dim first would make this (points, frames): right for the paper's layout,
        // wrong for a short take with many points. The data tells them apart.
        points_first = smoother_axis(bytes.data() + h.data_offset, h, d0, d1, channels) != 0;
    }
  } else if (h.shape.size() == 2 && h.shape[1] > 0 && h.shape[1] % size_t(options.channels) == 0) {
    channels = size_t(options.channels);
    d0 = h.shape[0], d1 = h.shape[1] / channels;
  } else if (h.shape.size() == 2) {
    throw_bad_input(name, "shape " + shape_text(h.shape) + " is not (frames, points*" +
                              std::to_string(options.channels) + ")");
  } else {
    throw_bad_input(name, "shape " + shape_text(h.shape) + " is not (frames, points, >=" +
                              std::to_string(options.channels) + ")");
  }
  const size_t frames = points_first ? d1 : d0;
  const size_t points = points_first ? d0 : d1;
  check_motion_size(name, frames, points);  // (2e9, 0, 3) holds no bytes but would loop 2e9 times
  if (frames > size_t(INT32_MAX) || points > size_t(INT32_MAX))
    throw_bad_input(name, "shape " + shape_text(h.shape) + " is too large");

  Motion m(int(frames), int(points), options.fps > 0 ? options.fps : 30.0f);
  // Element (i, j, c) of the (d0, d1, C) view sits at this many elements from the start.
  const size_t s0 = h.fortran_order ? 1 : d1 * channels;
  const size_t s1 = h.fortran_order ? d0 : channels;
  const size_t s2 = h.fortran_order ? d0 * d1 : 1;
  const char* data = bytes.data() + h.data_offset;
  for (size_t i = 0; i < d0; ++i)
    for (size_t j = 0; j < d1; ++j) {
      const int f = int(points_first ? j : i);
      const int p = int(points_first ? i : j);
      float* out = m.at(f, p);
      bool ok = true;
      for (size_t c = 0; c < 3; ++c) {
        out[c] = load_element(data + (i * s0 + j * s1 + c * s2) * h.item_size, h);
        ok = ok && !std::isnan(out[c]);
      }
      if (!ok) {
        out[0] = out[1] = out[2] = 0.0f;
        m.set_valid(f, p, false);
      }
    }
  return m;
}

Motion read_npy(const std::string& path, const ReadOptions& options) {
  return parse_npy(read_motion_file(path), path, options);
}

std::string encode_npy_array(const std::vector<float>& data, const std::vector<size_t>& shape) {
  size_t count = 1;
  for (size_t d : shape) count *= d;
  if (count != data.size())
    throw_bad_argument("encode_npy_array: shape " + shape_text(shape) + " holds " +
                       std::to_string(count) + " values, the data has " + std::to_string(data.size()));
  std::string header = "{'descr': '<f4', 'fortran_order': False, 'shape': " + shape_text(shape) + ", }";
  // Pad with spaces and end with '\n' so that magic + version + length + header is 64-aligned.
  const size_t unpadded = kMagicSize + 2 + 2 + header.size() + 1;
  header.append((kHeaderAlign - unpadded % kHeaderAlign) % kHeaderAlign, ' ');
  header.push_back('\n');
  if (header.size() > 0xffff) throw_bad_argument("encode_npy_array: shape " + shape_text(shape) + " is too long");

  std::string out;
  out.reserve(10 + header.size() + data.size() * 4);
  out.append(kMagic, kMagicSize);
  out.push_back(char(1));
  out.push_back(char(0));
  out.push_back(char(header.size() & 0xff));
  out.push_back(char(header.size() >> 8));
  out += header;
  if constexpr (std::endian::native == std::endian::little) {
    out.append(reinterpret_cast<const char*>(data.data()), data.size() * sizeof(float));
  } else {
    for (float v : data) put_u32_le(out, std::bit_cast<uint32_t>(v));
  }
  return out;
}

std::string encode_npy(const Motion& motion) {
  // NPY has no mask: gaps become NaN, which parse_npy turns back into invalid samples.
  std::vector<float> data = motion.positions;
  if (motion.has_mask())
    for (int f = 0; f < motion.frames; ++f)
      for (int p = 0; p < motion.points; ++p)
        if (!motion.is_valid(f, p))
          std::fill_n(data.begin() + (size_t(f) * motion.points + p) * 3, 3, std::nanf(""));
  return encode_npy_array(data, {size_t(motion.frames), size_t(motion.points), 3});
}

void write_npy(const std::string& path, const Motion& motion) {
  write_file_atomically(path, encode_npy(motion));
}

void write_npy_array(const std::string& path, const std::vector<float>& data,
                     const std::vector<size_t>& shape) {
  write_file_atomically(path, encode_npy_array(data, shape));
}

}  // namespace choreo
