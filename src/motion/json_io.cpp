// JSON reader and writer on nlohmann::json. Every shape check names the JSON path of the value
// it rejects ("frames[12]", "skeleton.offsets[3]") so a hand-edited file is quick to fix.
#include "motion/json_io.h"

#include <charconv>
#include <cmath>
#include <nlohmann/json.hpp>

#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/limits.h"

namespace choreo {

using nlohmann::json;

namespace {

constexpr const char* kFormatName = "choreo-motion";
constexpr int kFormatVersion = 1;
constexpr float kWebFps = 35.0f;     // the paper's capture rate (its web page's data)
constexpr float kDefaultFps = 30.0f;

// nlohmann stores numbers as double and prints the shortest text that reads back as the same
// double. Storing a float as the double nearest to the float's own shortest text keeps the
// file short ("0.1", not "0.10000000149011612") and reads back to the identical float: checked
// for 611 million float bit patterns (every 7th) when this was written; json_io_test keeps a
// random sample and the edge cases (subnormals, -0, FLT_MAX).
json float_number(float f) {
  if (!std::isfinite(f)) return nullptr;
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof(buf), f);
  double d = 0.0;
  std::from_chars(buf, r.ptr, d);
  return d;
}

std::string index_path(const std::string& path, size_t i) {
  return path + "[" + std::to_string(i) + "]";
}

class Reader {
 public:
  explicit Reader(const std::string& name) : name_(name) {}

  [[noreturn]] void fail(const std::string& path, const std::string& message) const {
    throw_bad_input(name_, path + " " + message);
  }
  [[noreturn]] void wrong_type(const std::string& path, const json& v, const char* expected) const {
    fail(path, std::string("is ") + article(v) + v.type_name() + ", expected " + expected);
  }

  const json& array(const json& v, const std::string& path) const {
    if (!v.is_array()) wrong_type(path, v, "an array");
    return v;
  }
  // A number, or NaN for null (how JSON spells a gap).
  float number_or_nan(const json& v, const std::string& path) const {
    if (v.is_null()) return std::nanf("");
    return number(v, path);
  }
  float any_number(const json& v, const std::string& path) const {  // infinite beyond float
    if (!v.is_number()) wrong_type(path, v, "a number");
    return v.get<float>();
  }
  // A number beyond a float's range (1e39) would become infinite, which the writer can only
  // write as null: refused here, so that every file read is one that writes back as it read.
  float number(const json& v, const std::string& path) const {
    const float f = any_number(v, path);
    if (!std::isfinite(f)) fail(path, "is " + v.dump() + ", beyond a 32-bit float's range");
    return f;
  }
  int integer(const json& v, const std::string& path) const {
    if (!v.is_number_integer()) wrong_type(path, v, "an integer");
    const auto i = v.get<int64_t>();
    if (i < INT32_MIN || i > INT32_MAX) fail(path, "is out of range");
    return int(i);
  }
  std::string string(const json& v, const std::string& path) const {
    if (!v.is_string()) wrong_type(path, v, "a string");
    return v.get<std::string>();
  }
  std::vector<int> integers(const json& v, const std::string& path) const {
    std::vector<int> out;
    for (size_t i = 0; i < array(v, path).size(); ++i) out.push_back(integer(v[i], index_path(path, i)));
    return out;
  }
  std::vector<std::string> strings(const json& v, const std::string& path) const {
    std::vector<std::string> out;
    for (size_t i = 0; i < array(v, path).size(); ++i) out.push_back(string(v[i], index_path(path, i)));
    return out;
  }
  // Runs `parse` and turns its errors (which know no file) into errors naming the file and `path`.
  template <typename F>
  auto wrap(const std::string& path, F&& parse) const {
    try {
      return parse();
    } catch (const std::exception& e) {
      fail(path, std::string("is invalid: ") + e.what());
    }
  }

  const std::string& name() const { return name_; }

