// The LSTM + MDN (the paper's RNN; models/lstm_mdn.h): trained on sliding windows (the next n
// frames after m) or teacher-forced chunks, self-fed by parallel scheduled sampling, scored by
// the NLL of the frames it predicts.
#include "models/mdn.h"
#include "train/families/family_training.h"

namespace choreo {

namespace {

bool travels(const LossSetup& s) {
  return s.options.rnn.travel && s.options.rnn.pca <= 0;
}

// A travelling RNN's windows (B, L, P*3), each shifted by its own random horizontal offset in
// ±0.5 canonical units (the static points stay where they are, at 0): the network then learns
// how the dancer moves across the floor, not where in the room each training take stood.
torch::Tensor shifted_on_floor(const torch::Tensor& seq, const LossSetup& s, torch::Generator& gen) {
  const int64_t B = seq.size(0), P = seq.size(2) / 3;
  auto [a, b] = horizontal_axes(s.pipeline.up);
  torch::Tensor r = torch::rand({B, 2}, gen) - 0.5;  // (B, 2)
  torch::Tensor off = torch::zeros({B, 1, 1, 3});
  off.select(3, a).copy_(r.select(1, 0).view({B, 1, 1}));
  off.select(3, b).copy_(r.select(1, 1).view({B, 1, 1}));
  torch::Tensor moves = torch::ones({1, 1, P, 1});
  for (int p : s.pipeline.static_points) moves[0][0][p][0] = 0.0f;
  off = (off * moves).to(seq.device());  // (B, 1, P, 3)
  return (seq.view({B, seq.size(1), P, 3}) + off).view(seq.sizes());
}

// Parallel scheduled sampling: a no-grad pass predicts every frame from the ones before it;
// frames 1.. of x are then replaced, each with probability options.rnn.self_feed, by that
// prediction. x (B, T, Dm) -> (B, T, Dm).
torch::Tensor self_fed(const Network& net, const LossSetup& s, const torch::Tensor& x,
                       torch::Generator& gen) {
  const double p = s.options.rnn.self_feed;
  if (p <= 0 || x.size(1) < 2) return x;
  const int64_t B = x.size(0), T = x.size(1), D = x.size(2);
  torch::Tensor predicted;
  {
    torch::NoGradGuard no_grad;
    predicted = mdn_likely_mean(net.rnn->forward(x)).narrow(-1, 0, D);  // (B, T, D): frame t+1
  }
  torch::Tensor pick = (torch::rand({B, T - 1, 1}, gen) < p).to(x.device());  // (B, T-1, 1)
  torch::Tensor tail = torch::where(pick, predicted.narrow(1, 0, T - 1), x.narrow(1, 1, T - 1));
  return torch::cat({x.narrow(1, 0, 1), tail}, 1);
}

// RNN on sliding windows: context (B, m, D), target the next n frames flattened (B, n*D).
// With a generator, the context is self-fed (training); without, it is the data (validation).
torch::Tensor rnn_window_nll(const Network& net, const LossSetup& s, const torch::Tensor& seq_in,
                             torch::Generator* gen = nullptr) {
  const int64_t m = s.options.rnn.lookback, n = s.options.rnn.predict, B = seq_in.size(0);
  torch::Tensor seq = gen && travels(s) ? shifted_on_floor(seq_in, s, *gen) : seq_in;
  torch::Tensor x = seq.narrow(1, 0, m);                         // (B, m, D)
  if (gen) x = self_fed(net, s, x, *gen);
  torch::Tensor target = seq.narrow(1, m, n).reshape({B, -1});   // (B, n*D)
  MdnParams p = net.rnn->forward(x);
  MdnParams last{p.logits.select(1, m - 1), p.means.select(1, m - 1), p.log_sigma.select(1, m - 1)};
  return mdn_nll(last, target) / double(n);  // (B) per predicted frame
}

torch::Tensor train_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                         const torch::Tensor& starts, uint64_t seed, long long step) {
  const ModelOptions& o = s.options;
  const int64_t B = starts.size(0);
  auto gen = step_generator(seed, step);
  if (o.rnn.mode == RnnMode::Windows) {
    torch::Tensor windows = gather_windows(data, starts, o.rnn.lookback + o.rnn.predict);
    return rnn_window_nll(net, s, mirrored_half(windows, s, seed, step), &gen).mean();
  }
  const int64_t T = o.rnn.chunk, n = o.rnn.predict;
  torch::Tensor seq = mirrored_half(gather_windows(data, starts, T + n), s, seed, step);  // (B, T+n, D)
  if (travels(s)) seq = shifted_on_floor(seq, s, gen);
  torch::Tensor x = self_fed(net, s, seq.narrow(1, 0, T), gen);  // (B, T, D)
  // Target at step t: frames t+1 .. t+n, flattened.        (B, T, n*D)
  torch::Tensor target = seq.narrow(1, 1, T + n - 1).unfold(1, n, 1).transpose(2, 3).reshape({B, T, -1});
  return (mdn_nll(net.rnn->forward(x), target) / double(n)).mean();
}

torch::Tensor val_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                       const torch::Tensor& starts) {
  const ModelOptions& o = s.options;
  return rnn_window_nll(net, s, gather_windows(data, starts, o.rnn.lookback + o.rnn.predict)).mean();
}

// The NLL of each window's n frames, and the MPJPE of the most likely component's mean against
// the frames that came.
void score(const EvalData& d, const torch::Tensor& st, EvalSums& sums) {
  const ModelImpl& m = d.model;
  const ModelOptions& o = m.meta.options;
  const int64_t B = st.size(0), mm = o.rnn.lookback, n = o.rnn.predict;
  sums.nll += val_loss(m.net, d.setup, d.model_space, st).item<double>() * B;
  torch::Tensor seq = gather_windows(d.model_space, st, mm + n);  // (B, m+n, Dm)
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
  torch::Tensor truth = gather_windows(d.canonical, st + mm, n).reshape({B * n, -1});
  sums.point_error += point_error_sum(predicted, truth).item<double>();
  sums.frames += B * n;
}

TrainingWindows windows(const ModelOptions& o) {
  const LstmMdnOptions& r = o.rnn;
  TrainingWindows w;
  // Validation is always on sliding windows (m context frames, the next n), so that both
  // training modes are judged by the same number.
  w.val_length = r.lookback + r.predict;
  if (r.mode == RnnMode::Windows) {
    w.length = r.lookback + r.predict;
  } else {
    w.length = r.chunk + r.predict;
    w.stride = r.chunk;
  }
  return w;
}

}  // namespace

// extern: named by train/families/families.cpp.
extern const FamilyTraining kRnnTraining = {
    .family = Family::Rnn,
    .epochs = [](const ModelOptions& o) { return o.rnn.epochs; },
    .batch = [](const ModelOptions& o) { return o.rnn.batch; },
    .lr_at = [](const ModelOptions& o, long long, long long) { return o.rnn.lr; },
    .windows = windows,
    .frames_per_window =
        [](const ModelOptions& o) -> long long {
          return o.rnn.mode == RnnMode::Windows ? o.rnn.lookback : o.rnn.chunk;
        },
    // The recurrent product 2·B·4H·H per timestep (the input product is batched over time).
    .step_gemm_mflop =
        [](const ModelOptions& o, int) { return 2.0 * o.rnn.batch * 4.0 * o.rnn.hidden * o.rnn.hidden / 1e6; },
    .training_loss = train_loss,
    .validation_loss = val_loss,
    .score = score,
    .reports_nll = true,
    .feeds_itself = true,
};

}  // namespace choreo
