#include "train/losses.h"

#include <ATen/CPUGeneratorImpl.h>

#include <algorithm>
#include <cmath>

#include "models/mdn.h"

namespace choreo {

torch::Tensor gather_windows(const torch::Tensor& data, const torch::Tensor& starts,
                             int64_t length) {
  torch::Tensor offsets = torch::arange(length, starts.options());             // (L)
  torch::Tensor idx = (starts.unsqueeze(1) + offsets.unsqueeze(0)).reshape(-1);  // (B*L)
  return data.index_select(0, idx).view({starts.size(0), length, data.size(1)});  // (B, L, D)
}

torch::Tensor model_space_rows(const torch::Tensor& canonical, const std::optional<Pca>& pca,
                               const float* steps, float gain) {
  const int64_t rows = canonical.size(0);
  torch::Tensor data = canonical;
  if (pca) {
    std::vector<float> codes = pca->transform(canonical.data_ptr<float>(), int(rows));
    data = torch::from_blob(codes.data(), {rows, pca->components}, torch::kFloat32).clone();
  }
  if (steps) {
    std::vector<float> with = with_steps(data.data_ptr<float>(), rows, int(data.size(1)), steps, gain);
    data = torch::from_blob(with.data(), {rows, data.size(1) + 2}, torch::kFloat32).clone();
  }
  return data;
}

double vae_resolution_canonical(const SeqVaeOptions& o, const PipelineState& p) {
  double mm = millimetres_per_unit(p.unit);
  if (mm <= 0) return o.resolution_mm * 1e-3;  // unknown unit: 1/1000 of the canonical cube
  return o.resolution_mm / mm * p.scale;
}

double vae_beta_at(const SeqVaeOptions& o, long long step, long long total_steps) {
  const double warmup = o.kl_warmup * double(total_steps);
  if (warmup <= 0) return o.beta;
  return o.beta * std::min(1.0, double(step) / warmup);
}

void enable_mirror(LossSetup& s, const std::vector<int>& partners) {
  const int64_t P = int64_t(partners.size()), D = 3 * P;
  std::vector<int64_t> index(D);
  std::vector<float> sign(D, 1.0f), offset(D, 0.0f);
  const auto& still = s.pipeline.static_points;
  auto is_static = [&](int p) { return std::find(still.begin(), still.end(), p) != still.end(); };
  for (int p = 0; p < P; ++p) {
    const int from = is_static(p) || is_static(partners[p]) ? p : partners[p];
    for (int c = 0; c < 3; ++c) index[3 * p + c] = 3 * from + c;
    if (is_static(p)) continue;
    // x is the lateral axis whichever way is up (axes.h: forward is +z or -y). In room units
    // x -> -x; canonical x = (room x - shift) * scale, so canonical x -> -x - 2 * shift * scale.
    sign[3 * p] = -1.0f;
    offset[3 * p] = float(-2.0 * s.pipeline.shift[0] * s.pipeline.scale);
  }
  s.mirror_index = torch::tensor(index, torch::kInt64);
  s.mirror_sign = torch::tensor(sign);
  s.mirror_offset = torch::tensor(offset);
}

torch::Tensor mirror_windows(const torch::Tensor& x, const LossSetup& s) {
  const torch::Device d = x.device();
  return x.index_select(-1, s.mirror_index.to(d)) * s.mirror_sign.to(d) + s.mirror_offset.to(d);
}

torch::Tensor replay_at_speed(const torch::Tensor& windows, int64_t L, const torch::Tensor& speed) {
  const int64_t B = windows.size(0), W = windows.size(1), D = windows.size(2);
  torch::Tensor t = (torch::arange(L, torch::kFloat32).unsqueeze(0) * speed.to(torch::kCPU).view({B, 1}))
                        .clamp_max(double(W - 1));                               // (B, L)
  torch::Tensor lo = t.floor().to(torch::kInt64).clamp_max(W - 2);               // (B, L)
  torch::Tensor frac = (t - lo.to(torch::kFloat32)).unsqueeze(2).to(windows.device());  // (B, L, 1)
  lo = lo.to(windows.device()).unsqueeze(2).expand({B, L, D});
  torch::Tensor a = windows.gather(1, lo), b = windows.gather(1, lo + 1);
  return a + (b - a) * frac;
}

int time_warped_window(const SeqVaeOptions& o) {
  if (o.time_warp <= 1.0) return o.seq_len;
  return int(std::ceil((o.seq_len - 1) * o.time_warp)) + 1;
}

torch::Generator step_generator(uint64_t seed, long long step) {
  return at::make_generator<at::CPUGeneratorImpl>(seed * 6364136223846793005ull +
                                                   uint64_t(step) * 1442695040888963407ull + 1);
}

torch::Tensor mirrored_half(const torch::Tensor& x, const LossSetup& s, uint64_t seed, long long step) {
  if (!s.mirror_index.defined()) return x;
  auto gen = step_generator(seed ^ 0x5DEECE66Dull, step);
  std::vector<int64_t> shape(x.dim(), 1);
  shape[0] = x.size(0);
  torch::Tensor flip = (torch::rand({x.size(0)}, gen) < 0.5).view(shape).to(x.device());
  return torch::where(flip, mirror_windows(x, s), x);
}

torch::Tensor point_error_sum(const torch::Tensor& a, const torch::Tensor& b) {
  return (a - b).reshape({-1, 3}).norm(2, 1).sum();
}

torch::Tensor played_backwards(const torch::Tensor& x, double fraction, uint64_t seed, long long step) {
  auto gen = step_generator(seed ^ 0xC2B2AE3D27D4EB4Full, step);  // its own: other draws stay
  torch::Tensor back = (torch::rand({x.size(0)}, gen) < fraction).view({x.size(0), 1, 1});
  return torch::where(back.to(x.device()), x.flip({1}), x);  // (B, L, D)
}

torch::Tensor with_noise(const torch::Tensor& x, double sd, uint64_t seed, long long step) {
  auto gen = step_generator(seed ^ 0x9E3779B97F4A7C15ull, step);
  return x + sd * torch::randn(x.sizes(), gen).to(x.device());
}

}  // namespace choreo
