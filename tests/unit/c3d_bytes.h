// A C3D file written byte by byte (Intel, float storage) for the quirks that other writers
// produce and encode_c3d never does: a parameter section longer than its declared block count,
// repeated labels, model outputs listed in POINT:ANGLES, odd float rates. Shared by the unit
// and CLI tests.
#pragma once

#include <algorithm>
#include <cstdint>
#include <cstring>
#include <string>
#include <utility>
#include <vector>

namespace choreo::test {

struct C3dBytes {
  std::vector<std::string> labels = {"A", "B"};
  int frames = 4;
  float rate = 50.0f;
  // Further char-array parameters of the POINT group, e.g. {"ANGLES", {"LHipAngles"}}.
  std::vector<std::pair<std::string, std::vector<std::string>>> point_strings;
  // Parameter blocks the section says it has (byte 2 of its first block); 0: as many as it
  // fills. Blocks left empty between the parameters and the data.
  int declared_blocks = 0;
  int empty_blocks = 0;
  // Samples written as gaps (residual -1): {frame, point}.
  std::vector<std::pair<int, int>> gaps;

  // Point p at frame f is (100 p + f, 10 p, 1000 + p).
  static float x(int f, int p) { return float(100 * p + f); }

  std::string build() const {
    std::string params = parameters(0);
    const int filled = int((params.size() + 4 + 511) / 512);
    const int data_block = 2 + filled + empty_blocks;
    params = parameters(data_block);
    std::string section = {1, 0x50, char(declared_blocks ? declared_blocks : filled), 84};
    section += params;
    section.resize(size_t(filled + empty_blocks) * 512, '\0');

    std::string header;
    header += char(2);
    header += char(0x50);
    u16(header, uint16_t(labels.size()));
    u16(header, 0);  // analog values per frame
    u16(header, 1);  // first frame
    u16(header, uint16_t(frames));
    u16(header, 0);
    f32(header, -1.0f);  // float storage
    u16(header, uint16_t(data_block));
    u16(header, 0);
    f32(header, rate);
    header.resize(512, '\0');

    std::string data;
    for (int f = 0; f < frames; ++f)
      for (int p = 0; p < int(labels.size()); ++p) {
        const bool gap = std::find(gaps.begin(), gaps.end(), std::make_pair(f, p)) != gaps.end();
        f32(data, gap ? 0.0f : x(f, p));
        f32(data, gap ? 0.0f : float(10 * p));
        f32(data, gap ? 0.0f : float(1000 + p));
        f32(data, gap ? -1.0f : 0.0f);
      }
    data.resize((data.size() + 511) / 512 * 512, '\0');
    return header + section + data;
  }

 private:
  static void u16(std::string& out, uint16_t v) {
    out += char(v & 0xff);
    out += char(v >> 8);
  }
  static void f32(std::string& out, float v) {
    uint32_t bits;
    std::memcpy(&bits, &v, 4);
    for (int k = 0; k < 4; ++k) out += char(bits >> (8 * k) & 0xff);
  }
  // One record: name length, group id (negative: a group), name, next-record offset, body.
  static void record(std::string& out, int id, const std::string& name, const std::string& body) {
    out += char(name.size());
    out += char(id);
    out += name;
    u16(out, uint16_t(2 + body.size()));
    out += body;
  }
  static void int16_param(std::string& out, const std::string& name, int v) {
    std::string body = {2, 0};  // int16, a scalar
    u16(body, uint16_t(v));
    record(out, 1, name, body + '\0');
  }
  static void float_param(std::string& out, const std::string& name, float v) {
    std::string body = {4, 0};
    f32(body, v);
    record(out, 1, name, body + '\0');
  }
  static void strings_param(std::string& out, const std::string& name,
                            const std::vector<std::string>& list) {
    size_t len = 1;
    for (const auto& s : list) len = std::max(len, s.size());
    std::string body = {char(-1), 2, char(len), char(list.size())};
    for (const auto& s : list) body += s + std::string(len - s.size(), ' ');
    record(out, 1, name, body + '\0');
  }
  std::string parameters(int data_block) const {
    std::string out;
    record(out, -1, "POINT", std::string(1, '\0'));
    int16_param(out, "USED", int(labels.size()));
    int16_param(out, "FRAMES", frames);
    int16_param(out, "DATA_START", data_block);
    float_param(out, "SCALE", -1.0f);
    float_param(out, "RATE", rate);
    strings_param(out, "LABELS", labels);
    for (const auto& [name, list] : point_strings) strings_param(out, name, list);
    return out;
  }
};

}  // namespace choreo::test