 private:
  static const char* article(const json& v) {
    return v.is_array() || v.is_object() || v.is_null() ? "an " : "a ";
  }
  const std::string& name_;
};

// data[v][t] = [x, y, z]: the paper's web page. z is up; the values are centred and scaled.
Motion parse_web_layout(const json& data, const std::string& name, const ReadOptions& options) {
  Reader r(name);
  const size_t points = data.size();
  const size_t frames = points ? r.array(data[0], "[0]").size() : 0;
  // Every track's length before the allocation: [[1e6 nulls], [], [], ...] must not allocate
  // 1e6 frames × (number of tracks) samples only to fail at track [1].
  for (size_t v = 1; v < points; ++v)
    if (const json& track = r.array(data[v], index_path("", v)); track.size() != frames)
      r.fail(index_path("", v), "has " + std::to_string(track.size()) + " frames, expected " +
                                    std::to_string(frames) + " like [0]");
  check_motion_size(name, frames, points);
  Motion m(int(frames), int(points), options.fps > 0 ? options.fps : kWebFps);
  m.up = UpAxis::Z;
  m.unit = Unit::Unknown;
  for (size_t v = 0; v < points; ++v) {
    const std::string vpath = index_path("", v);
    const json& track = r.array(data[v], vpath);
    if (track.size() != frames)
      r.fail(vpath, "has " + std::to_string(track.size()) + " frames, expected " +
                        std::to_string(frames) + " like [0]");
    for (size_t t = 0; t < frames; ++t) {
      const json& sample = track[t];
      const std::string spath = index_path(vpath, t);
      if (sample.is_null()) {  // a gap
        m.set_valid(int(t), int(v), false);
        continue;
      }
      if (r.array(sample, spath).size() != 3)
        r.fail(spath, "has " + std::to_string(sample.size()) + " numbers, expected 3 (x, y, z)");
      float* out = m.at(int(t), int(v));
      for (size_t c = 0; c < 3; ++c) out[c] = r.number(sample[c], index_path(spath, c));
    }
  }
  return m;
}

Skeleton parse_skeleton(const json& j, int points, const Reader& r) {
  if (!j.is_object()) r.wrong_type("skeleton", j, "an object or null");
  Skeleton s;
  if (!j.contains("parents")) r.fail("skeleton", "has no \"parents\"");
  if (!j.contains("offsets")) r.fail("skeleton", "has no \"offsets\"");
  s.parents = r.integers(j["parents"], "skeleton.parents");
  if (int(s.parents.size()) != points)
    r.fail("skeleton.parents", "has " + std::to_string(s.parents.size()) + " entries, expected " +
                                   std::to_string(points) + " (one per point)");
  const json& offsets = r.array(j["offsets"], "skeleton.offsets");
  if (int(offsets.size()) != points)
    r.fail("skeleton.offsets", "has " + std::to_string(offsets.size()) + " entries, expected " +
                                   std::to_string(points) + " (one per point)");
  for (size_t i = 0; i < offsets.size(); ++i) {
    const std::string path = index_path("skeleton.offsets", i);
    if (r.array(offsets[i], path).size() != 3)
      r.fail(path, "has " + std::to_string(offsets[i].size()) + " numbers, expected 3 (x, y, z)");
    s.offsets.push_back({r.number(offsets[i][0], path + "[0]"), r.number(offsets[i][1], path + "[1]"),
                         r.number(offsets[i][2], path + "[2]")});
  }
  if (j.contains("channels") && !j["channels"].is_null()) {
    const json& channels = r.array(j["channels"], "skeleton.channels");
    if (!channels.empty() && int(channels.size()) != points)
      r.fail("skeleton.channels", "has " + std::to_string(channels.size()) + " entries, expected " +
                                      std::to_string(points) + " (one per point)");
    for (size_t i = 0; i < channels.size(); ++i) {
      const std::string path = index_path("skeleton.channels", i);
      const json& c = channels[i];
      if (!c.is_object()) r.wrong_type(path, c, "an object");
      JointChannels jc;
      if (c.contains("order")) jc.rotation_order = r.string(c["order"], path + ".order");
      if (c.contains("translation")) {
        if (!c["translation"].is_boolean()) r.wrong_type(path + ".translation", c["translation"], "true or false");
        jc.has_translation = c["translation"].get<bool>();
      }
      if (c.contains("names")) jc.names = r.strings(c["names"], path + ".names");
      s.channels.push_back(jc);
    }
  }
  return s;
}

}  // namespace

