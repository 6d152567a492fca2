// Laying out and cross-fading a piece's clips (see piece.h).
#include "compose/piece.h"

#include <algorithm>
#include <cmath>

#include "motion/error.h"
#include "preprocess/axes.h"
#include "preprocess/facing.h"

namespace choreo {

namespace {

std::string clip_name(size_t k) { return "clip " + std::to_string(k + 1); }

// The horizontal centre of the frame's observed points, at height 0; the origin when none is
// observed.
std::array<double, 3> floor_centre(const Motion& m, int frame) {
  std::array<double, 3> c = {0.0, 0.0, 0.0};
  int n = 0;
  for (int p = 0; p < m.points; ++p) {
    if (!m.is_valid(frame, p)) continue;
    const float* v = m.at(frame, p);
    for (int h : horizontal_axes(m.up)) c[h] += v[h];
    ++n;
  }
  if (n > 0)
    for (double& v : c) v /= n;
  return c;
}

// Where a clip is put in the room: turned by `turn` about the vertical through `pivot`, then
// moved so that the pivot stands on `target` (both at height 0). The first clip stays put.
struct Placement {
  double turn = 0.0;
  std::array<double, 3> pivot = {0.0, 0.0, 0.0};
  std::array<double, 3> target = {0.0, 0.0, 0.0};

