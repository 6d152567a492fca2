// The torch side of the Model facade: loading a model file and the forward passes used by
// generation, evaluation and the studio.
#include "models/model.h"

#include <fmt/format.h>

#include <random>

#include "models/model_file.h"
#include "models/model_impl.h"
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
  m->meta = std::move(file.meta);
  try {
    const auto& meta = m->meta;
    if (!meta.contains("options") || !meta.contains("pipeline") || !meta.contains("shape"))
      throw_bad_input(path, "metadata lacks 'options', 'pipeline' or 'shape'");
    m->options = model_options_from_json(meta["options"]);
    m->pipeline = PipelineState::from_json(meta["pipeline"]);
    if (meta.contains("pca") && !meta["pca"].is_null()) m->pca = Pca::from_json(meta["pca"]);
    m->like = motion_shape_from_json(meta["shape"], path);
    m->points = m->like.points;
    if (meta.contains("body")) m->body = BodyModel::from_json(meta["body"], m->points);
    if (meta.contains("placement")) m->placement = Placement::from_json(meta["placement"], m->points);
    m->dims = m->points * 3;
    int64_t model_dims = m->pca ? m->pca->components : m->dims;
    if (meta.value("model_dims", model_dims) != model_dims)
      throw_bad_input(path, fmt::format("metadata says {} model dims, the PCA/points give {}",
                                        meta["model_dims"].dump(), model_dims));
    m->device = pick_device(device);
    m->net = build_network(m->options, model_dims);
    load_weights(*m->net.module(), file.weights, m->device, path);
    m->net.module()->to(m->device);
    m->net.module()->eval();
  } catch (const nlohmann::json::exception& e) {
    throw_bad_input(path, fmt::format("bad metadata: {}", e.what()));
  } catch (const Error& e) {
    std::string what = e.what();
    if (what.rfind(path, 0) == 0) throw;
    throw Error(e.kind(), fmt::format("{}: {}", path, what));
  }
  return Model(std::move(m));
}

Family Model::family() const { return impl_->options.family; }
const ModelOptions& Model::options() const { return impl_->options; }
const nlohmann::json& Model::meta() const { return impl_->meta; }
const PipelineState& Model::pipeline() const { return impl_->pipeline; }
const std::optional<Pca>& Model::pca() const { return impl_->pca; }
const BodyModel& Model::body() const { return impl_->body; }
std::string Model::recipe() const { return impl_->meta.value("recipe", "v1"); }
const Motion& Model::like() const { return impl_->like; }
int Model::points() const { return impl_->points; }
int Model::dims() const { return impl_->dims; }
int Model::lookback() const { return impl_->options.rnn.lookback; }
int Model::predict() const { return impl_->options.rnn.predict; }
int Model::latent() const {
  return family() == Family::SeqVae ? impl_->options.seq_vae.latent : impl_->options.pose_ae.latent;
}
int Model::seq_len() const { return impl_->options.seq_vae.seq_len; }

namespace {

void require(const Model::Impl& m, Family f, const char* call) {
  if (m.options.family != f)
    throw_bad_argument(fmt::format("{}: {} needs a {} model, this is a {} model", m.path, call,
                                   to_string(f), to_string(m.options.family)));
}

std::vector<float> to_vector(const torch::Tensor& t) {
  torch::Tensor c = t.to(torch::kCPU, torch::kFloat32).contiguous();
  return std::vector<float>(c.data_ptr<float>(), c.data_ptr<float>() + c.numel());
}

torch::Tensor from_floats(const float* p, int64_t rows, int64_t cols, const torch::Device& d) {
  return torch::from_blob(const_cast<float*>(p), {rows, cols}, torch::kFloat32).to(d).clone();
}

}  // namespace

torch::Tensor to_model_space(const Model::Impl& m, const float* frames, int rows) {
  if (m.pca) {
    std::vector<float> codes = m.pca->transform(frames, rows);
    return from_floats(codes.data(), rows, m.pca->components, m.device);
  }
  return from_floats(frames, rows, m.dims, m.device);
}