json motion_to_json(const Motion& motion) {
  json j;
  j["format"] = kFormatName;
  j["version"] = kFormatVersion;
  j["fps"] = float_number(motion.fps);
  j["up"] = to_string(motion.up);
  j["unit"] = to_string(motion.unit);
  j["names"] = motion.names;
  json edges = json::array();
  for (const Edge& e : motion.edges) edges.push_back({{"from", e.from}, {"to", e.to}});
  j["edges"] = std::move(edges);
  if (motion.skeleton) {
    const Skeleton& s = *motion.skeleton;
    json offsets = json::array();
    for (const Vec3& o : s.offsets) offsets.push_back({float_number(o[0]), float_number(o[1]), float_number(o[2])});
    json channels = json::array();
    for (const JointChannels& c : s.channels)
      channels.push_back({{"order", c.rotation_order}, {"translation", c.has_translation}, {"names", c.names}});
    j["skeleton"] = {{"parents", s.parents}, {"offsets", std::move(offsets)}, {"channels", std::move(channels)}};
  } else {
    j["skeleton"] = nullptr;
  }
  json frames = json::array();
  const size_t per_frame = size_t(motion.points) * 3;
  for (int f = 0; f < motion.frames; ++f) {
    json row = json::array();
    row.get_ref<json::array_t&>().reserve(per_frame);
    const float* p = motion.at(f, 0);
    for (size_t i = 0; i < per_frame; ++i) row.push_back(float_number(p[i]));
    frames.push_back(std::move(row));
  }
  j["frames"] = std::move(frames);
  if (motion.has_mask()) {
    json valid = json::array();
    for (int f = 0; f < motion.frames; ++f) {
      json row = json::array();
      for (int p = 0; p < motion.points; ++p) row.push_back(motion.is_valid(f, p) ? 1 : 0);
      valid.push_back(std::move(row));
    }
    j["valid"] = std::move(valid);
  } else {
    j["valid"] = nullptr;
  }
  return j;
}

Motion motion_from_json(const json& j, const std::string& name) {
  Reader r(name);
  if (!j.is_object()) throw_bad_input(name, std::string("expected a JSON object or array, got ") + j.type_name());
  if (!j.contains("format"))
    throw_bad_input(name, "the object has no \"format\": \"choreo-motion\" (nor is it a bare "
                          "[point][frame][xyz] array)");
  const std::string format = r.string(j["format"], "format");
  if (format != kFormatName) r.fail("format", "is '" + format + "', expected '" + kFormatName + "'");
  if (!j.contains("version")) throw_bad_input(name, "the object has no \"version\"");
  const int version = r.integer(j["version"], "version");
  if (version != kFormatVersion)
    r.fail("version", "is " + std::to_string(version) + ", expected " + std::to_string(kFormatVersion) +
                          " (written by a newer choreo?)");
  if (!j.contains("frames")) throw_bad_input(name, "the object has no \"frames\"");
  const json& frames = r.array(j["frames"], "frames");

  Motion m;
  m.fps = kDefaultFps;
  if (j.contains("fps")) m.fps = r.any_number(j["fps"], "fps");  // checked below
  // A rate beyond float's range reads as inf, which the writer cannot put back (JSON has no inf).
  if (!(m.fps > 0 && std::isfinite(m.fps)))
    r.fail("fps", "must be positive and below 3.4e38, got " + j["fps"].dump());
  if (j.contains("up")) {
    const std::string up = r.string(j["up"], "up");
    m.up = r.wrap("up", [&] { return parse_up_axis(up); });
  }
  if (j.contains("unit")) {
    const std::string unit = r.string(j["unit"], "unit");
    m.unit = r.wrap("unit", [&] { return parse_unit(unit); });
  }

  bool named = j.contains("names") && !j["names"].is_null();
  if (named) {
    m.names = r.strings(j["names"], "names");
    m.points = int(m.names.size());
  } else if (!frames.empty()) {
    const size_t n = r.array(frames[0], "frames[0]").size();
    if (n % 3) r.fail("frames[0]", "has " + std::to_string(n) + " numbers, not a multiple of 3 (x, y, z)");
    m.points = int(n / 3);
  }
  m.frames = int(frames.size());
  if (!named)
    for (int i = 0; i < m.points; ++i) m.names.push_back("p" + std::to_string(i));

  const size_t per_frame = size_t(m.points) * 3;
  // Every row's length before the allocation: 1e5 names and 1e5 empty rows must not allocate
  // 1e10 samples only to fail at frames[0].
  auto checked_row = [&](size_t f) -> const json& {
    const std::string path = index_path("frames", f);
    const json& row = r.array(frames[f], path);
    if (row.size() != per_frame)
      r.fail(path, "has " + std::to_string(row.size()) + " numbers, expected " + std::to_string(per_frame) +
                       " (" + std::to_string(m.points) + " points × 3)");
    return row;
  };
  for (size_t f = 0; f < frames.size(); ++f) checked_row(f);
  check_motion_size(name, uint64_t(m.frames), uint64_t(m.points));
  m.positions.resize(per_frame * m.frames);
  std::vector<size_t> gaps;  // sample indices whose coordinates were null
  for (size_t f = 0; f < frames.size(); ++f) {
    const std::string path = index_path("frames", f);
    const json& row = checked_row(f);
    float* out = m.positions.data() + f * per_frame;  // rows of no points: no element to index
    for (size_t i = 0; i < per_frame; ++i) {
      out[i] = r.number_or_nan(row[i], index_path(path, i));
      if (std::isnan(out[i])) gaps.push_back(f * m.points + i / 3);
    }
  }

  if (j.contains("valid") && !j["valid"].is_null()) {
    const json& valid = r.array(j["valid"], "valid");
    if (valid.size() != frames.size())
      r.fail("valid", "has " + std::to_string(valid.size()) + " rows, expected " +
                          std::to_string(frames.size()) + " (one per frame)");
    m.valid.resize(size_t(m.frames) * m.points);
    for (size_t f = 0; f < valid.size(); ++f) {
      const std::string path = index_path("valid", f);
      const json& row = r.array(valid[f], path);
      if (int(row.size()) != m.points)
        r.fail(path, "has " + std::to_string(row.size()) + " entries, expected " + std::to_string(m.points) +
                         " (one per point)");
      for (size_t p = 0; p < row.size(); ++p) {
        const json& v = row[p];
        if (!(v.is_boolean() || v == 0 || v == 1)) r.wrong_type(index_path(path, p), v, "0 or 1");
        m.valid[f * m.points + p] = (v.is_boolean() ? v.get<bool>() : v == 1) ? 1 : 0;
      }
    }
  }
  for (size_t s : gaps) {
    std::fill_n(&m.positions[s * 3], 3, 0.0f);
    m.set_valid(int(s / m.points), int(s % m.points), false);
  }

  if (j.contains("edges") && !j["edges"].is_null()) {
    const json& edges = r.array(j["edges"], "edges");
    for (size_t i = 0; i < edges.size(); ++i) {
      const std::string path = index_path("edges", i);
      const json& e = edges[i];
      if (!e.is_object() || !e.contains("from") || !e.contains("to"))
        r.fail(path, "must be an object {\"from\": [..], \"to\": [..]}");
      Edge edge{r.integers(e["from"], path + ".from"), r.integers(e["to"], path + ".to")};
      for (const auto* group : {&edge.from, &edge.to})
        for (int p : *group)
          if (p < 0 || p >= m.points)
            r.fail(path, "refers to point " + std::to_string(p) + ", expected 0.." + std::to_string(m.points - 1));
      m.edges.push_back(std::move(edge));
    }
  }
  if (j.contains("skeleton") && !j["skeleton"].is_null()) m.skeleton = parse_skeleton(j["skeleton"], m.points, r);
  m.validate(name);
  return m;
}

