// C3D reader and writer. A file is a chain of 512-byte blocks, numbered from 1:
//   block 1              header: parameter block pointer, 0x50 key, point count, analog samples
//                        per frame, first/last frame, scale factor, DATA_START, frame rate
//   block P .. P+n-1     parameter section: 4 bytes (n in byte 2, processor type in byte 3), then
//                        group and parameter records chained by next-record offsets
//   block DATA_START ..  one record per frame: points × (x, y, z, residual word), then that frame's
//                        analog samples; all int16 (scaled) or all float, as the scale's sign says
// Every word follows the processor type: Intel little-endian IEEE, MIPS big-endian IEEE, DEC
// little-endian integers and VAX F-floating floats.
#include "motion/c3d.h"

#include <algorithm>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <map>
#include <optional>
#include <set>

#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/limits.h"

namespace choreo {
namespace {

constexpr size_t kBlock = 512;
constexpr uint8_t kKey = 0x50;
constexpr int kC3dMaxFrames = 65535;  // the header's first/last frame words are 16-bit
constexpr int kC3dMaxPoints = 32767;  // the header's point count and POINT:USED are int16
// POINT parameters listing the labels of points that are model outputs, not marker positions
// (the point types of Vicon's Plug-in Gait, as BTK and ezc3d read them).
constexpr const char* kModelOutputGroups[] = {"ANGLES", "FORCES",  "MOMENTS",
                                              "POWERS", "SCALARS", "REACTIONS"};

// A parameter's number as the uint16 it stands for (int16 storage counts up to 65535); 0 for a
// value no 16-bit word holds (NaN, 1e30 in a float parameter), which the checks then report.
uint16_t as_u16(double v) { return std::isfinite(v) && std::abs(v) < 65536 ? uint16_t(int(v)) : 0; }

std::string hex_byte(int v) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", v & 0xff);
  return buf;
}

// The rate a float32 header field means: writers that compute 25 Hz in float store
// 25.0000019 (one step of the float above 25); within 1e-5 of an integer rate, that integer.
float snap_rate(float rate) {
  const float nearest = std::round(rate);
  return nearest >= 1 && std::abs(rate - nearest) <= 1e-5f * nearest ? nearest : rate;
}

std::string number(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", v);
  return buf;
}

// The byte order of one processor type; the only code that knows about endianness and VAX floats.
struct Codec {
  C3dProcessor processor;

  bool big_endian() const { return processor == C3dProcessor::Mips; }

  uint16_t u16(const uint8_t* p) const {
    return big_endian() ? uint16_t(p[0] << 8 | p[1]) : uint16_t(p[1] << 8 | p[0]);
  }
  int16_t i16(const uint8_t* p) const { return int16_t(u16(p)); }

  float f32(const uint8_t* p) const {
    auto word = [&](int i) { return uint32_t(p[i + 1]) << 8 | p[i]; };  // little-endian 16 bits
    switch (processor) {
      case C3dProcessor::Intel:
        return std::bit_cast<float>(word(2) << 16 | word(0));
      case C3dProcessor::Mips:
        return std::bit_cast<float>(uint32_t(p[0]) << 24 | uint32_t(p[1]) << 16 |
                                    uint32_t(p[2]) << 8 | p[3]);
      case C3dProcessor::Dec: {
        // VAX F-floating stores the word holding sign and exponent first; its exponent bias is
        // 128 (IEEE: 127) with the hidden bit worth 0.5 (IEEE: 1), so the word-swapped bits read
        // as IEEE are exactly 4× the value. Exponent 0 means zero.
        const uint32_t bits = word(0) << 16 | word(2);
        if ((bits >> 23 & 0xff) == 0) return 0.0f;
        return std::bit_cast<float>(bits) / 4.0f;
      }
    }
    return 0.0f;
  }

  void put_u16(std::string& out, uint16_t v) const {
    const char lo = char(v & 0xff), hi = char(v >> 8);
    out += big_endian() ? hi : lo;
    out += big_endian() ? lo : hi;
  }

