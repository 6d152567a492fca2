#include "preprocess/pipeline.h"

#include <algorithm>
#include <cmath>
#include <nlohmann/json.hpp>

#include "motion/error.h"
#include "preprocess/axes.h"
#include "preprocess/facing.h"
#include "preprocess/gaps.h"

namespace choreo {

namespace {

const char* kWhat = "pipeline state";

// Fill, centre and turn one take (everything but the scaling); fills `transforms`.
Motion canonical_place(const PipelineState& st, const Motion& take, const std::string& what,
                       std::vector<FrameTransform>* transforms) {
  if (take.points != st.points)
    throw_bad_input(what, "has " + std::to_string(take.points) + " points, the pipeline expects " +
                              std::to_string(st.points));
  if (take.up != st.up)
    throw_bad_input(what, std::string("is ") + to_string(take.up) + "-up, the pipeline expects " +
                              to_string(st.up) + "-up (convert it first)");
  if (take.unit != st.unit && take.unit != Unit::Unknown && st.unit != Unit::Unknown)
    throw_bad_input(what, std::string("is in ") + to_string(take.unit) + ", the pipeline expects " +
                              to_string(st.unit) + " (convert it first)");
  Motion m = take;
  if (st.options.fill_gaps) fill_gaps(m, GapFill::Linear);
  // Static points stay out of the centre and the scale: masked here, zeroed by the caller.
  for (int p : st.static_points)
    for (int f = 0; f < m.frames; ++f) m.set_valid(f, p, false);
  std::vector<FrameTransform> t(m.frames);
  if (st.options.center) t = center_frames(m);
  if (st.options.remove_orientation) {
    if (st.facing_left.empty() || st.facing_left.size() != st.facing_right.size())
      throw_bad_input(what, "cannot remove orientation: the pipeline has no left/right points");
    const std::vector<float> yaws = facing_yaws(m, st.facing_left, st.facing_right);
    rotate_frames(m, yaws);
    for (int f = 0; f < m.frames; ++f) t[f].yaw = yaws[f];
  }
  if (transforms) *transforms = std::move(t);
  return m;
}

NormalizeFit fit_of(const PipelineState& st) { return NormalizeFit{st.scale, st.shift}; }

// A point is static when it stays within a millionth of the data's extent of one position over
// every frame of at least 90% of the takes (all of them when there are fewer than 10). Bandai-
// Namco's `joint_Root` sits at the origin in 170 of its 174 takes while the dancer travels 4 m,
// and follows the hips along the floor in the other 4: left in, it stretched the unit cube to
// 13.5 m and cost the pose autoencoder most of its precision. In the takes where such a point
// moves it is left out all the same, and put back at its usual place on output.
void find_static_points(const std::vector<Motion>& takes, PipelineState& st) {
  float lo = INFINITY, hi = -INFINITY;
  for (const Motion& m : takes)
    for (float v : m.positions) lo = std::min(lo, v), hi = std::max(hi, v);
  if (!(hi > lo)) return;
  const float tolerance = 1e-6f * (hi - lo);
  const size_t needed = takes.size() < 10 ? takes.size() : (takes.size() * 9 + 9) / 10;
  for (int p = 0; p < st.points; ++p) {
    std::vector<Vec3> rests;  // where the point rests in each take where it does not move
    for (const Motion& m : takes) {
      if (m.frames == 0 || !m.is_valid(0, p)) continue;
      const float* ref = m.at(0, p);
      bool still = true;
      for (int f = 1; still && f < m.frames; ++f) {
        const float* v = m.at(f, p);
        still = m.is_valid(f, p) && std::fabs(v[0] - ref[0]) <= tolerance &&
                std::fabs(v[1] - ref[1]) <= tolerance && std::fabs(v[2] - ref[2]) <= tolerance;
      }
      if (still) rests.push_back({ref[0], ref[1], ref[2]});
    }
    if (rests.size() < needed || rests.empty()) continue;
    // ... and it rests in the same place in those takes.
    const Vec3 ref = rests[0];
    size_t same = 0;
    for (const Vec3& r : rests)
      same += std::fabs(r[0] - ref[0]) <= tolerance && std::fabs(r[1] - ref[1]) <= tolerance &&
              std::fabs(r[2] - ref[2]) <= tolerance;
    if (same < needed) continue;
    st.static_points.push_back(p);
    st.static_positions.push_back(ref);
  }
  // A take where (almost) nothing moves is not one to learn from, but it is not an error either.
  if (st.points - int(st.static_points.size()) < 2) st.static_points.clear(), st.static_positions.clear();
}

template <typename T>
T get_key(const nlohmann::json& j, const std::string& key, const std::string& path) {
  if (!j.is_object() || !j.contains(key)) throw_bad_input(kWhat, "missing key '" + path + "'");
  const nlohmann::json& v = j[key];
  bool ok;
  const char* expected;
  if constexpr (std::is_same_v<T, bool>)
    ok = v.is_boolean(), expected = "a boolean";
  else if constexpr (std::is_integral_v<T>)
    ok = v.is_number_integer(), expected = "an integer";
  else if constexpr (std::is_floating_point_v<T>)
    ok = v.is_number(), expected = "a number";
  else if constexpr (std::is_same_v<T, std::string>)
    ok = v.is_string(), expected = "a string";
  else if constexpr (std::is_same_v<T, std::vector<int>>)
    ok = v.is_array(), expected = "an array of integers";
  else
    ok = v.is_array(), expected = "an array of numbers";
  if (ok) {
    try {
      return v.get<T>();
    } catch (const nlohmann::json::exception&) {
    }
  }
  throw_bad_input(kWhat, "key '" + path + "' must be " + expected + ", got " + v.dump());
}

}  // namespace

PipelineState fit_pipeline(const std::vector<Motion>& takes, const PipelineOptions& options) {
  if (takes.empty()) throw_bad_argument("fit_pipeline: no training takes given");
  PipelineState st;
  st.options = options;
  st.up = takes[0].up;
  st.unit = takes[0].unit;
  st.points = takes[0].points;
  for (size_t i = 1; i < takes.size(); ++i) {
    const std::string what = "training take " + std::to_string(i);
    if (takes[i].names != takes[0].names)
      throw_bad_input(what, "has different points from training take 0 (" +
                                std::to_string(takes[i].points) + " vs " +
                                std::to_string(takes[0].points) + " points, or other names)");
    if (takes[i].up != st.up || takes[i].unit != st.unit)
      throw_bad_input(what, std::string("is ") + to_string(takes[i].up) + "-up in " +
                                to_string(takes[i].unit) + ", training take 0 is " +
                                to_string(st.up) + "-up in " + to_string(st.unit) +
                                " (convert them to one convention)");
  }
  find_static_points(takes, st);
  const FacingGroups groups = options.remove_orientation
                                  ? require_facing_groups(takes[0], "training take 0")
                                  : find_facing_groups(takes[0]);
  st.facing_left = groups.left;
  st.facing_right = groups.right;
  if (options.normalize) {
    std::vector<Motion> placed;
    placed.reserve(takes.size());
    for (size_t i = 0; i < takes.size(); ++i)
      placed.push_back(
          canonical_place(st, takes[i], "training take " + std::to_string(i), nullptr));
    const NormalizeFit fit = fit_unit_cube(placed, /*keep_horizontal_origin=*/options.center);
    st.scale = fit.scale;
    st.shift = fit.shift;
  }
  return st;
}

Prepared apply_pipeline(const PipelineState& state, const Motion& take) {
  Prepared out;
  Motion m = canonical_place(state, take, "take", &out.transforms);
  fit_of(state).apply(m.positions.data(), m.positions.size() / 3);
  for (int p : state.static_points)
    for (int f = 0; f < m.frames; ++f) std::fill_n(m.at(f, p), 3, 0.0f);
  out.frames = m.frames;
  out.dims = m.points * 3;
  out.data = std::move(m.positions);
  return out;
}

Motion invert_pipeline(const PipelineState& state, const float* data, int frames,
                       const std::vector<FrameTransform>* transforms, const Motion& like) {
  if (like.points != state.points)
    throw_bad_argument("invert_pipeline: the template motion has " + std::to_string(like.points) +
                       " points, the pipeline expects " + std::to_string(state.points));
  Motion out = like;
  out.frames = frames;
  out.valid.clear();
  out.up = state.up;
  out.unit = state.unit;
  out.positions.assign(data, data + size_t(frames) * state.points * 3);
  fit_of(state).invert(out.positions.data(), out.positions.size() / 3);
  if (transforms) place_frames(out.positions.data(), frames, state.points, state.up, *transforms);
  for (size_t i = 0; i < state.static_points.size(); ++i)
    for (int f = 0; f < frames; ++f)
      std::copy_n(state.static_positions[i].data(), 3, out.at(f, state.static_points[i]));
  return out;
}

nlohmann::json PipelineState::to_json() const {
  return {{"options",
           {{"center", options.center},
            {"remove_orientation", options.remove_orientation},
            {"normalize", options.normalize},
            {"fill_gaps", options.fill_gaps}}},
          {"up", to_string(up)},
          {"unit", to_string(unit)},
          {"points", points},
          {"scale", scale},
          {"shift", {shift[0], shift[1], shift[2]}},
          {"facing_left", facing_left},
          {"facing_right", facing_right},
          {"static_points", static_points},
          {"static_positions", static_positions}};
}

PipelineState PipelineState::from_json(const nlohmann::json& j) {
  PipelineState st;
  if (!j.is_object() || !j.contains("options")) throw_bad_input(kWhat, "missing key 'options'");
  const nlohmann::json& o = j["options"];
  if (!o.is_object()) throw_bad_input(kWhat, "key 'options' must be an object, got " + o.dump());
  st.options.center = get_key<bool>(o, "center", "options.center");
  st.options.remove_orientation =
      get_key<bool>(o, "remove_orientation", "options.remove_orientation");
  st.options.normalize = get_key<bool>(o, "normalize", "options.normalize");
  st.options.fill_gaps = get_key<bool>(o, "fill_gaps", "options.fill_gaps");
  const std::string up = get_key<std::string>(j, "up", "up");
  if (up != "y" && up != "z")
    throw_bad_input(kWhat, "key 'up' must be \"y\" or \"z\", got \"" + up + "\"");
  st.up = parse_up_axis(up);
  const std::string unit = get_key<std::string>(j, "unit", "unit");
  try {
    st.unit = parse_unit(unit);
  } catch (const Error&) {
    throw_bad_input(kWhat, "key 'unit' must be mm, cm, m or unknown, got \"" + unit + "\"");
  }
  st.points = get_key<int>(j, "points", "points");
  if (st.points <= 0)
    throw_bad_input(kWhat, "key 'points' must be positive, got " + std::to_string(st.points));
  st.scale = get_key<double>(j, "scale", "scale");
  if (!(st.scale > 0) || !std::isfinite(st.scale))
    throw_bad_input(kWhat, "key 'scale' must be a positive number, got " + j["scale"].dump());
  const auto shift = get_key<std::vector<float>>(j, "shift", "shift");
  if (shift.size() != 3)
    throw_bad_input(kWhat, "key 'shift' must hold 3 numbers, got " + std::to_string(shift.size()));
  st.shift = {shift[0], shift[1], shift[2]};
  st.facing_left = get_key<std::vector<int>>(j, "facing_left", "facing_left");
  st.facing_right = get_key<std::vector<int>>(j, "facing_right", "facing_right");
  if (st.facing_left.size() != st.facing_right.size())
    throw_bad_input(kWhat, "keys 'facing_left' and 'facing_right' must have the same length");
  for (const auto* side : {&st.facing_left, &st.facing_right})
    for (int i : *side)
      if (i < 0 || i >= st.points)
        throw_bad_input(kWhat, std::string("key '") +
                                   (side == &st.facing_left ? "facing_left" : "facing_right") +
                                   "' refers to point " + std::to_string(i) + " of " +
                                   std::to_string(st.points));
  // Optional: model files written before static points were recognised have none.
  if (j.contains("static_points")) {
    st.static_points = get_key<std::vector<int>>(j, "static_points", "static_points");
    const auto positions = j.value("static_positions", nlohmann::json::array());
    if (!positions.is_array() || positions.size() != st.static_points.size())
      throw_bad_input(kWhat, "key 'static_positions' must hold one xyz per static point");
    for (size_t i = 0; i < positions.size(); ++i) {
      if (st.static_points[i] < 0 || st.static_points[i] >= st.points)
        throw_bad_input(kWhat, "key 'static_points' refers to point " +
                                   std::to_string(st.static_points[i]));
      if (!positions[i].is_array() || positions[i].size() != 3 || !positions[i][0].is_number())
        throw_bad_input(kWhat, "static_positions[" + std::to_string(i) + "] must be 3 numbers");
      st.static_positions.push_back(positions[i].get<Vec3>());
    }
  }
  return st;
}

namespace {

// The point's horizontal canonical coordinates in one frame (0, 0 for the centre).
std::array<float, 2> horizontal_of(const float* frame, int point, const std::array<int, 2>& axes) {
  if (point < 0 || !frame) return {0.0f, 0.0f};
  return {frame[3 * point + axes[0]], frame[3 * point + axes[1]]};
}

}  // namespace

std::vector<float> travel_steps(const PipelineState& state,
                                const std::vector<FrameTransform>& transforms,
                                const float* frames, int point) {
  const int count = int(transforms.size());
  const std::array<int, 2> axes = horizontal_axes(state.up);
  const size_t D = size_t(state.points) * 3;
  std::vector<float> steps(size_t(count) * 2, 0.0f);
  const float scale = float(state.scale);
  for (int t = 1; t < count; ++t) {
    const auto a = horizontal_of(frames + (t - 1) * D, point, axes);
    const auto b = horizontal_of(frames + t * D, point, axes);
    steps[size_t(t) * 2] = (transforms[t].h0 - transforms[t - 1].h0) * scale + (b[0] - a[0]);
    steps[size_t(t) * 2 + 1] = (transforms[t].h1 - transforms[t - 1].h1) * scale + (b[1] - a[1]);
  }
  if (count > 1) steps[0] = steps[2], steps[1] = steps[3];
  return steps;
}

TravelWalk::TravelWalk(const PipelineState& state, const FrameTransform& from,
                       const float* from_frame, int point)
    : points_(state.points),
      point_(point),
      axes_(horizontal_axes(state.up)),
      scale_(state.scale != 0 ? float(state.scale) : 1.0f),
      yaw_(from.yaw) {
  const auto q = horizontal_of(from_frame, point_, axes_);
  at_ = {from.h0 + q[0] / scale_, from.h1 + q[1] / scale_};
}

std::vector<FrameTransform> TravelWalk::walk(const float* frames, const float* steps, int count) {
  std::vector<FrameTransform> out(size_t(std::max(0, count)));
  const size_t D = size_t(points_) * 3;
  for (int t = 0; t < count; ++t) {
    if (before_.size() == kHistory) before_.pop_front();
    before_.push_back(at_);
    at_[0] += steps[size_t(t) * 2] / scale_;
    at_[1] += steps[size_t(t) * 2 + 1] / scale_;
    // The frame stands so that its point is where the walk has got to.
    const auto q = horizontal_of(frames + t * D, point_, axes_);
    out[size_t(t)] = FrameTransform{float(at_[0] - q[0] / scale_), float(at_[1] - q[1] / scale_), yaw_};
  }
  return out;
}

bool TravelWalk::rewind(int frames) {
  if (frames <= 0) return true;
  if (size_t(frames) > before_.size()) return false;
  at_ = before_[before_.size() - size_t(frames)];
  before_.resize(before_.size() - size_t(frames));
  return true;
}

StepFilter::StepFilter(double seconds, double fps, float max_length)
    : keep_(seconds > 0 && fps > 0 ? float(std::exp(-1.0 / (seconds * fps))) : 0.0f),
      max_length_(std::max(0.0f, max_length)) {}

void StepFilter::keep(float* step) {
  const float length = std::hypot(step[0], step[1]);
  if (max_length_ > 0 && length > max_length_)
    for (int k = 0; k < 2; ++k) step[k] *= max_length_ / length;
  if (keep_ <= 0) return;
  for (int k = 0; k < 2; ++k) {
    mean_[k] = keep_ * mean_[k] + (1 - keep_) * step[k];
    step[k] -= mean_[k];
  }
}

std::vector<float> with_steps(const float* frames, long long rows, int cols, const float* steps,
                              float gain) {
  std::vector<float> out(size_t(rows) * (cols + 2));
  for (long long r = 0; r < rows; ++r) {
    float* o = out.data() + size_t(r) * (cols + 2);
    std::copy_n(frames + size_t(r) * cols, cols, o);
    o[cols] = steps[size_t(r) * 2] * gain;
    o[cols + 1] = steps[size_t(r) * 2 + 1] * gain;
  }
  return out;
}

}  // namespace choreo