Motion parse_json_motion(std::string_view text, const std::string& name, const ReadOptions& options) {
  json j;
  try {
    check_json_depth(text, name);
    j = json::parse(text.begin(), text.end());
  } catch (const json::parse_error& e) {
    // e.what() is "[json.exception.parse_error.101] parse error at line 1, column 7: ...".
    std::string what = e.what();
    if (auto close = what.find("] "); what.rfind("[json.exception", 0) == 0 && close != std::string::npos)
      what = what.substr(close + 2);
    throw_at_byte(name, e.byte, "invalid JSON: " + what);
  } catch (const json::out_of_range& e) {
    // A number too large for a double ("1e30077", found by fuzz/fuzz_json.cpp) is reported as
    // out_of_range.406, not as a parse error, and carries no byte offset.
    std::string what = e.what();
    if (auto close = what.find("] "); close != std::string::npos) what = what.substr(close + 2);
    throw_bad_input(name, "invalid JSON: " + what);
  }
  if (j.is_array()) return parse_web_layout(j, name, options);
  Motion m = motion_from_json(j, name);
  if (options.fps > 0 && !j.contains("fps")) m.fps = options.fps;  // the file's own rate wins
  return m;
}

Motion read_json(const std::string& path, const ReadOptions& options) {
  return parse_json_motion(read_motion_file(path), path, options);
}

std::string encode_json(const Motion& motion) {
  // Names from old BVH/C3D files may be Latin-1: write U+FFFD rather than fail the whole file.
  return motion_to_json(motion).dump(-1, ' ', false, json::error_handler_t::replace) + "\n";
}

void write_json(const std::string& path, const Motion& motion) {
  write_file_atomically(path, encode_json(motion));
}

}  // namespace choreo
