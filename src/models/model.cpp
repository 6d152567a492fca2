// The torch side of the Model facade: loading a model file and the forward passes used by
// generation, evaluation and the studio.
#include "models/model.h"

#include <fmt/format.h>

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
  ModelFile file = read_model_file(path);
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

torch::Tensor to_model_space(const ModelImpl& m, const float* frames, int rows) {
  if (m.meta.pca) {
    std::vector<float> codes = m.meta.pca->transform(frames, rows);
    return from_floats(codes.data(), rows, m.meta.pca->components, m.device);
  }
  return from_floats(frames, rows, m.dims, m.device);
}

std::vector<float> from_model_space(const ModelImpl& m, const torch::Tensor& x) {
  std::vector<float> v = to_vector(x);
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

std::vector<float> Model::rollout(const float* seed, int seed_rows, const RolloutOptions& o) const {
  const Impl& m = *impl_;
  require(m, Family::Rnn, "rollout");
  if (seed_rows < 1) throw_bad_argument("rollout: the seed needs at least one frame");
  if (o.frames < 0)
    throw_bad_argument(fmt::format("rollout: frames must be >= 0, got {}", o.frames));
  if (o.count < 1) throw_bad_argument(fmt::format("rollout: count must be >= 1, got {}", o.count));
  torch::NoGradGuard no_grad;
  const int D = m.dims, m_rows = seed_rows;
  const std::optional<Pca>& pca = m.meta.pca;
  RnnSampler sampler(*m.net.rnn);
  const int Dm = sampler.dims();
  // The seed in the model's space (PCA codes for a PCA model), once per take.
  const std::vector<float> seed_one =
      pca ? pca->transform(seed, m_rows) : std::vector<float>(seed, seed + size_t(m_rows) * D);
  std::vector<float> seeds(size_t(o.count) * m_rows * Dm);
  for (int b = 0; b < o.count; ++b)
    std::copy(seed_one.begin(), seed_one.end(), seeds.begin() + size_t(b) * m_rows * Dm);
  std::vector<std::mt19937_64> rngs;
  for (int b = 0; b < o.count; ++b) rngs.emplace_back(o.seed + uint64_t(b));
  MdnSampling s;
  s.temperature = o.temperature;
  s.sigma_scale = o.sigma_scale;
  s.smoothness = o.smoothness;
  s.mean = o.mean;

  const BodyModel& body = m.meta.body;
  const Placement& where = m.meta.placement;
  auto keep = [&](float* frame) {  // (D) canonical, in place
    project_onto_body(body, frame);
    keep_in_place(where, frame);
  };
  RnnSampler::Constrain constrain;
  if (o.keep_body && (!body.empty() || !where.empty())) {
    constrain = [&](float* frames, int count) {
      if (!pca) {
        for (int i = 0; i < count; ++i) keep(frames + size_t(i) * D);
        return;
      }
      std::vector<float> canonical = pca->inverse(frames, count);  // (count, D)
      for (int i = 0; i < count; ++i) keep(canonical.data() + size_t(i) * D);
      const std::vector<float> codes = pca->transform(canonical.data(), count);
      std::copy(codes.begin(), codes.end(), frames);
    };
  }
  const bool stateful = o.stateful;
  std::vector<float> made = sampler.rollout(seeds.data(), o.count, m_rows, o.frames, lookback(),
                                            stateful, s, rngs, constrain);  // (B, frames, Dm)
  if (!pca) return made;
  std::vector<float> out = pca->inverse(made.data(), o.count * o.frames);  // (B * frames, D)
  // PCA codes cannot hold the body exactly: project once more after the last inverse.
  if (constrain)
    for (size_t t = 0; t < size_t(o.count) * o.frames; ++t) keep(out.data() + t * D);
  return out;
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
  const Impl& m = *impl_;
  require(m, Family::SeqVae, "encode_phrase");
  torch::NoGradGuard no_grad;
  torch::Tensor x = from_floats(phrase, seq_len(), m.dims, m.device).unsqueeze(0);  // (1, L, D)
  auto [mean, lv] = m.net.seq_vae->encode(x);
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
  return to_vector(m.net.seq_vae->decode(zt, seq_len()));        // (B, l, D)
}

}  // namespace choreo