  void apply(float* p, UpAxis up) const {
    const auto h = horizontal_axes(up);
    double q[3] = {p[0], p[1], p[2]};
    for (int a : h) q[a] -= pivot[a];
    float r[3] = {float(q[0]), float(q[1]), float(q[2])};
    rotate_point_about_up(r, up, std::cos(turn), std::sin(turn));
    for (int a : h) p[a] = float(r[a] + target[a]);
  }
  std::array<double, 3> apply(std::array<double, 3> p, UpAxis up) const {
    float f[3] = {float(p[0]), float(p[1]), float(p[2])};
    apply(f, up);
    return {f[0], f[1], f[2]};
  }
};

// The take's facing per frame (facing.h), or empty when its points have no left/right names:
// such a body keeps its own yaw through a seam.
std::vector<float> facings(const Motion& m) {
  const FacingGroups g = find_facing_groups(m);
  return g.found() ? facing_yaws(m, g.left, g.right) : std::vector<float>{};
}

// 0 → 1 with zero slope at both ends, so a seam starts and ends without a kink in velocity.
float smoothstep(float t) { return t * t * (3.0f - 2.0f * t); }

}  // namespace

PieceLayout lay_out_piece(const std::vector<ClipSpan>& clips, const std::vector<int>& seams) {
  if (clips.empty()) throw_bad_argument("a piece needs at least one clip");
  if (seams.size() + 1 != clips.size())
    throw_bad_argument("a piece of " + std::to_string(clips.size()) + " clips needs " +
                       std::to_string(clips.size() - 1) + " seams (one between each pair), got " +
                       std::to_string(seams.size()));
  for (size_t k = 0; k < clips.size(); ++k) {
    const ClipSpan& c = clips[k];
    if (c.begin < 0 || c.end > c.take_frames || c.begin >= c.end)
      throw_bad_argument(clip_name(k) + ": frames [" + std::to_string(c.begin) + ", " +
                         std::to_string(c.end) + ") must be a non-empty range inside its take's " +
                         std::to_string(c.take_frames) + " frames");
  }
  for (size_t k = 0; k < seams.size(); ++k) {
    const std::string seam = "seam " + std::to_string(k + 1);
    if (seams[k] < 1)
      throw_bad_argument(seam + " must be at least 1 frame, got " + std::to_string(seams[k]));
    for (size_t c : {k, k + 1}) {
      const int len = clips[c].end - clips[c].begin;
      if (seams[k] > len)
        throw_bad_argument(seam + " is " + std::to_string(seams[k]) + " frames, longer than " +
                           clip_name(c) + " (" + std::to_string(len) + " frames)");
    }
  }
  // A clip's fade-in and fade-out must not overlap: its two neighbours would then play over
  // each other at once.
  for (size_t k = 1; k + 1 < clips.size(); ++k) {
    const int len = clips[k].end - clips[k].begin;
    if (seams[k - 1] + seams[k] > len)
      throw_bad_argument("clips " + std::to_string(k) + " and " + std::to_string(k + 2) +
                         " overlap: " + clip_name(k) + " (" + std::to_string(len) +
                         " frames) is shorter than its two seams (" + std::to_string(seams[k - 1]) +
                         " + " + std::to_string(seams[k]) + " frames)");
  }
  PieceLayout layout;
  int at = 0;
  for (size_t k = 0; k < clips.size(); ++k) {
    layout.starts.push_back(at);
    const int len = clips[k].end - clips[k].begin;
    if (k + 1 < clips.size()) at += len - seams[k];
    else at += len;
  }
  layout.frames = at;
  return layout;
}

Motion compose_piece(const std::vector<PieceClip>& clips, const std::vector<int>& seams) {
  std::vector<ClipSpan> spans;
  for (size_t k = 0; k < clips.size(); ++k) {
    if (!clips[k].take) throw_bad_argument(clip_name(k) + " has no take");
    spans.push_back({clips[k].take->frames, clips[k].begin, clips[k].end});
  }
  const PieceLayout layout = lay_out_piece(spans, seams);
  const Motion& first = *clips[0].take;
  for (size_t k = 1; k < clips.size(); ++k) {
    const Motion& m = *clips[k].take;
    if (m.points != first.points)
      throw_bad_argument(clip_name(k) + " has " + std::to_string(m.points) + " points; " +
                         clip_name(0) + " has " + std::to_string(first.points) +
                         " (a piece joins takes of one body)");
    if (std::abs(m.fps - first.fps) > 1e-3f)
      throw_bad_argument(clip_name(k) + " is at " + std::to_string(m.fps) + " fps; " +
                         clip_name(0) + " at " + std::to_string(first.fps));
    if (m.up != first.up)
      throw_bad_argument(clip_name(k) + " is " + to_string(m.up) + "-up; " + clip_name(0) +
                         " is " + to_string(first.up) + "-up");
  }

  Motion out = first.slice(0, 1);  // names, edges, skeleton, axes, unit, fps
  out.frames = layout.frames;
  out.positions.assign(size_t(out.frames) * out.points * 3, 0.0f);
  out.valid.clear();
  const bool masked = std::any_of(clips.begin(), clips.end(), [](const PieceClip& c) { return c.take->has_mask(); });
  std::vector<uint8_t> valid(masked ? size_t(out.frames) * out.points : 0, 1);
  Placement place;  // of the current clip
  std::vector<float> prev_yaws;
  for (size_t k = 0; k < clips.size(); ++k) {
    const Motion& m = *clips[k].take;
    const int len = clips[k].end - clips[k].begin;
    const int fade_in = k > 0 ? seams[k - 1] : 0;
    std::vector<float> yaws = facings(m);
    if (k > 0) {
      // The clip's first frame takes the place and the facing of the previous clip's last frame
      // before the fade (its first seam frame, which plays at the same moment): the dancer
      // neither jumps nor spins through the seam.
      const PieceClip& prev = clips[k - 1];
      const int prev_seam_frame = prev.end - fade_in;
      Placement next;
      next.target = place.apply(floor_centre(*prev.take, prev_seam_frame), first.up);
      next.pivot = floor_centre(m, clips[k].begin);
      if (!yaws.empty() && !prev_yaws.empty())
        next.turn = prev_yaws[prev_seam_frame] + place.turn - yaws[clips[k].begin];
      place = next;
    }
    prev_yaws = std::move(yaws);
    for (int f = 0; f < len; ++f) {
      const int at = layout.starts[k] + f;
      const int src = clips[k].begin + f;
      // Inside the fade-in the weight rises from 0; elsewhere the clip is alone.
      const float w = f < fade_in ? smoothstep((f + 0.5f) / fade_in) : 1.0f;
      for (int p = 0; p < out.points; ++p) {
        const float* v = m.at(src, p);
        float* o = out.at(at, p);
        float moved[3] = {v[0], v[1], v[2]};
        place.apply(moved, first.up);
        const bool ok = m.is_valid(src, p);
        const size_t vi = size_t(at) * out.points + p;
        if (w >= 1.0f) {
          for (int c = 0; c < 3; ++c) o[c] = moved[c];
          if (masked) valid[vi] = ok;
          continue;
        }
        // Blending with what the previous clip left here; a gap on one side takes the other.
        const bool prev_ok = !masked || valid[vi];
        if (ok && prev_ok) {
          for (int c = 0; c < 3; ++c) o[c] = (1.0f - w) * o[c] + w * moved[c];
        } else if (ok) {
          for (int c = 0; c < 3; ++c) o[c] = moved[c];
          valid[vi] = 1;
        }
      }
    }
  }
  if (masked && std::any_of(valid.begin(), valid.end(), [](uint8_t v) { return v == 0; }))
    out.valid = std::move(valid);
  out.validate("composed piece");
  return out;
}

}  // namespace choreo
