#include "train/evaluate.h"

#include <fmt/format.h>
#include <torch/torch.h>

#include <thread>

#include "models/lstm_bptt.h"  // cpu_has_bf16_matmul
#include "models/mdn.h"
#include "models/model.h"
#include "models/model_impl.h"
#include "models/network.h"
#include "motion/error.h"
#include "preprocess/windows.h"
#include "train/corpus.h"
#include "train/losses.h"
#include "train/thread_policy.h"

namespace choreo {

nlohmann::json EvalResult::to_json() const {
  nlohmann::json j = {{"family", choreo::to_string(family)},
                      {"frames", frames},
                      {"windows", windows},
                      {"mpjpe", mpjpe},
                      {"mpjpe_mm", mpjpe_mm ? nlohmann::json(*mpjpe_mm) : nlohmann::json(nullptr)},
                      {"nll", nll ? nlohmann::json(*nll) : nlohmann::json(nullptr)},
                      {"unit", unit}};
  if (encoder_mpjpe) {
    j["encoder_mpjpe"] = *encoder_mpjpe;
    j["encoder_mpjpe_mm"] = encoder_mpjpe_mm ? nlohmann::json(*encoder_mpjpe_mm) : nlohmann::json(nullptr);
  }
  return j;
}

namespace {

// Mean over frames and points of the Euclidean error, canonical (N, P*3) tensors.
torch::Tensor point_error_sum(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).reshape({-1, 3}).norm(2, 1).sum();
}

}  // namespace