  void put_f32(std::string& out, float v) const {
    uint32_t bits = std::bit_cast<uint32_t>(v);
    if (processor == C3dProcessor::Dec) {
      const float x4 = v * 4.0f;  // callers keep |v| far below the overflow
      bits = std::fpclassify(x4) == FP_NORMAL ? std::bit_cast<uint32_t>(x4) : 0;
      bits = bits << 16 | bits >> 16;  // sign/exponent word first
    }
    if (big_endian()) {
      for (int shift : {24, 16, 8, 0}) out += char(bits >> shift & 0xff);
    } else {
      for (int shift : {0, 8, 16, 24}) out += char(bits >> shift & 0xff);
    }
  }
};

// One parameter as stored; its data stay raw bytes in the processor's order.
struct Param {
  int type = 0;  // -1 char, 1 byte, 2 int16, 4 float
  std::vector<int> dims;
  const uint8_t* data = nullptr;
  size_t count() const {
    size_t n = 1;
    // Saturates: up to 255 dims of up to 255 would wrap; a parameter section is < 2^17 bytes.
    for (int d : dims) n = std::min<size_t>(n * size_t(d), size_t(1) << 32);
    return n;
  }
};

std::string upper_trimmed(std::string s) {
  const auto first = s.find_first_not_of(" \t\r\n");
  if (first == std::string::npos) return "";
  s = s.substr(first, s.find_last_not_of(" \t\r\n") + 1 - first);
  for (auto& c : s) c = char(std::toupper(static_cast<unsigned char>(c)));
  return s;
}

std::string trimmed(const std::string& s) {
  const auto first = s.find_first_not_of(std::string(" \t\r\n\0", 5));
  if (first == std::string::npos) return "";
  return s.substr(first, s.find_last_not_of(std::string(" \t\r\n\0", 5)) + 1 - first);
}

// Everything the reader needs while it walks one file.
struct C3dFile {
  const uint8_t* bytes;
  size_t size;
  const std::string& name;
  Codec codec;
  std::map<std::string, Param> params;  // "POINT:LABELS"
  std::set<std::string> warned;

  void warn(const std::string& message) {
    if (warned.insert(message).second) std::cerr << name << ": warning: " << message << "\n";
  }

  const Param* find(const std::string& key) const {
    auto it = params.find(key);
    return it == params.end() ? nullptr : &it->second;
  }

  // First element of a numeric parameter.
  std::optional<double> number_param(const std::string& key) const {
    const Param* p = find(key);
    if (!p || p->count() == 0) return std::nullopt;
    switch (p->type) {
      case 1:
        return double(p->data[0]);
      case 2:
        return double(codec.i16(p->data));
      case 4:
        return double(codec.f32(p->data));
      default:
        return std::nullopt;
    }
  }

  // A char parameter as its strings: dims [len] is one string, [len, n, ...] is n... strings.
  std::vector<std::string> strings_param(const std::string& key) const {
    const Param* p = find(key);
    std::vector<std::string> out;
    if (!p || p->type != -1) return out;
    const size_t len = p->dims.empty() ? 1 : size_t(p->dims[0]);
    const size_t n = len == 0 ? 0 : p->count() / len;
    for (size_t i = 0; i < n; ++i)
      out.push_back(trimmed(std::string(reinterpret_cast<const char*>(p->data) + i * len, len)));
    return out;
  }

