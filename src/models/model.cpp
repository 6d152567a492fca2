// The torch side of the Model facade: loading a model file and the forward passes used by
// generation, evaluation and the studio.
#include "models/model.h"

#include <fmt/format.h>

#include <deque>
#include <random>

#include "models/model_file.h"
#include "models/model_impl.h"
#include "models/rnn_sampler.h"
#include "motion/error.h"
#include "preprocess/placement.h"

namespace choreo {

Model::Model(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Model::Model(Model&&) noexcept = default;
Model& Model::operator=(Model&&) noexcept = default;
Model::~Model() = default;

Model Model::load(const std::string& path, const std::string& device) {
  return from_file(read_model_file(path), path, device);
}

Model Model::from_file(const ModelFile& file, const std::string& path, const std::string& device) {
  auto m = std::make_unique<Impl>();
  m->path = path;
  m->meta = model_meta_from_json(file.meta, path);
  m->points = m->meta.points();
  m->dims = m->points * 3;
  try {
    m->device = pick_device(device);
    m->net = build_network(m->meta.options, m->meta.model_dims());
    load_weights(*m->net.module(), file.weights, m->device, path);
    m->net.module()->to(m->device);
    m->net.module()->eval();
  } catch (const Error& e) {
    std::string what = e.what();
    if (what.rfind(path, 0) == 0) throw;
    throw Error(e.kind(), fmt::format("{}: {}", path, what));
  }
  return Model(std::move(m));
}

Family Model::family() const { return impl_->meta.options.family; }
const ModelOptions& Model::options() const { return impl_->meta.options; }
const ModelMeta& Model::meta() const { return impl_->meta; }
const PipelineState& Model::pipeline() const { return impl_->meta.pipeline; }
const std::optional<Pca>& Model::pca() const { return impl_->meta.pca; }
const BodyModel& Model::body() const { return impl_->meta.body; }
std::string Model::recipe() const { return impl_->meta.recipe; }
std::optional<float> Model::fitted_sigma_scale() const { return impl_->meta.sigma_scale; }
std::optional<float> Model::fitted_noise_seconds() const { return impl_->meta.noise_seconds; }
const Motion& Model::like() const { return impl_->meta.shape; }
int Model::points() const { return impl_->points; }
int Model::dims() const { return impl_->dims; }
int Model::lookback() const { return options().rnn.lookback; }
int Model::predict() const { return options().rnn.predict; }
int Model::latent() const {
  return family() == Family::SeqVae ? options().seq_vae.latent : options().pose_ae.latent;
}
int Model::seq_len() const { return options().seq_vae.seq_len; }

namespace {

void require(const ModelImpl& m, Family f, const char* call) {
  if (m.meta.options.family != f)
    throw_bad_argument(fmt::format("{}: {} needs a {} model, this is a {} model", m.path, call,
                                   to_string(f), to_string(m.meta.options.family)));
}

std::vector<float> to_vector(const torch::Tensor& t) {
  torch::Tensor c = t.to(torch::kCPU, torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

torch::Tensor from_floats(const float* p, int64_t rows, int64_t cols, const torch::Device& d) {
  return torch::from_blob(const_cast<float*>(p), {rows, cols}, torch::kFloat32).to(d).clone();
}

}  // namespace

namespace {

// The model's own rows: the pose as the network reads it, then a travelling RNN's centre steps
// times its gain (zero steps where none are given).
std::vector<float> model_rows(const ModelImpl& m, const float* frames, int rows, const float* steps) {
  std::vector<float> pose = m.meta.pca ? m.meta.pca->transform(frames, rows)
                                       : std::vector<float>(frames, frames + size_t(rows) * m.dims);
  if (!m.meta.travels()) return pose;
  const std::vector<float> zeros(steps ? 0 : size_t(rows) * 2, 0.0f);
  return with_steps(pose.data(), rows, int(pose.size() / std::max(1, rows)),
                    steps ? steps : zeros.data(), m.meta.travel_gain);
}

}  // namespace

torch::Tensor to_model_space(const ModelImpl& m, const float* frames, int rows, const float* steps) {
  const std::vector<float> x = model_rows(m, frames, rows, steps);
  return from_floats(x.data(), rows, m.meta.model_dims(), m.device);
}

std::vector<float> from_model_space(const ModelImpl& m, const torch::Tensor& x) {
  const torch::Tensor pose = m.meta.travels() ? x.narrow(-1, 0, x.size(-1) - 2) : x;
  std::vector<float> v = to_vector(pose);
  if (!m.meta.pca) return v;
  return m.meta.pca->inverse(v.data(), int(v.size() / m.meta.pca->components));
}

MixtureProposal Model::propose(const float* context, int rows) const {
  const Impl& m = *impl_;
  require(m, Family::Rnn, "propose");
  if (rows < 1) throw_bad_argument("propose: the context needs at least one frame");
  torch::NoGradGuard no_grad;
  const LstmMdnOptions& o = m.meta.options.rnn;
  bool whole = o.mode == RnnMode::TeacherForced;
  int used = whole ? rows : std::min(rows, o.lookback);
  torch::Tensor x = to_model_space(m, context + size_t(rows - used) * m.dims, used);  // (T, Dm)
  MdnParams p = m.net.rnn->forward(x.unsqueeze(0));
  const int64_t K = o.mixtures, n = o.predict;
  MixtureProposal out;
  out.mixtures = int(K);
  out.frames = int(n);
  out.dims = m.dims;
  out.weights = to_vector(torch::softmax(p.logits[0][used - 1], -1));
  torch::Tensor means = p.means[0][used - 1].reshape({K * n, -1});  // (K*n, Dm)
  out.means = from_model_space(m, means);
  out.sigmas = to_vector(p.log_sigma[0][used - 1].exp());
  return out;
}

struct RnnRollout::Impl {
  const ModelImpl& model;
  RnnSampler sampler;
  int count = 1;
  bool stateful = false;
  MdnSampling sampling;
  bool keep_body = false;
  bool keep_joints = false;
  std::vector<std::mt19937_64> rngs;
  // A travelling RNN's step filter per take, and its state before each of the last proposals
  // (RnnRollout::rewind puts it back with them).
  float drift_seconds = -1.0f;
  std::vector<StepFilter> drift;
  std::deque<std::vector<StepFilter>> drift_before;
  size_t kept_blocks = 64;  // as many as the sampler keeps (RnnSampler::keep_proposals)
  // Frames of the last block not handed out yet, (count, left, D) canonical, when the model
  // proposes more frames at once than were asked for.
  std::vector<float> left;
  int left_frames = 0;

  Impl(const ModelImpl& m, const RolloutOptions& o)
      : model(m), sampler(*m.net.rnn), count(o.count), stateful(o.stateful) {
    set_sampling(o);
    seed_generators(o.seed);
  }

  void set_sampling(const RolloutOptions& o) {
    sampling.temperature = o.temperature;
    sampling.sigma_scale = o.sigma_scale;
    sampling.dim_scale.clear();
    if (!o.sigma_points.empty()) {
      if (model.meta.pca)
        throw_bad_argument("a σ for one body region needs an RNN trained without --pca: a PCA "
                           "model's dimensions are not joints");
      sampling.dim_scale.assign(size_t(sampler.dims()), o.rest_sigma_scale);
      for (int p : o.sigma_points)
        if (p >= 0 && 3 * p + 2 < sampler.dims())
          for (int c = 0; c < 3; ++c) sampling.dim_scale[size_t(3 * p + c)] = o.sigma_scale;
    }
    sampling.smoothness = o.smoothness;
    sampling.mean = o.mean;
    keep_body = o.keep_body;
    keep_joints = o.keep_joints;
    if (o.drift_seconds != drift_seconds) {
      drift_seconds = o.drift_seconds;
      restart_drift();
    }
  }

  // The step filters start afresh: at the start, at a restart (the frames they had seen are
  // replaced by the new context) and when their time changes.
  void restart_drift() {
    const double fps = model.meta.shape.fps > 0 ? model.meta.shape.fps : 30.0;
    // The filter sees the network's own values: steps times the gain.
    const float longest = model.meta.travel_max_step * model.meta.travel_gain;
    drift.assign(size_t(count), StepFilter(drift_seconds, fps, longest));
    drift_before.clear();
  }

  void seed_generators(uint64_t seed) {
    rngs.clear();
    for (int b = 0; b < count; ++b) rngs.emplace_back(seed + uint64_t(b));
  }

  // The seed in the model's space (PCA codes for a PCA model, a travelling RNN's centre steps
  // beside it), once per take.
  void begin(const float* seed, int rows, bool fresh_noise, const float* seed_steps) {
    if (rows < 1) throw_bad_argument("rollout: the seed needs at least one frame");
    const int Dm = sampler.dims();
    const std::vector<float> one = model_rows(model, seed, rows, seed_steps);
    std::vector<float> seeds(size_t(count) * rows * Dm);
    for (int b = 0; b < count; ++b)
      std::copy(one.begin(), one.end(), seeds.begin() + size_t(b) * rows * Dm);
    sampler.begin(seeds.data(), count, rows, model.meta.options.rnn.lookback, stateful, fresh_noise);
    restart_drift();
    left_frames = 0;
  }

  void keep(float* frame) const {  // (D) canonical, in place
    project_onto_body(model.meta.body, frame, keep_joints);
    keep_in_place(model.meta.placement, frame);
  }
  bool constrained() const {
    return keep_body && (!model.meta.body.empty() || !model.meta.placement.empty());
  }

  // One proposal: (count, n, D) canonical.
  std::vector<float> block() {
    const std::optional<Pca>& pca = model.meta.pca;
    const int D = model.dims, n = sampler.predict();
    RnnSampler::Constrain constrain;
    const bool travels = model.meta.travels();
    if (travels && kept_blocks > 0) {
      if (drift_before.size() == kept_blocks) drift_before.pop_front();
      drift_before.push_back(drift);
    }
    if (constrained() || travels) {
      constrain = [&](float* frames, int rows) {
        const int Dm = sampler.dims();
        if (travels)  // rows are (count, n): the steps follow each take's pose
          for (int i = 0; i < rows; ++i) drift[size_t(i / n)].keep(frames + size_t(i) * Dm + D);
        if (!constrained()) return;
        if (!pca) {  // the pose leads each row
          for (int i = 0; i < rows; ++i) keep(frames + size_t(i) * Dm);
          return;
        }
        std::vector<float> canonical = pca->inverse(frames, rows);  // (rows, D)
        for (int i = 0; i < rows; ++i) keep(canonical.data() + size_t(i) * D);
        const std::vector<float> codes = pca->transform(canonical.data(), rows);
        std::copy(codes.begin(), codes.end(), frames);
      };
    }
    std::vector<float> made(size_t(count) * n * sampler.dims());  // (B, n, Dm)
    sampler.next(sampling, rngs, made.data(), constrain);
    if (!pca) return made;
    std::vector<float> out = pca->inverse(made.data(), count * n);  // (B * n, D)
    // PCA codes cannot hold the body exactly: project once more after the inverse.
    if (constrain)
      for (size_t t = 0; t < size_t(count) * n; ++t) keep(out.data() + t * D);
    return out;
  }

  // (count, frames, D) canonical; a travelling RNN's centre steps into `steps` (count, frames,
  // 2), canonical (the gain taken off).
  std::vector<float> next(int frames, std::vector<float>* steps) {
    if (frames < 0) throw_bad_argument(fmt::format("rollout: frames must be >= 0, got {}", frames));
    torch::NoGradGuard no_grad;
    const size_t D = size_t(model.dims);
    const int n = sampler.predict();
    // A block's rows: D canonical floats per frame, or Dm (pose, then steps) for a travelling
    // RNN without PCA; PCA models come back from block() already as D.
    const size_t row = model.meta.pca ? D : size_t(sampler.dims());
    const bool travels = model.meta.travels();
    const float gain = model.meta.travel_gain;
    std::vector<float> out(size_t(count) * frames * D);
    if (steps) steps->assign(travels ? size_t(count) * frames * 2 : 0, 0.0f);
    for (int have = 0; have < frames;) {
      if (left_frames == 0) left = block(), left_frames = n;
      const int take = std::min(left_frames, frames - have), from = n - left_frames;
      for (int b = 0; b < count; ++b)
        for (int i = 0; i < take; ++i) {
          const float* r = &left[(size_t(b) * n + from + i) * row];
          const size_t at = size_t(b) * frames + have + i;
          std::copy_n(r, D, &out[at * D]);
          if (steps && travels) (*steps)[at * 2] = r[D] / gain, (*steps)[at * 2 + 1] = r[D + 1] / gain;
        }
      left_frames -= take;
      have += take;
    }
    return out;
  }
};

RnnRollout::RnnRollout(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
RnnRollout::RnnRollout(RnnRollout&&) noexcept = default;
RnnRollout& RnnRollout::operator=(RnnRollout&&) noexcept = default;
RnnRollout::~RnnRollout() = default;

std::vector<float> RnnRollout::next(int frames, std::vector<float>* steps) {
  return impl_->next(frames, steps);
}
void RnnRollout::set_sampling(const RolloutOptions& o) { impl_->set_sampling(o); }
void RnnRollout::reseed(uint64_t seed) {
  impl_->seed_generators(seed);
  impl_->sampler.restart_noise();
}
void RnnRollout::restart(const float* seed, int seed_rows, const float* seed_steps) {
  impl_->begin(seed, seed_rows, /*fresh_noise=*/false, seed_steps);
}
bool RnnRollout::rewind(int frames) {
  Impl& m = *impl_;
  const int n = m.sampler.predict();
  if (frames <= 0) return true;
  if (m.left_frames != 0 || frames % n != 0) return false;
  const size_t blocks = size_t(frames / n);
  if (m.model.meta.travels() && blocks > m.drift_before.size()) return false;
  if (!m.sampler.rewind(int(blocks))) return false;
  if (m.model.meta.travels()) {
    m.drift = m.drift_before[m.drift_before.size() - blocks];
    m.drift_before.resize(m.drift_before.size() - blocks);
  }
  return true;
}

RnnRollout Model::start_rollout(const float* seed, int seed_rows, const RolloutOptions& o,
                                const float* seed_steps) const {
  const Impl& m = *impl_;
  require(m, Family::Rnn, "rollout");
  if (seed_rows < 1) throw_bad_argument("rollout: the seed needs at least one frame");
  if (o.count < 1) throw_bad_argument(fmt::format("rollout: count must be >= 1, got {}", o.count));
  torch::NoGradGuard no_grad;
  auto impl = std::make_unique<RnnRollout::Impl>(m, o);
  impl->sampler.keep_proposals(impl->kept_blocks);
  impl->begin(seed, seed_rows, /*fresh_noise=*/true, seed_steps);
  return RnnRollout(std::move(impl));
}

std::vector<float> Model::rollout(const float* seed, int seed_rows, const RolloutOptions& o,
                                  const float* seed_steps, std::vector<float>* steps) const {
  if (o.frames < 0)
    throw_bad_argument(fmt::format("rollout: frames must be >= 0, got {}", o.frames));
  RnnRollout r = start_rollout(seed, seed_rows, o, seed_steps);
  // It never rewinds: copying every proposal (and the step filters before each) is waste.
  r.impl_->kept_blocks = 0;
  r.impl_->sampler.keep_proposals(0);
  return r.next(o.frames, steps);
}

std::vector<float> Model::encode(const float* frames, int rows) const {
  const Impl& m = *impl_;
  require(m, Family::PoseAe, "encode");
  torch::NoGradGuard no_grad;
  return to_vector(m.net.pose_ae->encode(from_floats(frames, rows, m.dims, m.device)));
}

std::vector<float> Model::decode(const float* codes, int rows) const {
  const Impl& m = *impl_;
  require(m, Family::PoseAe, "decode");
  torch::NoGradGuard no_grad;
  return to_vector(m.net.pose_ae->decode(from_floats(codes, rows, latent(), m.device)));
}

void Model::encode_phrase(const float* phrase, std::vector<float>* mu,
                          std::vector<float>* logvar) const {
  encode_phrases(phrase, 1, mu, logvar);
}

void Model::encode_phrases(const float* phrases, int count, std::vector<float>* mu,
                           std::vector<float>* logvar) const {
  const Impl& m = *impl_;
  require(m, Family::SeqVae, "encode_phrase");
  if (count < 1)
    throw_bad_argument(fmt::format("encode_phrases: count must be >= 1, got {}", count));
  torch::NoGradGuard no_grad;
  torch::Tensor x = from_floats(phrases, int64_t(count) * seq_len(), m.dims, m.device)
                        .view({count, seq_len(), m.dims});  // (B, L, D)
  auto [mean, lv] =
      m.net.seq_vae->infer(x, vae_recon_sigma_canonical(m.meta.options.seq_vae, m.meta.pipeline));
  if (mu) *mu = to_vector(mean);
  if (logvar) *logvar = to_vector(lv);
}

std::vector<float> Model::decode_phrase(const float* z, int count) const {
  const Impl& m = *impl_;
  require(m, Family::SeqVae, "decode_phrase");
  if (count < 1)
    throw_bad_argument(fmt::format("decode_phrase: count must be >= 1, got {}", count));
  torch::NoGradGuard no_grad;
  torch::Tensor zt = from_floats(z, count, latent(), m.device);  // (B, Z)
  std::call_once(m.fast_decoder_once, [&m] {
    if (m.device.is_cpu() && m.meta.options.seq_vae.arch == "lstm")
      m.fast_decoder = std::make_unique<LstmVaeDecoder>(*m.net.seq_vae);
  });
  if (m.fast_decoder) return to_vector(m.fast_decoder->decode(zt, seq_len()));  // (B, l, D)
  return to_vector(m.net.seq_vae->decode(zt, seq_len()));                        // (B, l, D)
}

int Model::phrase_frames(int frames) const {
  require(*impl_, Family::SeqVae, "phrase_frames");
  return int(impl_->net.seq_vae->decodable_length(frames));
}

std::vector<float> Model::complete_phrase(const float* target, const float* weights, int frames,
                                          int count, int steps, float sigma, uint64_t seed) const {
  const Impl& m = *impl_;
  require(m, Family::SeqVae, "complete_phrase");
  if (count < 1) throw_bad_argument(fmt::format("complete_phrase: count must be >= 1, got {}", count));
  if (frames != phrase_frames(frames))
    throw_bad_argument(fmt::format("complete_phrase: this VAE completes phrases of {} frames, not {}",
                                   phrase_frames(frames), frames));
  torch::NoGradGuard no_grad;
  auto& vae = m.net.seq_vae;
  const torch::Tensor x = from_floats(target, frames, m.dims, m.device).view({1, frames, m.dims});
  const torch::Tensor w = from_floats(weights, frames, m.dims, m.device).view({1, frames, m.dims});
  auto [mu, lv] = vae->encode(x);  // (1, C*T) each, T = frames / latent_every for conv-grid
  // The dancer's spread per latent unit; a grid longer than l takes each channel's mean spread.
  const int64_t Z = mu.size(1), z_stored = latent();
  std::vector<float> spread(size_t(Z), 1.0f);
  if (const auto& st = m.meta.latent_stats; st && int64_t(st->std.size()) == z_stored) {
    const int64_t T_stored = m.meta.options.seq_vae.arch == "conv-grid"
                                 ? seq_len() / m.meta.options.seq_vae.latent_every
                                 : 1;
    const int64_t C = z_stored / T_stored, T = Z / C;
    for (int64_t c = 0; c < C; ++c) {
      double s = 0;
      for (int64_t t = 0; t < T_stored; ++t) s += st->std[size_t(c * T_stored + t)];
      for (int64_t t = 0; t < T; ++t) spread[size_t(c * T + t)] = float(s / T_stored);
    }
  }
  torch::Tensor z0 = mu.repeat({count, 1});
  if (sigma > 0) {
    std::vector<float> eps(size_t(count * Z));
    for (int k = 0; k < count; ++k) {
      std::mt19937_64 rng(seed + uint64_t(k));
      std::normal_distribution<float> n(0.0f, 1.0f);
      for (int64_t i = 0; i < Z; ++i) eps[size_t(k * Z + i)] = sigma * spread[size_t(i)] * n(rng);
    }
    z0 = z0 + from_floats(eps.data(), count, Z, m.device);
  }
  const torch::Tensor xs = x.expand({count, frames, m.dims}), ws = w.expand({count, frames, m.dims});
  const torch::Tensor z = vae->descend(xs, ws, z0, lv.repeat({count, 1}),
                                       vae_recon_sigma_canonical(m.meta.options.seq_vae, m.meta.pipeline), steps);
  return to_vector(vae->decode(z, frames));  // (count, frames, D)
}

}  // namespace choreo
