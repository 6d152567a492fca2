#include "generate/fill.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "generate/sampling_controls.h"
#include "generate/vae_vary.h"
#include "motion/error.h"

namespace choreo {

namespace {

// Frames around a gap the VAE reads beside it, so that it sees how the dance arrives and leaves.
constexpr int kVaeContext = 16;

// A gap cut at its whole-body keys: those frames keep the source's pose, the stretches between
// them are made anew.
std::vector<Gap> stretches_of(const Gap& gap, const std::vector<FillKey>& keys) {
  std::vector<int> cuts;
  for (const FillKey& k : keys)
    if (k.point < 0 && k.frame >= gap.start && k.frame < gap.end) cuts.push_back(k.frame);
  std::sort(cuts.begin(), cuts.end());
  cuts.erase(std::unique(cuts.begin(), cuts.end()), cuts.end());
  std::vector<Gap> out;
  int start = gap.start;
  for (int c : cuts) {
    if (c > start) out.push_back({start, c});
    start = c + 1;
  }
  if (gap.end > start) out.push_back({start, gap.end});
  return out;
}

// The proposal for `stretch` (its frames S - 2 .. E + 1, clamped to what `made` has; see
// stitch_edges) out of `made`, whose frame i stands for take frame first + i.
Motion proposal_of(const Motion& made, int first, const Gap& stretch) {
  const int n = stretch.end - stretch.start;
  Motion p = made.slice(0, 0);
  p.frames = n + 4;
  p.positions.resize(size_t(p.frames) * size_t(made.points) * 3);
  p.valid.clear();
  for (int i = 0; i < p.frames; ++i) {
    const int m = std::clamp(stretch.start - 2 + i - first, 0, made.frames - 1);
    std::copy_n(made.at(m, 0), size_t(made.points) * 3, p.at(i, 0));
  }
  return p;
}

struct Finish {
  const Motion& source;
  const FillRequest& request;
  std::vector<int> parents;