  // Records from `start` up to `end`, the section's declared end (its block count), or beyond it
  // up to `limit` (the data start) where the records continue past their declared size.
  void parse_parameters(size_t start, size_t end, size_t limit);
};

void C3dFile::parse_parameters(size_t start, size_t declared_end, size_t limit) {
  std::map<int, std::string> groups;
  std::vector<std::pair<int, std::pair<std::string, Param>>> members;  // group id, name, param
  const size_t end = std::max(declared_end, limit);
  const std::string end_text =
      end == declared_end ? "the end of the parameter section (byte " + std::to_string(end) + ")"
                          : "the data start (byte " + std::to_string(end) + ")";
  size_t reached = start;  // the furthest byte a record's name or data took
  size_t pos = start + 4;
  while (pos + 2 <= end) {
    const size_t record = pos;
    const int name_length = std::abs(int(int8_t(bytes[pos])));  // negative: locked
    const int id = int8_t(bytes[pos + 1]);                      // negative: a group
    if (name_length == 0 || id == 0) break;                     // the end of the records
    std::string record_name;
    auto need = [&](size_t n) {
      if (pos + n > end)
        throw_at_byte(name, record,
                      "parameter record '" + printable(record_name) + "' runs past " + end_text);
      reached = std::max(reached, pos + n);
    };
    pos += 2;
    need(name_length);
    record_name =
        upper_trimmed(std::string(reinterpret_cast<const char*>(bytes + pos), name_length));
    pos += name_length;
    need(2);
    const int next = codec.i16(bytes + pos);  // counted from this word
    const size_t next_pos = pos + next;
    pos += 2;
    if (id < 0) {
      groups[-id] = record_name;
    } else {
      need(2);
      Param p;
      p.type = int8_t(bytes[pos]);
      const int ndims = bytes[pos + 1];
      pos += 2;
      if (p.type != -1 && p.type != 1 && p.type != 2 && p.type != 4)
        throw_at_byte(name, record,
                      "parameter '" + printable(record_name) + "' has type " +
                          std::to_string(p.type) +
                          ", expected -1 (char), 1 (byte), 2 (int16) or 4 (float)");
      need(ndims);
      for (int d = 0; d < ndims; ++d) p.dims.push_back(bytes[pos + d]);
      pos += ndims;
      need(p.count() * std::abs(p.type));
      p.data = bytes + pos;
      members.push_back({id, {record_name, p}});
    }
    if (next < 0)
      throw_at_byte(name, record,
                    "parameter record '" + printable(record_name) + "' points " +
                        std::to_string(-next) +
                        " bytes back for the next record, expected a forward offset");
    if (next == 0) break;  // the last record
    pos = next_pos;
  }
  if (reached > declared_end)
    warn("the parameter section declares " + std::to_string((declared_end - start) / kBlock) +
         " block(s), up to byte " + std::to_string(declared_end) +
         ", but its records continue to byte " + std::to_string(reached) +
         "; reading them up to the data start, as BTK does");
  // Parameters may come before their group's record, so names are joined only now.
  for (auto& [id, entry] : members) {
    auto g = groups.find(id);
    params[(g == groups.end() ? "GROUP" + std::to_string(id) : g->second) + ":" + entry.first] =
        entry.second;
  }
}

// What the header and the parameters say about the frames, once they agree (or the header won).
struct C3dLayout {
  int points = 0;
  int frames = 0;
  float fps = 0.0f;
  float scale = 0.0f;
  bool is_float = false;  // float storage (negative scale) rather than scaled int16
  size_t value_bytes = 2;
  size_t stride = 0;      // bytes per frame record
  size_t data_start = 0;  // byte offset of frame 0
};

// The checks before anything is read: the size, the key, the parameter section, the processor.
C3dProcessor check_header(const uint8_t* bytes, size_t size, const std::string& name,
                          size_t& param_start) {
  if (size < kBlock)
    throw_at_byte(name, 0, "file is " + std::to_string(size) + " bytes, a C3D header needs 512");
  if (bytes[1] != kKey)
    throw_at_byte(name, 1, "expected 0x50 (C3D key), got " + hex_byte(bytes[1]));
  const size_t param_block = bytes[0];
  param_start = (param_block == 0 ? 0 : param_block - 1) * kBlock;
  if (param_block < 2 || param_start + 4 > size)
    throw_at_byte(name, 0,
                  "parameter section starts at block " + std::to_string(param_block) + " (byte " +
                      std::to_string(param_start) + ") but the file has only " +
                      std::to_string(size) + " bytes");
  const int processor = bytes[param_start + 3];
  if (processor < 84 || processor > 86)
    throw Error(ErrorKind::Unsupported,
                name + ": byte " + std::to_string(param_start + 3) + ": unknown processor type " +
                    std::to_string(processor) + ", expected 84 (Intel), 85 (DEC) or 86 (MIPS)");
  return C3dProcessor(processor);
}

// The header's words, the parameter section read, and every disagreement between them warned
// about; then where the frames are and how many the file holds.
C3dLayout read_layout(C3dFile& file, size_t param_start) {
  const uint8_t* bytes = file.bytes;
  const size_t size = file.size;
  const std::string& name = file.name;
  const Codec& c = file.codec;

  // Header words (byte offsets): 2 points, 4 analog values per frame, 6/8 first/last frame,
  // 12 scale, 16 DATA_START, 18 analog samples per frame, 20 frame rate.
  const int points = c.i16(bytes + 2);
  const size_t analog_values = c.u16(bytes + 4);
  const int first_frame = c.u16(bytes + 6), last_frame = c.u16(bytes + 8);
  const float scale = c.f32(bytes + 12);
  size_t data_block = c.u16(bytes + 16);
  float fps = c.f32(bytes + 20);

  // Some writers (PhoeniX Technologies') declare fewer parameter blocks than their records
  // fill; the blocks before the data start hold nothing else, so records may run up to there.
  const size_t param_blocks = bytes[param_start + 2];
  const size_t declared_end =
      std::min(size, param_start + std::max<size_t>(param_blocks, 1) * kBlock);
  const size_t header_data_start = data_block < 2 ? 0 : (data_block - 1) * kBlock;
  file.parse_parameters(param_start, declared_end,
                        std::clamp(header_data_start, declared_end, size));
  if (points <= 0)
    throw_at_byte(name, 2,
                  "header declares " + std::to_string(points) +
                      " 3D points, expected at least 1 (choreo reads marker data)");
  if (last_frame < first_frame)
    throw_at_byte(name, 6,
                  "header frame range " + std::to_string(first_frame) + ".." +
                      std::to_string(last_frame) + " is empty");
  if (!std::isfinite(scale) || scale == 0.0f)
    throw_at_byte(name, 12, "scale factor is " + number(scale) + ", expected a non-zero number");
  int frames = last_frame - first_frame + 1;

  // Where the parameters disagree with the header, trust the header (as btk and ezc3d do).
  auto check = [&](const std::string& key, double header, const std::string& where) {
    auto v = file.number_param(key);
    if (v && std::abs(*v - header) > 1e-6 * std::abs(header))
      file.warn(key + " is " + number(*v) + " but the header (" + where + ") says " +
                number(header) + "; using the header");
  };
  check("POINT:USED", points, "byte 2");
  check("POINT:SCALE", scale, "byte 12");
  // POINT:FRAMES is int16 but counts up to 65535, like the header.
  if (auto v = file.number_param("POINT:FRAMES"); v && as_u16(*v) != frames)
    file.warn("POINT:FRAMES is " + number(as_u16(*v)) + " but the header (bytes 6-9) says " +
              std::to_string(frames) + " frames; using the header");
  if (data_block == 0 && file.number_param("POINT:DATA_START")) {
    data_block = as_u16(*file.number_param("POINT:DATA_START"));
    file.warn("header DATA_START (byte 16) is 0; using POINT:DATA_START " +
              std::to_string(data_block));
  }
  check("POINT:DATA_START", double(data_block), "byte 16");
  if (!(fps > 0) && file.number_param("POINT:RATE")) {
    fps = float(*file.number_param("POINT:RATE"));
    file.warn("header frame rate (byte 20) is not positive; using POINT:RATE " + number(fps));
  }
  if (!(fps > 0) || !std::isfinite(fps))
    throw_at_byte(name, 20, "frame rate is " + number(fps) + ", expected a positive number");
  check("POINT:RATE", fps, "byte 20");

  const bool is_float = scale < 0;
  const size_t value_bytes = is_float ? 4 : 2;
  const size_t stride = (size_t(points) * 4 + analog_values) * value_bytes;
  const size_t data_start = (data_block == 0 ? 0 : data_block - 1) * kBlock;
  if (data_block < 2)
    throw_at_byte(name, 16,
                  "data section starts at block " + std::to_string(data_block) +
                      ", expected a block after the header (2 or more)");
  if (data_start >= size)
    throw_at_byte(name, 16,
                  "data section starts at block " + std::to_string(data_block) + " (byte " +
                      std::to_string(data_start) + ") but the file has only " +
                      std::to_string(size) + " bytes");
  const size_t present = (size - data_start) / stride;
  if (present == 0)
    throw_at_byte(name, data_start,
                  "file ends before the first complete frame (" + std::to_string(stride) +
                      " bytes per frame)");
  if (present < size_t(frames)) {
    file.warn("file holds " + std::to_string(present) + " complete frames but the header says " +
              std::to_string(frames) + "; reading " + std::to_string(present));
    frames = int(present);
  }
  return {points, frames, fps, scale, is_float, value_bytes, stride, data_start};
}

// One label per point (possibly empty). Labels continue in LABELS2, LABELS3 ... when there are
// more than 255; those past the header's point count are not markers.
std::vector<std::string> point_labels(C3dFile& file, int points) {
  std::vector<std::string> labels = file.strings_param("POINT:LABELS");
  for (int k = 2;; ++k) {
    auto more = file.strings_param("POINT:LABELS" + std::to_string(k));
    if (more.empty()) break;
    labels.insert(labels.end(), more.begin(), more.end());
  }
  if (int(labels.size()) < points)
    file.warn("POINT:LABELS names " + std::to_string(labels.size()) + " of " +
              std::to_string(points) + " points; the rest are named p<index>");
  labels.resize(std::max<size_t>(labels.size(), size_t(points)));
  return labels;
}

// The points that are read: all of them, or only the markers. Model outputs that Vicon's
// Plug-in Gait (and others) store as points are listed by label in one group parameter each;
// they are not positions, so only markers are read by default.
std::vector<int> kept_points(C3dFile& file, const std::vector<std::string>& labels, int points,
                             const ReadOptions& options) {
  std::map<std::string, std::string> output_group;  // label -> the group that lists it
  if (!options.c3d_model_outputs)
    for (const char* group : kModelOutputGroups)
      for (const std::string& label : file.strings_param(std::string("POINT:") + group))
        if (!label.empty()) output_group.emplace(label, group);
  std::vector<int> kept;
  std::map<std::string, std::vector<std::string>> skipped;  // group -> its labels among points
  for (int i = 0; i < points; ++i) {
    auto it = labels[i].empty() ? output_group.end() : output_group.find(labels[i]);
    if (it == output_group.end())
      kept.push_back(i);
    else
      skipped[it->second].push_back(labels[i]);
  }
  const int skipped_count = points - int(kept.size());
  if (skipped_count > 0) {
    std::string what, example;
    for (const auto& [group, list] : skipped) {
      what += (what.empty() ? "" : ", ") + group + " " + std::to_string(list.size());
      if (example.empty()) example = list.front();
    }
    if (kept.empty())
      throw_bad_input(file.name,
                      "all " + std::to_string(points) + " points are model outputs (POINT:" + what +
                          "), not marker positions; --model-outputs reads them as points");
    file.warn("skipped " + std::to_string(skipped_count) +
              " model outputs stored as points (POINT:" + what + "; e.g. '" + printable(example) +
              "'); reading the " + std::to_string(kept.size()) +
              " markers (--model-outputs reads them too)");
  }
  return kept;
}

// An empty take of the kept points: their names, the up axis and the unit the parameters say.
Motion empty_take(C3dFile& file, const C3dLayout& layout, const std::vector<std::string>& labels,
                  const std::vector<int>& kept) {
  check_motion_size(file.name, uint64_t(layout.frames),
                    uint64_t(kept.size()));  // bounded by the bytes present
  Motion m(layout.frames, int(kept.size()), snap_rate(layout.fps));
  m.skipped_model_outputs = layout.points - int(kept.size());
  m.up = UpAxis::Z;  // Vicon's convention; a file can say otherwise with POINT:Y_SCREEN
  auto y_screen = file.strings_param("POINT:Y_SCREEN");
  if (!y_screen.empty() && upper_trimmed(y_screen[0]) == "+Y") m.up = UpAxis::Y;
  auto units = file.strings_param("POINT:UNITS");
  if (!units.empty()) {
    const std::string u = upper_trimmed(units[0]);
    m.unit = u == "MM"   ? Unit::Millimetre
             : u == "CM" ? Unit::Centimetre
             : u == "M"  ? Unit::Metre
                         : Unit::Unknown;
  }
  // Two markers may share a label (unlabelled trajectories often do): every point is kept, and
  // repeats are named LABEL~2, LABEL~3 ... (unique_names) so that names stay keys.
  for (size_t i = 0; i < kept.size(); ++i)
    m.names[i] = labels[kept[i]].empty() ? "p" + std::to_string(kept[i]) : labels[kept[i]];
  if (std::vector<std::string> unique = unique_names(m.names); unique != m.names) {
    std::string renamed;
    int count = 0;
    for (size_t i = 0; i < unique.size(); ++i)
      if (unique[i] != m.names[i] && ++count <= 4)
        renamed += (count > 1 ? ", " : "") + printable(m.names[i]) + " -> " + printable(unique[i]);
    file.warn("POINT:LABELS repeats labels; renamed " + std::to_string(count) +
              " point(s): " + renamed + (count > 4 ? ", ..." : ""));
    m.names = std::move(unique);
  }
  return m;
}

// The kept points' samples, frame by frame; a negative residual (or a non-finite value) is a gap.
void read_frames(const C3dFile& file, const C3dLayout& layout, const std::vector<int>& kept,
                 Motion& m) {
  const Codec& c = file.codec;
  for (int f = 0; f < m.frames; ++f) {
    const uint8_t* record = file.bytes + layout.data_start + size_t(f) * layout.stride;
    for (int q = 0; q < m.points; ++q) {
      const uint8_t* v = record + size_t(kept[q]) * 4 * layout.value_bytes;
      float* out = m.at(f, q);
      bool ok;
      if (layout.is_float) {
        for (int k = 0; k < 3; ++k) out[k] = c.f32(v + 4 * k);
        ok = !(c.f32(v + 12) < 0);
      } else {
        for (int k = 0; k < 3; ++k) out[k] = float(double(c.i16(v + 2 * k)) * layout.scale);
        ok = c.i16(v + 6) >= 0;  // high byte: camera mask, low byte: residual
      }
      ok = ok && std::isfinite(out[0]) && std::isfinite(out[1]) && std::isfinite(out[2]);
      if (!ok) {
        out[0] = out[1] = out[2] = 0.0f;
        m.set_valid(f, q, false);
      }
    }
  }
}

}  // namespace

