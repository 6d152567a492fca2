#include "generate/vae_vary.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "generate/rnn_generate.h"
#include "generate/sampling_controls.h"
#include "motion/error.h"

namespace choreo {

namespace {

void require_vae(const Model& vae, const char* what) {
  if (vae.family() != Family::SeqVae)
    throw_bad_argument(fmt::format("{} needs a seq-vae model, this is a {} model", what,
                                   to_string(vae.family())));
}

std::vector<float> normal_noise(int count, int latent, uint64_t seed, int stream) {
  std::vector<float> eps(size_t(count) * latent);
  for (int k = 0; k < count; ++k) {
    // One generator per take and window, so take k is the same whatever the count.
    std::mt19937_64 rng(seed + uint64_t(k) + 0x9E3779B97F4A7C15ull * uint64_t(stream));
    std::normal_distribution<float> n(0.0f, 1.0f);
    for (int i = 0; i < latent; ++i) eps[size_t(k) * latent + i] = n(rng);
  }
  return eps;
}

// Where the dancer's phrases lie in the latent space, per unit: the model file's latent_stats
// (choreo 0.2), else the prior N(0, 1) (files of choreo 0.1).
struct LatentScale {
  std::vector<float> center, scale;  // scale: z's whole spread, what a variation moves by
  std::vector<float> mu_scale;       // the spread of the phrases' μ alone: where samples come from
};

LatentScale latent_scale(const Model& vae) {
  const int Z = vae.latent();
  const std::optional<LatentStats>& stats = vae.meta().latent_stats;
  if (!stats)
    return {std::vector<float>(size_t(Z), 0.0f), std::vector<float>(size_t(Z), 1.0f),
            std::vector<float>(size_t(Z), 1.0f)};
  return {stats->mean, stats->std, stats->mu_std};
}

}  // namespace

std::vector<float> decode_phrases(const Model& vae, const std::vector<float>& z, int count,
                                  bool keep_body) {
  require_vae(vae, "decoding a phrase");
  std::vector<float> x = vae.decode_phrase(z.data(), count);  // (count, l, D)
  if (keep_body && !vae.body().empty())
    for (size_t r = 0; r < x.size() / size_t(vae.dims()); ++r)
      project_onto_body(vae.body(), x.data() + r * size_t(vae.dims()));
  return x;
}

std::vector<Motion> sample_phrases(const Model& vae, int count, float sigma, uint64_t seed,
                                   bool keep_body) {
  require_vae(vae, "sample");
  check_control(kSigma, sigma);
  if (count < 1) throw_bad_argument(fmt::format("count must be >= 1, got {}", count));
  const int Z = vae.latent();
  const LatentScale ls = latent_scale(vae);
  std::vector<float> z = normal_noise(count, Z, seed, 0);
  // A new phrase comes from the cloud of the training phrases' μ, not from that cloud widened
  // by the posterior's own noise.
  for (size_t i = 0; i < z.size(); ++i) z[i] = ls.center[i % Z] + sigma * ls.mu_scale[i % Z] * z[i];
  const std::vector<float> x = decode_phrases(vae, z, count, keep_body);
  const int l = vae.seq_len(), D = vae.dims();
  std::vector<Motion> out;
  for (int k = 0; k < count; ++k)
    out.push_back(invert_pipeline(vae.pipeline(), x.data() + size_t(k) * l * D, l, nullptr, vae.like()));
  return out;
}

PhraseEncoding encode_phrase(const Model& vae, const Motion& source, int start, int frames,
                             int overlap) {
  require_vae(vae, "vary");
  require_model_points(vae, source, "the input");
  require_model_fps(vae, source, "the input");
  const int l = vae.seq_len();
  if (frames == 0) frames = l;
  if (frames < l)
    throw_bad_argument(fmt::format("the phrase must be at least the model's {} frames, got {}", l, frames));
  if (start < 0 || start + frames > source.frames)
    throw_bad_argument(fmt::format(
        "the input is too short: frames [{}, {}) are asked for, it has {} frames", start,
        start + frames, source.frames));
  PhraseEncoding e;
  e.start = start;
  e.frames = frames;
  e.overlap = std::clamp(overlap < 0 ? l / 4 : overlap, 0, l - 1);
  const int hop = l - e.overlap;
  for (int s = 0; s + l < frames; s += hop) e.window_starts.push_back(s);
  e.window_starts.push_back(frames - l);  // the last window ends with the phrase

  // Every window encoded in one batch: a refining model (refine_steps) refines them together.
  std::vector<float> windows;  // (W, l, D)
  for (int s : e.window_starts) {
    Prepared p = apply_pipeline(vae.pipeline(), source.slice(start + s, start + s + l));
    windows.insert(windows.end(), p.data.begin(), p.data.end());
    e.transforms.push_back(std::move(p.transforms));
  }
  std::vector<float> mu;  // (W, Z)
  const int W = int(e.window_starts.size()), Z = vae.latent();
  vae.encode_phrases(windows.data(), W, &mu, nullptr);
  for (int w = 0; w < W; ++w) e.means.emplace_back(mu.begin() + size_t(w) * Z, mu.begin() + size_t(w + 1) * Z);
  return e;
}

std::vector<Motion> vary_encoded(const Model& vae, const PhraseEncoding& e, const VaryOptions& o) {
  require_vae(vae, "vary");
  check_control(kSigma, o.sigma);
  if (o.count < 1) throw_bad_argument(fmt::format("count must be >= 1, got {}", o.count));
  const int l = vae.seq_len(), D = vae.dims(), Z = vae.latent();
  const int frames = e.frames, overlap = e.overlap;
  const std::vector<int>& starts = e.window_starts;
  const LatentScale ls = latent_scale(vae);
  // Accumulated room positions and blend weights per take and frame.
  std::vector<std::vector<double>> acc(o.count, std::vector<double>(size_t(frames) * D, 0.0));
  std::vector<std::vector<double>> wsum(o.count, std::vector<double>(frames, 0.0));
  for (size_t w = 0; w < starts.size(); ++w) {
    const int s = starts[w];
    std::vector<float> z = normal_noise(o.count, Z, o.seed, int(w));
    const float* m = e.means[w].data();
    for (int k = 0; k < o.count; ++k)
      for (int i = 0; i < Z; ++i)
        z[size_t(k) * Z + i] = m[i] + o.sigma * ls.scale[size_t(i)] * z[size_t(k) * Z + i];
    const std::vector<float> dec = decode_phrases(vae, z, o.count, o.keep_body);  // (K, l, D)
    // Triangular-ish weights: ramps over the overlaps so that consecutive windows cross-fade.
    std::vector<double> ramp(l, 1.0);
    for (int t = 0; t < overlap; ++t) {
      const double r = (t + 1.0) / (overlap + 1.0);
      if (w > 0) ramp[t] = std::min(ramp[t], r);
      if (w + 1 < starts.size()) ramp[l - 1 - t] = std::min(ramp[l - 1 - t], r);
    }
    for (int k = 0; k < o.count; ++k) {
      Motion room = invert_pipeline(vae.pipeline(), dec.data() + size_t(k) * l * D, l,
                                    &e.transforms[w], vae.like());
      for (int t = 0; t < l; ++t) {
        const float* f = room.at(t, 0);
        double* a = &acc[k][size_t(s + t) * D];
        for (int d = 0; d < D; ++d) a[d] += ramp[t] * f[d];
        wsum[k][s + t] += ramp[t];
      }
    }
  }
  std::vector<Motion> out;
  for (int k = 0; k < o.count; ++k) {
    Motion m = vae.like();
    m.frames = frames;
    m.positions.resize(size_t(frames) * D);
    m.valid.clear();
    for (int t = 0; t < frames; ++t)
      for (int d = 0; d < D; ++d) m.positions[size_t(t) * D + d] = float(acc[k][size_t(t) * D + d] / wsum[k][t]);
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<Motion> vary_phrase(const Model& vae, const Motion& source, int start, int frames,
                                const VaryOptions& o) {
  require_vae(vae, "vary");
  check_control(kSigma, o.sigma);
  if (o.count < 1) throw_bad_argument(fmt::format("count must be >= 1, got {}", o.count));
  return vary_encoded(vae, encode_phrase(vae, source, start, frames, o.overlap), o);
}

}  // namespace choreo