EvalResult evaluate_model(const EvalRequest& req) {
  Model model = Model::load(req.model, req.device);
  const ModelImpl& m = ModelInternals::of(model);
  const ModelOptions& o = m.meta.options;
  // Evaluation batches are large (thousands of windows at once): every idle core pays, in the
  // pool that does the model's products (the other one thread, as in training). The busy cores
  // are sampled (200 ms) only when no count was asked for.
  ThreadChoice threads;
  threads.pool = compute_pool(o, cpu_has_bf16_matmul());
  if (req.threads > 0) {
    threads.threads = req.threads;
  } else {
    const ThreadMachine machine = current_machine();
    threads.threads = std::max(1, machine.cores - machine.busy_cores);
  }
  set_compute_threads(threads.torch_threads(), threads.blas_threads());
  Corpus corpus = load_corpus(req.data, req.read, m.meta.pipeline.options, &m.meta.pipeline);
  torch::NoGradGuard no_grad;

  torch::Tensor canon =
      torch::from_blob(corpus.data.data(), {corpus.rows, corpus.dims}, torch::kFloat32).clone();
  torch::Tensor data = canon;
  if (m.meta.pca) {
    std::vector<float> codes = m.meta.pca->transform(corpus.data.data(), int(corpus.rows));
    data = torch::from_blob(codes.data(), {corpus.rows, m.meta.pca->components}, torch::kFloat32)
               .clone();
  }
  if (m.meta.travels()) {
    const std::vector<float> steps = corpus_travel_steps(corpus, m.meta.travel_point);
    std::vector<float> rows = with_steps(data.data_ptr<float>(), corpus.rows, int(data.size(1)),
                                         steps.data(), m.meta.travel_gain);
    data = torch::from_blob(rows.data(), {corpus.rows, data.size(1) + 2}, torch::kFloat32).clone();
  }
  canon = canon.to(m.device);
  data = data.to(m.device);

  int length = 1, stride = 1;
  if (o.family == Family::Rnn) length = o.rnn.lookback + o.rnn.predict;
  if (o.family == Family::SeqVae) length = stride = o.seq_vae.seq_len;
  double val = req.all_frames ? 0.0 : o.common.val_split;
  WindowSplit split = split_windows(corpus.frames_per_take, length, stride, val);
  std::vector<Window> windows = req.all_frames ? split.train : split.validation;
  if (windows.empty())
    throw_bad_input(corpus.files.front(),
                    fmt::format("no {} window of {} frames to evaluate", req.all_frames ? "" : "held-out",
                                length));
  std::vector<int64_t> s;
  for (const Window& w : windows) s.push_back(corpus.offsets[size_t(w.take)] + w.start);
  torch::Tensor starts = torch::tensor(s, torch::kInt64).to(m.device);

  EvalResult r;
  r.family = o.family;
  r.windows = starts.size(0);
  r.unit = to_string(m.meta.pipeline.unit);
  double err_sum = 0.0, nll_sum = 0.0, encoder_err_sum = 0.0;
  const bool refines = o.family == Family::SeqVae && o.seq_vae.refine_steps > 0;
  long long frames = 0;
  LossSetup setup{o, m.meta.pipeline, m.dims, data.size(1)};
  const int64_t kBatch = 512;
  for (int64_t i = 0; i < starts.size(0); i += kBatch) {
    torch::Tensor st = starts.narrow(0, i, std::min(kBatch, starts.size(0) - i));
    const int64_t B = st.size(0);
    switch (o.family) {
      case Family::PoseAe: {
        torch::Tensor x = canon.index_select(0, st);  // (B, D)
        err_sum += point_error_sum(m.net.pose_ae->forward(x), x).item<double>();
        frames += B;
        break;
      }
      case Family::SeqVae: {
        const int64_t L = o.seq_vae.seq_len;
        torch::Tensor x = gather_windows(canon, st, L);  // (B, L, D)
        // The latent vary and the studio would use (infer), and for a refining model the
        // encoder's own beside it.
        auto [guess, logvar] = m.net.seq_vae->encode(x);
        if (refines) encoder_err_sum += point_error_sum(m.net.seq_vae->decode(guess, L), x).item<double>();
        torch::Tensor mu = m.net.seq_vae->refine(
            x, guess, logvar, vae_recon_sigma_canonical(o.seq_vae, m.meta.pipeline));
        err_sum += point_error_sum(m.net.seq_vae->decode(mu, L), x).item<double>();
        frames += B * L;
        break;
      }
      case Family::Rnn: {
        const int64_t mm = o.rnn.lookback, n = o.rnn.predict;
        nll_sum += validation_loss(m.net, setup, data, st).item<double>() * B;
        torch::Tensor seq = gather_windows(data, st, mm + n);  // (B, m+n, Dm)
        MdnParams p = m.net.rnn->forward(seq.narrow(1, 0, mm));
        torch::Tensor best = p.logits.select(1, mm - 1).argmax(-1);  // (B)
        torch::Tensor means = p.means.select(1, mm - 1);               // (B, K, n*Dm)
        torch::Tensor pick = means.gather(1, best.view({B, 1, 1}).expand({B, 1, means.size(2)}))
                                 .reshape({B * n, -1});  // (B*n, Dm)
        torch::Tensor predicted;
        if (m.meta.pca) {
          std::vector<float> back = from_model_space(m, pick);
          predicted = torch::from_blob(back.data(), {B * n, m.dims}, torch::kFloat32).clone().to(m.device);
        } else {
          predicted = pick.narrow(1, 0, m.dims);  // a travelling RNN's centre steps follow
        }
        torch::Tensor truth = gather_windows(canon, st + mm, n).reshape({B * n, -1});
        err_sum += point_error_sum(predicted, truth).item<double>();
        frames += B * n;
        break;
      }
    }
  }
  r.frames = frames;
  // canonical = (source - shift) * scale: distances in source units are canonical / scale.
  r.mpjpe = err_sum / (double(frames) * m.points) / m.meta.pipeline.scale;
  if (refines) r.encoder_mpjpe = encoder_err_sum / (double(frames) * m.points) / m.meta.pipeline.scale;
  double mm = millimetres_per_unit(m.meta.pipeline.unit);
  if (mm > 0) r.mpjpe_mm = r.mpjpe * mm;
  if (mm > 0 && r.encoder_mpjpe) r.encoder_mpjpe_mm = *r.encoder_mpjpe * mm;
  if (o.family == Family::Rnn) r.nll = nll_sum / double(r.windows);
  return r;
}

}  // namespace choreo