  // The proposal for one stretch into `out`: a region hung from the source's body, both edges
  // met without a pop, bones as long as the source's around it, the centre along the path.
  void stretch(Motion& out, const Motion& proposal, const Gap& s) const {
    const Motion p = request.joints.empty()
                         ? proposal
                         : attach_region(proposal, source, s.start - 2, request.joints);
    stitch_edges(out, p, source, s, request.joints);
    keep_lengths(out, s, parents, edge_lengths(source, parents, s), request.joints);
    if (!request.path.empty()) follow_path(out, source, s, request.path);
  }
  void keys(Motion& out, const Gap& gap) const {
    for (const FillKey& k : request.keys)
      if (k.point >= 0 && k.frame >= gap.start && k.frame < gap.end) reach_key(out, gap, k, parents, request.keys, request.joints);
  }
};

// The source with every stretch drawn without a model (only the region's points, for a region
// fill) and, for the whole body, the centre along the path. A stretch's edges are always the
// source's own frames (gaps are apart, stretches end at whole-body keys), so this is drawn once.
Motion drawn(const Motion& source, const FillRequest& r, Interpolation kind) {
  Motion out = source;
  out.valid.clear();
  for (const Gap& gap : r.gaps)
    for (const Gap& s : stretches_of(gap, r.keys)) {
      interpolate_gap(out, s, kind, r.joints);
      if (r.joints.empty() && !r.path.empty()) follow_path(out, source, s, r.path);
    }
  return out;
}

// How far a proposal for stretch `s` is from what it must meet: the next known frame (position,
// and velocity over a few frames), the joints outside the region, the joint keys inside it.
double miss(const Motion& p, const Motion& source, const Gap& s, const FillRequest& r,
            const Motion& straight, float straight_weight) {
  const int n = s.end - s.start;
  double total = 0;
  const auto dist = [](const float* a, const float* b) {
    return std::sqrt(double(a[0] - b[0]) * (a[0] - b[0]) + double(a[1] - b[1]) * (a[1] - b[1]) +
                     double(a[2] - b[2]) * (a[2] - b[2]));
  };
  // Proposal frame i stands for take frame s.start - 2 + i.
  const auto at = [&](int frame, int q) { return p.at(frame - (s.start - 2), q); };
  if (s.end < source.frames) {
    for (int q = 0; q < source.points; ++q) total += dist(at(s.end, q), source.at(s.end, q));
    if (s.end + 1 < source.frames && n >= 1)
      for (int q = 0; q < source.points; ++q) {
        float v[3];
        for (int c = 0; c < 3; ++c)
          v[c] = (source.at(s.end + 1, q)[c] - source.at(s.end, q)[c]) - (at(s.end + 1, q)[c] - at(s.end, q)[c]);
        // A velocity residual is carried over about 8 frames (stitch_edges): weigh it so.
        total += 8.0 * std::sqrt(double(v[0]) * v[0] + double(v[1]) * v[1] + double(v[2]) * v[2]);
      }
    total /= source.points;
  }
  if (!r.joints.empty()) {
    double kept = 0;
    int count = 0;
    for (int t = s.start; t < s.end; ++t)
      for (int q = 0; q < source.points; ++q)
        if (!std::binary_search(r.joints.begin(), r.joints.end(), q))
          kept += dist(at(t, q), source.at(t, q)), ++count;
    if (count) total += kept / count;
  }
  for (const FillKey& k : r.keys)
    if (k.point >= 0 && k.at && k.frame >= s.start && k.frame < s.end)
      total += dist(at(k.frame, k.point), k.at->data());
  if (straight_weight > 0) {
    double away = 0;
    for (int t = s.start; t < s.end; ++t)
      for (int q = 0; q < source.points; ++q) away += dist(at(t, q), straight.at(t, q));
    total += straight_weight * away / (double(n) * source.points);
  }
  return total;
}

std::vector<Motion> fill_rnn(const Model& model, const Motion& source, const FillRequest& r,
                             const FillOptions& o, const Finish& finish) {
  const int m = model.lookback();
  const Motion straight = drawn(source, r, Interpolation::Linear);  // what rollouts are ranked against
  std::vector<Motion> takes;
  for (int k = 0; k < o.count; ++k) {
    Motion out = source;
    out.valid.clear();
    int stretch_index = 0;
    for (const Gap& gap : r.gaps) {
      for (const Gap& s : stretches_of(gap, r.keys)) {
        if (s.start < 1)
          throw_bad_argument(fmt::format(
              "the gap {}:{} starts the take: a rnn model continues the frames before a gap and "
              "there are none (a seq-vae model can fill it)",
              gap.start, gap.end));
        // The prompt: the last m frames before the stretch (the first repeated when fewer).
        const int have = std::min(m, s.start);
        Motion prompt = out.slice(s.start - have, s.start);
        if (have < m) {
          Motion padded = out.slice(0, 0);
          padded.frames = m;
          padded.positions.resize(size_t(m) * size_t(out.points) * 3);
          for (int i = 0; i < m; ++i)
            std::copy_n(prompt.at(std::max(0, i - (m - have)), 0), size_t(out.points) * 3, padded.at(i, 0));
          prompt = std::move(padded);
        }
        RnnGenerateOptions g = o.rnn;
        if (!g.sigma_scale) g.sigma_scale = kFillSigmaShare * sigma_scale_for(model, o.rnn);
        g.frames = s.end - s.start + 2;  // through E + 1, for the velocity at E
        g.count = o.candidates;
        g.seed = (o.seed + uint64_t(k)) * uint64_t(o.candidates) + 7919ull * uint64_t(stretch_index++);
        const RnnGenerated made = generate_rnn(model, &prompt, 0, g);
        double best_miss = 0;
        std::optional<Motion> best;
        for (const Motion& take : made.takes) {
          // The rollout's frames S .. E + 1, and before them its first step drawn backwards: a
          // first frame that does not follow on from the prompt (a young model's) is then
          // stitched to it like any other proposal, not kept as a jump.
          Motion p = proposal_of(take, s.start, s);
          for (size_t i = 0; i < size_t(out.points) * 3; ++i) {
            const float f0 = p.at(2, 0)[i], step = p.at(3, 0)[i] - f0;
            p.at(1, 0)[i] = f0 - step;
            p.at(0, 0)[i] = f0 - 2 * step;
          }
          const double d = miss(p, source, s, r, straight, o.straight);
          if (!best || d < best_miss) best_miss = d, best = std::move(p);
        }
        finish.stretch(out, *best, s);
      }
      finish.keys(out, gap);
    }
    takes.push_back(std::move(out));
  }
  return takes;
}

// What the VAE (and the pose AE) read in the gaps: the straight lines, with the joint keys
// where they must be.
Motion vae_reading(const Motion& source, const FillRequest& r) {
  Motion base = drawn(source, r, Interpolation::Linear);
  for (const FillKey& k : r.keys)
    if (k.point >= 0 && k.at) std::copy_n(k.at->data(), 3, base.at(k.frame, k.point));
  return base;
}

// 1 where a sample is known (outside the gaps, joints outside the region, keys), per point.
std::vector<uint8_t> known_points(const Motion& source, const FillRequest& r) {
  std::vector<uint8_t> known(size_t(source.frames) * size_t(source.points), 1);
  for (const Gap& gap : r.gaps)
    for (int t = gap.start; t < gap.end; ++t)
      for (int q = 0; q < source.points; ++q)
        if (r.joints.empty() || std::binary_search(r.joints.begin(), r.joints.end(), q))
          known[size_t(t) * source.points + q] = 0;
  for (const FillKey& k : r.keys) {
    if (k.point < 0)
      for (int q = 0; q < source.points; ++q) known[size_t(k.frame) * source.points + q] = 1;
    else
      known[size_t(k.frame) * source.points + size_t(k.point)] = 1;
  }
  return known;
}

std::vector<Motion> fill_vae(const Model& model, const Motion& source, const FillRequest& r,
                             const FillOptions& o, const Finish& finish) {
  const Motion base = vae_reading(source, r);
  const std::vector<uint8_t> known = known_points(source, r);
  const int D = model.dims(), P = model.points();
  std::vector<Motion> takes(size_t(o.count), source);
  for (Motion& t : takes) t.valid.clear();
  for (const Gap& gap : r.gaps) {
    // The stretch the VAE reads: the gap and some frames either side, grown to a length it
    // decodes (within the take; padded with the last frame, unknown, where the take is short).
    int first = std::max(0, gap.start - kVaeContext), last = std::min(source.frames, gap.end + kVaeContext);
    const int length = model.phrase_frames(last - first);
    while (last - first < length && (first > 0 || last < source.frames)) {
      if (first > 0) --first;
      if (last - first < length && last < source.frames) ++last;
    }
    const Prepared prepared = apply_pipeline(model.pipeline(), base.slice(first, last));
    const int have = last - first;
    // (frames, D) target and weights over `frames` = max(length, have) frames.
    const int frames = std::max(length, have);
    std::vector<float> target(size_t(frames) * D), weights(size_t(frames) * D, 0.0f);
    for (int i = 0; i < frames; ++i) {
      const int from = std::min(i, have - 1);
      std::copy_n(prepared.data.begin() + size_t(from) * D, D, target.begin() + size_t(i) * D);
      if (i >= have) continue;
      for (int q = 0; q < P; ++q)
        std::fill_n(weights.begin() + size_t(i) * D + size_t(q) * 3, 3,
                    known[size_t(first + i) * P + q] ? 1.0f : o.straight);
    }
    // One phrase when it decodes that long (conv-grid); else windows of l frames, left to right,
    // each reading what the one before it made as known.
    std::vector<int> starts;
    if (frames == length) {
      starts.push_back(0);
    } else {
      const int l = length, hop = std::max(1, l / 2);
      for (int s = 0; s + l < frames; s += hop) starts.push_back(s);
      starts.push_back(frames - l);
    }
    for (int k = 0; k < o.count; ++k) {
      // `reading` is what each window is asked to match (later windows read the frames earlier
      // ones made as known); `made` the decoder's frames, known ones too, so that the finish
      // meets the edges from the decoder's own motion.
      std::vector<float> reading = target, reading_w = weights, made(target.size());
      for (size_t w = 0; w < starts.size(); ++w) {
        const size_t at = size_t(starts[w]) * D;
        const std::vector<float> dec =
            model.complete_phrase(reading.data() + at, reading_w.data() + at, length, 1, o.steps,
                                  o.sigma, o.seed + uint64_t(k) + 1000003ull * w);
        std::copy(dec.begin(), dec.end(), made.begin() + long(at));
        for (size_t i = 0; i < dec.size(); ++i)
          if (reading_w[at + i] < 1.0f) reading[at + i] = dec[i], reading_w[at + i] = 1.0f;
      }
      Motion room = invert_pipeline(model.pipeline(), made.data(), have, &prepared.transforms, model.like());
      for (const Gap& s : stretches_of(gap, r.keys)) finish.stretch(takes[size_t(k)], proposal_of(room, first, s), s);
      finish.keys(takes[size_t(k)], gap);
    }
  }
  return takes;
}

// The pose autoencoder's latent walk from the pose before each stretch to the pose after it.
std::vector<Motion> fill_pose_ae(const Model& model, const Motion& source, const FillRequest& r,
                                 const FillOptions& o, const Finish& finish) {
  const Motion base = vae_reading(source, r);
  Motion out = source;
  out.valid.clear();
  const int Z = model.latent();
  for (const Gap& gap : r.gaps) {
    for (const Gap& s : stretches_of(gap, r.keys)) {
      const int first = std::max(0, s.start - 2), last = std::min(source.frames, s.end + 2);
      const Prepared p = apply_pipeline(model.pipeline(), base.slice(first, last));
      const int rows = last - first;
      // The two ends' codes, (2, Z), and the straight walk between them.
      const size_t D = size_t(model.dims());
      std::vector<float> ends(p.data.begin(), p.data.begin() + long(D));
      ends.insert(ends.end(), p.data.end() - long(D), p.data.end());
      const std::vector<float> ends_z = model.encode(ends.data(), 2);
      std::vector<float> walk(size_t(rows) * Z);
      for (int i = 0; i < rows; ++i) {
        const double u = rows > 1 ? double(i) / (rows - 1) : 0.0;
        for (int z = 0; z < Z; ++z)
          walk[size_t(i) * Z + z] = float(ends_z[size_t(z)] * (1 - u) + ends_z[size_t(Z + z)] * u);
      }
      std::vector<float> dec = model.decode(walk.data(), rows);
      const Motion room = invert_pipeline(model.pipeline(), dec.data(), rows, &p.transforms, model.like());
      finish.stretch(out, proposal_of(room, first, s), s);
    }
    finish.keys(out, gap);
  }
  return std::vector<Motion>(size_t(o.count), out);
}

// Joint keys without coordinates hold the source's joint where it is at that frame.
void resolve_keys(FillRequest& r, const Motion& source) {
  for (FillKey& k : r.keys)
    if (k.point >= 0 && !k.at) k.at = Vec3{source.at(k.frame, k.point)[0], source.at(k.frame, k.point)[1],
                                            source.at(k.frame, k.point)[2]};
}

}  // namespace

std::vector<Motion> fill_motion(const Model& model, const Motion& source, FillRequest request,
                                const FillOptions& o) {
  require_model_points(model, source, "the input");
  require_model_fps(model, source, "the input");  // a gap is made at the model's own pace
  if (o.count < 1) throw_bad_argument(fmt::format("count must be >= 1, got {}", o.count));
  if (o.candidates < 1) throw_bad_argument(fmt::format("candidates must be >= 1, got {}", o.candidates));
  if (o.steps < 0) throw_bad_argument(fmt::format("steps must be >= 0, got {}", o.steps));
  check_control(kSigma, o.sigma);
  validate_fill_request(request, source);
  resolve_keys(request, source);
  const Finish finish{source, request, bone_parents(source)};
  switch (model.family()) {
    case Family::Rnn: return fill_rnn(model, source, request, o, finish);
    case Family::SeqVae: return fill_vae(model, source, request, o, finish);
    case Family::PoseAe: return fill_pose_ae(model, source, request, o, finish);
  }
  throw_bad_argument(fmt::format("fill cannot use a {} model", to_string(model.family())));
}

Motion interpolate_motion(const Motion& source, FillRequest request, Interpolation kind) {
  validate_fill_request(request, source);
  resolve_keys(request, source);
  const std::vector<int> parents = bone_parents(source);
  Motion out = drawn(source, request, kind);
  for (const Gap& gap : request.gaps)
    for (const FillKey& k : request.keys)
      if (k.point >= 0 && k.frame >= gap.start && k.frame < gap.end)
        reach_key(out, gap, k, parents, request.keys, request.joints);
  return out;
}

}  // namespace choreo
