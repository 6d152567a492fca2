// choreo-generate-bench: generation speed for docs/generation.md (not a test; timings vary with
// machine load). At the paper's RNN sizes (3 LSTM layers x 512, D = 53*3 = 159, K = 3 mixtures,
// random weights) it measures, in the same run:
//   plain   a step-by-step loop over LibTorch's LSTM module + MDN head (state carried)
//   fast    choreo's RnnSampler (FastLstm: fused GEMV/GEMM per layer, preallocated buffers)
// at batch 1 and batch 64, and the time of one 128-frame sequence-VAE variation (3 x 384, latent
// 256): encode the phrase, add noise, decode.
// Usage: choreo-generate-bench [--frames N] [--threads T] [--only vae]
#include <fmt/format.h>
#include <torch/torch.h>

#include <chrono>
#include <cstring>
#include <string>

#include "models/lstm_decode.h"
#include "models/lstm_mdn.h"
#include "models/network.h"
#include "models/rnn_sampler.h"
#include "models/seq_vae.h"

using namespace choreo;
using Clock = std::chrono::steady_clock;

namespace {

double seconds_since(Clock::time_point t0) {
  return std::chrono::duration<double>(Clock::now() - t0).count();
}

// The plain loop: what generation looks like when written directly against the torch modules.
double plain_ms_per_frame(LstmMdnImpl& net, int batch, int frames) {
  torch::NoGradGuard no_grad;
  const int64_t D = net.dims;
  torch::Tensor x = torch::zeros({batch, 1, D});
  std::optional<LstmState> state;
  auto run = [&](int n) {
    for (int f = 0; f < n; ++f) {
      MdnParams p = net.forward(x, &state);
      torch::Tensor k = torch::multinomial(torch::softmax(p.logits.select(1, 0), -1), 1);  // (B, 1)
      torch::Tensor mean = p.means.select(1, 0).gather(1, k.unsqueeze(-1).expand({batch, 1, D})).squeeze(1);
      torch::Tensor sigma = p.log_sigma.select(1, 0).gather(1, k).exp();                       // (B, 1)
      x = (mean + sigma * torch::randn_like(mean)).unsqueeze(1);
    }
  };
  run(5);
  auto t0 = Clock::now();
  run(frames);
  return 1e3 * seconds_since(t0) / frames;
}

double fast_ms_per_frame(LstmMdnImpl& net, int batch, int frames, bool stateful, int lookback) {
  RnnSampler s(net);
  const int D = s.dims();
  std::vector<float> seed(size_t(batch) * lookback * D, 0.0f);
  std::vector<std::mt19937_64> rngs;
  for (int b = 0; b < batch; ++b) rngs.emplace_back(b);
  MdnSampling m;
  s.rollout(seed.data(), batch, lookback, 5, lookback, stateful, m, rngs);
  auto t0 = Clock::now();
  s.rollout(seed.data(), batch, lookback, frames, lookback, stateful, m, rngs);
  return 1e3 * seconds_since(t0) / frames;
}

}  // namespace

int main(int argc, char** argv) {
  int frames = 200, threads = 1;
  bool vae_only = false;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--frames")) frames = std::stoi(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--only")) vae_only = !std::strcmp(argv[i + 1], "vae");
    else if (!std::strcmp(argv[i], "--threads")) threads = std::stoi(argv[i + 1]);
  }
  set_compute_threads(threads);  // torch and OpenBLAS alike
  torch::manual_seed(0);
  LstmMdnOptions o;  // the paper preset: 3 x 512, K = 3, n = 1, m = 10
  LstmMdn net(/*dims=*/159, o);
  if (!vae_only) {
    net->eval();
    fmt::print("LSTM+MDN {} x {}, D = 159, K = {}, {} thread(s), {} frames per measurement\n", o.layers,
               o.hidden, o.mixtures, threads, frames);
    fmt::print("{:>6} {:>16} {:>16} {:>12} {:>14}\n", "batch", "plain ms/frame", "fast ms/frame",
               "speed-up", "fast frames/s");
    for (int batch : {1, 64}) {
      const int n = batch == 1 ? frames : std::max(20, frames / 4);
      const double plain = plain_ms_per_frame(*net, batch, n);
      const double fast = fast_ms_per_frame(*net, batch, n, /*stateful=*/true, o.lookback);
      fmt::print("{:>6} {:>16.3f} {:>16.3f} {:>11.2f}x {:>14.0f}\n", batch, plain, fast, plain / fast,
                 1e3 * batch / fast);
    }
    const double windowed = fast_ms_per_frame(*net, 1, std::max(20, frames / 5), /*stateful=*/false, o.lookback);
    fmt::print("sliding window (m = {} steps per frame), batch 1: {:.3f} ms/frame\n", o.lookback, windowed);
  }

  SeqVaeOptions v;  // the paper preset: l = 128, 3 x 384, dense 256, latent 256
  SeqVae vae(/*dims=*/159, v);
  vae->eval();
  torch::NoGradGuard no_grad;
  torch::Tensor phrase = torch::randn({1, v.seq_len, 159});
  auto variation = [&] {
    auto [mu, logvar] = vae->encode(phrase);
    torch::Tensor z = mu + 1.0 * torch::randn_like(mu);
    return vae->decode(z, v.seq_len);
  };
  variation();
  const int reps = 5;
  auto t0 = Clock::now();
  for (int r = 0; r < reps; ++r) variation();
  fmt::print("sequence VAE {} x {}, latent {}: one {}-frame variation (encode + noise + decode) {:.1f} ms\n",
             v.layers, v.hidden, v.latent, v.seq_len, 1e3 * seconds_since(t0) / reps);
  // What the studio's σ slider costs once the phrase's encoding is cached (PhraseEncoding).
  torch::Tensor mu = vae->encode(phrase).first;
  auto revary = [&] { return vae->decode(mu + 0.5 * torch::randn_like(mu), v.seq_len); };
  revary();
  t0 = Clock::now();
  for (int r = 0; r < reps; ++r) revary();
  fmt::print("  the same phrase at another sigma, encoding cached (noise + decode): {:.1f} ms\n",
             1e3 * seconds_since(t0) / reps);
  // The same decode through LstmVaeDecoder (models/lstm_decode.h), what Model::decode_phrase uses.
  LstmVaeDecoder fast(*vae);
  auto fast_revary = [&] { return fast.decode(mu + 0.5 * torch::randn_like(mu), v.seq_len); };
  torch::manual_seed(1);
  torch::Tensor a = revary();
  torch::manual_seed(1);
  torch::Tensor b = fast_revary();
  t0 = Clock::now();
  for (int r = 0; r < reps; ++r) fast_revary();
  fmt::print("  the same through the fast decoder: {:.1f} ms (largest difference {:.2g})\n",
             1e3 * seconds_since(t0) / reps, (a - b).abs().max().item<float>());
  return 0;
}