Motion parse_c3d(std::string_view text, const std::string& name, const ReadOptions& options) {
  const auto* bytes = reinterpret_cast<const uint8_t*>(text.data());
  size_t param_start = 0;
  const C3dProcessor processor = check_header(bytes, text.size(), name, param_start);
  C3dFile file{bytes, text.size(), name, Codec{processor}, {}, {}};
  const C3dLayout layout = read_layout(file, param_start);
  const std::vector<std::string> labels = point_labels(file, layout.points);
  const std::vector<int> kept = kept_points(file, labels, layout.points, options);
  Motion m = empty_take(file, layout, labels, kept);
  read_frames(file, layout, kept, m);
  m.validate(name);
  return m;
}

Motion read_c3d(const std::string& path, const ReadOptions& options) {
  return parse_c3d(read_motion_file(path), path, options);
}

namespace {

// Builds the parameter section's records; the last record's next offset is patched to 0.
struct ParamWriter {
  const Codec& c;
  std::string out;
  size_t last_next = 0;

  void record(int id, const std::string& name, const std::string& body) {
    out += char(name.size());
    out += char(id);
    out += name;
    last_next = out.size();
    c.put_u16(out, uint16_t(2 + body.size()));  // counted from the offset word itself
    out += body;
  }
  void group(int id, const std::string& name) { record(-id, name, std::string(1, '\0')); }
  void param(int group, const std::string& name, int type, const std::vector<int>& dims,
             const std::string& data) {
    std::string body;
    body += char(type);
    body += char(dims.size());
    for (int d : dims) body += char(d);
    body += data;
    body += '\0';  // no description
    record(group, name, body);
  }
  void int16(int group, const std::string& name, int v) {
    std::string data;
    c.put_u16(data, uint16_t(v));
    param(group, name, 2, {}, data);
  }
  void float32(int group, const std::string& name, float v) {
    std::string data;
    c.put_f32(data, v);
    param(group, name, 4, {}, data);
  }
  void text(int group, const std::string& name, const std::string& s) {
    param(group, name, -1, {int(s.size())}, s);
  }
  // A char array [len, n]: `strings` padded with spaces to the longest.
  void strings(int group, const std::string& name, const std::vector<std::string>& strings) {
    size_t len = 1;
    for (const auto& s : strings) len = std::max(len, s.size());
    std::string data;
    for (const auto& s : strings) data += s + std::string(len - s.size(), ' ');
    param(group, name, -1, {int(len), int(strings.size())}, data);
  }
  std::string finish() {
    out[last_next] = out[last_next + 1] = 0;
    return out;
  }
};

// POINT:LABELS holds at most 255 entries (a dimension is one byte), and one record's next offset
// is int16, so long lists continue in LABELS2, LABELS3 ...
void write_label_chunks(ParamWriter& w, const std::string& key,
                        const std::vector<std::string>& all) {
  size_t len = 1;
  for (const auto& s : all) len = std::max(len, s.size());
  const size_t per = std::min<size_t>(255, 30000 / len);
  for (size_t start = 0, k = 1; start < all.size(); start += per, ++k) {
    std::vector<std::string> chunk(all.begin() + start,
                                   all.begin() + std::min(all.size(), start + per));
    w.strings(1, key + (k == 1 ? "" : std::to_string(k)), chunk);
  }
}

}  // namespace

