#include "motion/motion.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cstdlib>
#include <unordered_map>
#include <unordered_set>

#include "motion/error.h"

namespace choreo {

Motion::Motion(int frames_, int points_, float fps_)
    : frames(frames_), points(points_), fps(fps_),
      positions(size_t(frames_) * points_ * 3, 0.0f) {
  names.reserve(points_);
  for (int i = 0; i < points_; ++i) names.push_back("p" + std::to_string(i));
}

void Motion::set_valid(int frame, int point, bool ok) {
  if (valid.empty()) {
    if (ok) return;
    valid.assign(size_t(frames) * points, 1);
  }
  valid[size_t(frame) * points + point] = ok ? 1 : 0;
}

size_t Motion::missing_samples() const {
  return size_t(std::count(valid.begin(), valid.end(), uint8_t(0)));
}

int Motion::point_index(const std::string& name) const {
  for (int i = 0; i < int(names.size()); ++i)
    if (names[i] == name) return i;
  return -1;
}

Motion Motion::slice(int begin, int end) const {
  if (begin < 0 || end > frames || begin > end)
    throw_bad_argument("frame range [" + std::to_string(begin) + ", " + std::to_string(end) +
                       ") is outside the take's " + std::to_string(frames) + " frames");
  Motion out = *this;
  out.frames = end - begin;
  const size_t stride = size_t(points) * 3;
  out.positions.assign(positions.begin() + begin * stride, positions.begin() + end * stride);
  if (!valid.empty())
    out.valid.assign(valid.begin() + size_t(begin) * points, valid.begin() + size_t(end) * points);
  return out;
}

Motion Motion::select_points(const std::vector<int>& indices) const {
  std::unordered_map<int, int> new_index;
  for (int i = 0; i < int(indices.size()); ++i) {
    if (indices[i] < 0 || indices[i] >= points)
      throw_bad_argument("point index " + std::to_string(indices[i]) + " is out of range");
    new_index[indices[i]] = i;
  }
  Motion out;
  out.frames = frames;
  out.points = int(indices.size());
  out.fps = fps;
  out.up = up;
  out.unit = unit;
  out.up_known = up_known;
  out.skipped_model_outputs = skipped_model_outputs;
  out.positions.resize(size_t(frames) * out.points * 3);
  for (int f = 0; f < frames; ++f)
    for (int i = 0; i < out.points; ++i) std::copy_n(at(f, indices[i]), 3, out.at(f, i));
  for (int idx : indices) out.names.push_back(names[idx]);
  if (!valid.empty()) {
    out.valid.resize(size_t(frames) * out.points);
    for (int f = 0; f < frames; ++f)
      for (int i = 0; i < out.points; ++i)
        out.valid[size_t(f) * out.points + i] = valid[size_t(f) * points + indices[i]];
  }
  if (skeleton) {
    bool closed = true;
    Skeleton s;
    for (int idx : indices) {
      int parent = skeleton->parents[idx];
      if (parent >= 0 && !new_index.count(parent)) closed = false;
      s.parents.push_back(parent < 0 ? -1 : (new_index.count(parent) ? new_index[parent] : -1));
      s.offsets.push_back(skeleton->offsets[idx]);
      if (!skeleton->channels.empty()) s.channels.push_back(skeleton->channels[idx]);
    }
    if (closed) out.skeleton = s;
  }
  for (const Edge& e : edges) {
    Edge ne;
    bool ok = true;
    for (int i : e.from) ok = ok && new_index.count(i), ne.from.push_back(ok ? new_index[i] : 0);
    for (int i : e.to) ok = ok && new_index.count(i), ne.to.push_back(ok ? new_index[i] : 0);
    if (ok) out.edges.push_back(ne);
  }
  return out;
}

void Motion::validate(const std::string& what) const {
  auto fail = [&](const std::string& m) { throw_bad_input(what, m); };
  if (frames < 0 || points < 0) fail("negative frame or point count");
  if (positions.size() != size_t(frames) * points * 3)
    fail("holds " + std::to_string(positions.size()) + " values, expected frames*points*3 = " +
         std::to_string(size_t(frames) * points * 3));
  if (int(names.size()) != points)
    fail(std::to_string(names.size()) + " point names for " + std::to_string(points) + " points");
  if (!valid.empty() && valid.size() != size_t(frames) * points) fail("mask has the wrong size");
  if (!(fps > 0)) fail("frame rate must be positive, got " + std::to_string(fps));
  if (skeleton) {
    if (int(skeleton->parents.size()) != points || int(skeleton->offsets.size()) != points)
      fail("skeleton size does not match the point count");
    for (int i = 0; i < points; ++i)
      if (skeleton->parents[i] >= i) fail("skeleton parent of point " + std::to_string(i) +
                                          " must come before it");
  }
  for (const Edge& e : edges)
    for (const auto* g : {&e.from, &e.to}) {
      if (g->empty()) fail("an edge has an empty group");
      for (int i : *g)
        if (i < 0 || i >= points) fail("an edge refers to point " + std::to_string(i));
    }
}

const char* to_string(UpAxis up) { return up == UpAxis::Y ? "y" : "z"; }

const char* to_string(Unit unit) {
  switch (unit) {
    case Unit::Millimetre: return "mm";
    case Unit::Centimetre: return "cm";
    case Unit::Metre: return "m";
    default: return "unknown";
  }
}

static std::string lower(std::string s) {
  for (auto& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

UpAxis parse_up_axis(const std::string& text) {
  std::string t = lower(text);
  if (t == "y") return UpAxis::Y;
  if (t == "z") return UpAxis::Z;
  throw_bad_argument("up axis must be 'y' or 'z', got '" + text + "'");
}

Unit parse_unit(const std::string& text) {
  std::string t = lower(text);
  if (t == "mm" || t == "millimetre" || t == "millimeter") return Unit::Millimetre;
  if (t == "cm" || t == "centimetre" || t == "centimeter") return Unit::Centimetre;
  if (t == "m" || t == "metre" || t == "meter") return Unit::Metre;
  if (t == "unknown" || t.empty()) return Unit::Unknown;
  throw_bad_argument("unit must be mm, cm, m or unknown, got '" + text + "'");
}

std::vector<std::string> unique_names(const std::vector<std::string>& names) {
  std::unordered_set<std::string> taken(names.begin(), names.end());
  if (taken.size() == names.size()) return names;
  std::vector<std::string> out;
  out.reserve(names.size());
  std::unordered_map<std::string, int> next;  // name -> the number its next repeat tries
  for (const std::string& name : names) {
    auto [it, first] = next.try_emplace(name, 2);
    if (first) {
      out.push_back(name);
      continue;
    }
    std::string candidate;
    do candidate = name + "~" + std::to_string(it->second++);
    while (taken.count(candidate));
    taken.insert(candidate);
    out.push_back(std::move(candidate));
  }
  return out;
}

double as_written(float value) {
  char text[32];
  const auto end = std::to_chars(text, text + sizeof text - 1, value).ptr;  // shortest round trip
  *end = '\0';
  return std::strtod(text, nullptr);
}

double millimetres_per_unit(Unit unit) {
  switch (unit) {
    case Unit::Millimetre: return 1.0;
    case Unit::Centimetre: return 10.0;
    case Unit::Metre: return 1000.0;
    default: return 0.0;
  }
}

namespace {
bool default_names(const std::vector<std::string>& names) {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] != "p" + std::to_string(i)) return false;
  return true;
}
}  // namespace

void require_same_points(const Motion& take, int points, const std::vector<std::string>& names,
                         const std::string& what, const std::string& other) {
  if (take.points != points)
    throw_bad_argument(what + " has " + std::to_string(take.points) + " points, " + other +
                       " has " + std::to_string(points));
  if (default_names(take.names) || default_names(names)) return;
  for (int p = 0; p < points && p < int(names.size()); ++p)
    if (take.names[p] != names[p])
      throw_bad_argument(what + ": point " + std::to_string(p) + " is '" + take.names[p] + "', " +
                         other + "'s is '" + names[p] + "'");
}

}  // namespace choreo
