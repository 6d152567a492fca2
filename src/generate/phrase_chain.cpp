#include "generate/phrase_chain.h"

#include <fmt/format.h>

#include <cmath>

#include "generate/fill.h"
#include "generate/vae_vary.h"
#include "motion/error.h"
#include "preprocess/axes.h"
#include "preprocess/facing.h"

namespace choreo {
namespace {

// Where a frame stands: its points' horizontal centroid and (with facing groups) its yaw.
struct Stance {
  double a = 0, b = 0, yaw = 0;
};

Stance stance(const Motion& m, int f, const FacingGroups& groups) {
  const auto [a, b] = rotation_plane(m.up);
  Stance s;
  for (int p = 0; p < m.points; ++p) s.a += m.at(f, p)[a] / m.points, s.b += m.at(f, p)[b] / m.points;
  if (groups.found()) s.yaw = facing_yaws(m.slice(f, f + 1), groups.left, groups.right)[0];
  return s;
}

}  // namespace

std::vector<Motion> sample_chained(const Model& vae, const ChainOptions& o) {
  if (vae.family() != Family::SeqVae)
    throw_bad_argument(fmt::format("sample needs a seq-vae model, this is a {} model", to_string(vae.family())));
  const float fps = vae.like().fps;
  const long long most = (long long)(kMaxChainSeconds * fps);
  if (o.frames < 1 || o.frames > most)
    throw_bad_argument(fmt::format("--frames must be 1 to {} (an hour at the model's {:g} fps), got {}", most, fps,
                                   o.frames));
  if (o.count < 1) throw_bad_argument(fmt::format("count must be >= 1, got {}", o.count));
  if (o.seam_frames < 0) throw_bad_argument(fmt::format("the seam must be >= 0 frames, got {}", o.seam_frames));
  const int l = vae.seq_len(), g = o.seam_frames > 0 ? o.seam_frames : std::max(1, l / 2);
  const FacingGroups groups = find_facing_groups(vae.like());
  const auto [a, b] = rotation_plane(vae.like().up);
  std::vector<Motion> out;
  for (int k = 0; k < o.count; ++k) {
    const uint64_t seed = o.seed + uint64_t(k);
    const int n = o.frames <= l ? 1 : int(std::ceil(double(o.frames + g) / (l + g)));
    const std::vector<Motion> phrases = sample_phrases(vae, n, o.sigma, seed * 7919 + 1, o.keep_body);
    if (n == 1) {
      out.push_back(phrases[0].slice(0, o.frames));
      continue;
    }
    Motion take = phrases[0];
    take.frames = n * l + (n - 1) * g;
    take.positions.assign(size_t(take.frames) * take.points * 3, 0.0f);
    take.valid.clear();
    FillRequest seams;
    for (int i = 0; i < n; ++i) {
      const int at = i * (l + g);
      Motion phrase = phrases[i];
      if (i > 0) {
        // Turned and moved so that it starts where the one before ends, facing as it ends.
        const Stance before = stance(take, at - g - 1, groups), first = stance(phrase, 0, groups);
        const double turn = before.yaw - first.yaw, c = std::cos(turn), s = std::sin(turn);
        for (int f = 0; f < l; ++f)
          for (int p = 0; p < phrase.points; ++p) {
            float* q = phrase.at(f, p);
            q[a] -= float(first.a), q[b] -= float(first.b);
            rotate_point_about_up(q, phrase.up, c, s);
            q[a] += float(before.a), q[b] += float(before.b);
          }
        seams.gaps.push_back({at - g, at});
        // The seam starts as the straight line between the two ends; the model makes it anew.
        for (int f = at - g; f < at; ++f) {
          const float w = float(f - (at - g - 1)) / float(g + 1);
          for (int v = 0; v < take.points * 3; ++v)
            take.positions[size_t(f) * take.points * 3 + v] =
                (1 - w) * take.positions[size_t(at - g - 1) * take.points * 3 + v] + w * phrase.positions[v];
        }
      }
      std::copy(phrase.positions.begin(), phrase.positions.end(), take.positions.begin() + size_t(at) * take.points * 3);
    }
    FillOptions fill;
    fill.seed = seed;
    fill.sigma = 0.0f;
    Motion joined = fill_motion(vae, take, seams, fill).front();
    out.push_back(joined.slice(0, o.frames));
  }
  return out;
}

}  // namespace choreo