std::vector<float> from_model_space(const Model::Impl& m, const torch::Tensor& x) {
  std::vector<float> v = to_vector(x);
  if (!m.pca) return v;
  return m.pca->inverse(v.data(), int(v.size() / m.pca->components));
}

MixtureProposal Model::propose(const float* context, int rows) const {
  const Impl& m = *impl_;
  require(m, Family::Rnn, "propose");
  if (rows < 1) throw_bad_argument("propose: the context needs at least one frame");
  torch::NoGradGuard no_grad;
  bool whole = m.options.rnn.mode == RnnMode::TeacherForced;
  int used = whole ? rows : std::min(rows, m.options.rnn.lookback);
  torch::Tensor x = to_model_space(m, context + size_t(rows - used) * m.dims, used);  // (T, Dm)
  MdnParams p = m.net.rnn->forward(x.unsqueeze(0));
  const int64_t K = m.options.rnn.mixtures, n = m.options.rnn.predict;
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

std::vector<float> Model::rollout(const float* seed, int seed_rows,
                                  const RolloutOptions& options) const {
  const Impl& m = *impl_;
  require(m, Family::Rnn, "rollout");
  if (seed_rows < 1) throw_bad_argument("rollout: the seed needs at least one frame");
  if (options.frames < 0) throw_bad_argument("rollout: frames must be >= 0");
  torch::NoGradGuard no_grad;
  const int64_t K = m.options.rnn.mixtures, n = m.options.rnn.predict;
  const int lookback = m.options.rnn.lookback;
  torch::Tensor history = to_model_space(m, seed, seed_rows);  // (S, Dm)
  const int64_t dm = history.size(1);
  std::vector<torch::Tensor> produced;
  int64_t made = 0;
  std::mt19937_64 rng(options.seed);
  std::normal_distribution<float> normal(0.0f, 1.0f);
  std::optional<LstmState> state;
  torch::Tensor feed = options.stateful ? history : history.narrow(0, std::max<int64_t>(0, seed_rows - lookback),
                                                                     std::min<int64_t>(seed_rows, lookback));
  while (made < options.frames) {
    MdnParams p = m.net.rnn->forward(feed.unsqueeze(0), options.stateful ? &state : nullptr);
    const int64_t last = feed.size(0) - 1;
    std::vector<float> w = to_vector(torch::softmax(p.logits[0][last], -1));
    int64_t k = 0;
    if (options.temperature <= 0.0f) {
      k = std::max_element(w.begin(), w.end()) - w.begin();
    } else {
      std::discrete_distribution<int64_t> pick(w.begin(), w.end());
      k = pick(rng);
    }
    torch::Tensor mean = p.means[0][last][k];  // (n*Dm)
    torch::Tensor next = mean;
    if (options.temperature > 0.0f) {
      torch::Tensor sigma = p.log_sigma[0][last][k].exp();  // () or (n*Dm)
      std::vector<float> eps(size_t(n * dm));
      for (float& e : eps) e = normal(rng);
      torch::Tensor noise = torch::from_blob(eps.data(), {n * dm}, torch::kFloat32).to(m.device);
      next = mean + options.temperature * sigma * noise;
    }
    next = next.reshape({n, dm});  // (n, Dm)
    produced.push_back(next);
    made += n;
    if (options.stateful) {
      feed = next;
    } else {
      history = torch::cat({history, next}, 0);
      int64_t take = std::min<int64_t>(history.size(0), lookback);
      feed = history.narrow(0, history.size(0) - take, take);
      if (history.size(0) > 4 * lookback) history = feed.clone();
    }
  }
  (void)K;
  if (produced.empty()) return {};
  torch::Tensor all = torch::cat(produced, 0).narrow(0, 0, options.frames);
  return from_model_space(m, all);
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

std::vector<float> Model::decode_phrase(const float* z) const {
  const Impl& m = *impl_;
  require(m, Family::SeqVae, "decode_phrase");
  torch::NoGradGuard no_grad;
  torch::Tensor zt = from_floats(z, 1, latent(), m.device);
  return to_vector(m.net.seq_vae->decode(zt, seq_len()));
}

}  // namespace choreo