std::string encode_c3d(const Motion& m, const C3dWriteOptions& options) {
  m.validate("C3D output");
  if (m.frames < 1 || m.frames > kC3dMaxFrames)
    throw_bad_argument("C3D output: " + std::to_string(m.frames) +
                       " frames; C3D holds 1 to 65535 (the header's frame numbers are 16-bit)");
  if (m.points < 1 || m.points > kC3dMaxPoints)
    throw_bad_argument("C3D output: " + std::to_string(m.points) +
                       " points; C3D holds 1 to 32767 (the point count is int16)");
  for (const auto& n : m.names)
    if (n.size() > 255)
      throw_bad_argument("C3D output: label '" + n.substr(0, 20) +
                         "...' is longer than 255 characters");

  float max_abs = 0.0f;
  for (int f = 0; f < m.frames; ++f)
    for (int p = 0; p < m.points; ++p)
      if (m.is_valid(f, p))
        for (int k = 0; k < 3; ++k) {
          const float v = m.at(f, p)[k];
          if (!std::isfinite(v) || std::abs(v) > 1e30f)
            throw_bad_argument("C3D output: point '" + m.names[p] + "' at frame " +
                               std::to_string(f) + " has coordinate " + number(v) +
                               ", expected a finite value below 1e30");
          max_abs = std::max(max_abs, std::abs(v));
        }
  float scale = -1.0f;  // float storage: a negative scale says so
  if (options.integer_storage) {
    scale = options.scale > 0 ? options.scale : (max_abs > 0 ? max_abs / 32000.0f : 1.0f);
    if (max_abs / scale > 32767.0f)
      throw_bad_argument("C3D output: coordinate " + number(max_abs) +
                         " does not fit 16-bit integers with scale " + number(scale) +
                         "; use a larger scale or float storage");
  }
  const Codec c{options.processor};
  const std::string unit = m.unit == Unit::Unknown ? "" : to_string(m.unit);

  auto parameters = [&](int data_start) {
    ParamWriter w{c, {}, 0};
    w.group(1, "POINT");
    w.int16(1, "USED", m.points);
    w.int16(1, "FRAMES", uint16_t(m.frames));  // read back as unsigned
    w.int16(1, "DATA_START", data_start);
    w.float32(1, "SCALE", scale);
    w.float32(1, "RATE", m.fps);
    if (!unit.empty()) w.text(1, "UNITS", unit);
    w.text(1, "X_SCREEN", "+X");
    w.text(1, "Y_SCREEN", m.up == UpAxis::Y ? "+Y" : "+Z");
    write_label_chunks(w, "LABELS", m.names);
    if (options.descriptions) write_label_chunks(w, "DESCRIPTIONS", m.names);
    w.group(2, "ANALOG");
    w.int16(2, "USED", 0);
    w.float32(2, "RATE", m.fps);
    std::string section = {1, char(kKey), 0, char(options.processor)};
    section += w.finish();
    const size_t blocks = (section.size() + kBlock - 1) / kBlock;
    if (blocks > 255)
      throw_bad_argument("C3D output: the parameters need " + std::to_string(blocks) +
                         " blocks, more than the 255 the section header can count");
    section[2] = char(blocks);
    section.resize(blocks * kBlock, '\0');
    return section;
  };
  std::string section = parameters(0);
  const int data_block = 2 + int(section.size() / kBlock);
  section = parameters(data_block);

  std::string out;
  out += char(2);  // the parameter section starts at block 2
  out += char(kKey);
  c.put_u16(out, uint16_t(m.points));
  c.put_u16(out, 0);  // analog values per frame
  c.put_u16(out, 1);  // first frame
  c.put_u16(out, uint16_t(m.frames));
  c.put_u16(out, 0);  // max interpolation gap
  c.put_f32(out, scale);
  c.put_u16(out, uint16_t(data_block));
  c.put_u16(out, 0);  // analog samples per frame
  c.put_f32(out, m.fps);
  out.resize(kBlock, '\0');
  out += section;

  out.reserve(out.size() + size_t(m.frames) * m.points * 4 * (options.integer_storage ? 2 : 4));
  for (int f = 0; f < m.frames; ++f)
    for (int p = 0; p < m.points; ++p) {
      const bool ok = m.is_valid(f, p);
      for (int k = 0; k < 4; ++k) {
        const float v = !ok ? (k == 3 ? -1.0f : 0.0f) : (k == 3 ? 0.0f : m.at(f, p)[k]);
        if (options.integer_storage)
          c.put_u16(out, uint16_t(int16_t(k == 3 ? v : std::lround(v / scale))));
        else
          c.put_f32(out, v);
      }
    }
  out.resize((out.size() + kBlock - 1) / kBlock * kBlock, '\0');
  return out;
}

void write_c3d(const std::string& path, const Motion& m, const C3dWriteOptions& options) {
  write_file_atomically(path, encode_c3d(m, options));
}

}  // namespace choreo
