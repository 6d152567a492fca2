// LstmVaeDecoder on ATen's BLAS entry points (addmm/addmv out= into fixed buffers), which reach
// the same OpenBLAS LibTorch links; gate order and equations are torch's (i, f, g, o).
#include "models/lstm_decode.h"

#include <cmath>
#include <cstring>

#include "motion/error.h"

namespace choreo {

namespace {

constexpr int64_t kTimeChannels = 3;  // seq_vae.cpp's decoder clock: t/l, sin 2πt/l, cos 2πt/l

torch::Tensor cpu_copy(const torch::Tensor& t) { return t.detach().to(torch::kFloat32).contiguous().clone(); }

}  // namespace

LstmVaeDecoder::LstmVaeDecoder(SeqVaeImpl& vae) {
  if (vae.options.arch != "lstm" || !vae.dec_lstm)
    throw Error(ErrorKind::Unsupported, "fast VAE decoder: only the LSTM decoder is supported");
  if (!vae.dec_dense->weight.device().is_cpu())
    throw Error(ErrorKind::Unsupported, "fast VAE decoder: the model is not on the CPU");
  const auto& o = vae.dec_lstm->options;
  if (o.bidirectional() || o.proj_size() > 0 || !o.bias())
    throw Error(ErrorKind::Unsupported, "fast VAE decoder: bidirectional, projected or bias-free LSTMs are not supported");
  torch::NoGradGuard no_grad;
  dense_width_ = vae.dec_dense->weight.size(0);
  time_input_ = vae.options.time_input;
  dense_w_ = cpu_copy(vae.dec_dense->weight);
  dense_b_ = cpu_copy(vae.dec_dense->bias);
  auto params = vae.dec_lstm->named_parameters();
  for (int64_t k = 0; k < o.num_layers(); ++k) {
    const std::string s = std::to_string(k);
    Layer l;
    l.hidden = o.hidden_size();
    l.input = k == 0 ? o.input_size() : o.hidden_size();
    l.w_ih = cpu_copy(params["weight_ih_l" + s]);
    l.w_hh = cpu_copy(params["weight_hh_l" + s]);
    l.bias = cpu_copy(params["bias_ih_l" + s] + params["bias_hh_l" + s]);
    layers_.push_back(std::move(l));
  }
  out_w_ = cpu_copy(vae.out->weight);
  out_b_ = cpu_copy(vae.out->bias);
}

torch::Tensor LstmVaeDecoder::run_layer(const Layer& layer, const torch::Tensor& pre) {
  const int64_t B = pre.size(0), L = pre.size(1), H = layer.hidden, G = 4 * H;
  TORCH_CHECK(pre.stride(2) == 1, "fast VAE decoder: the input product's rows must be contiguous");
  const float* pre_data = pre.data_ptr<float>();
  const int64_t pre_b = pre.stride(0), pre_t = pre.stride(1);
  torch::Tensor hs = torch::empty({B, L, H}, torch::kFloat32);  // (B, L, H)
  torch::Tensor gates = torch::empty({B, G}, torch::kFloat32);  // (B, 4H)
  torch::Tensor h = torch::zeros({B, H}, torch::kFloat32);      // (B, H) the previous step's
  torch::Tensor c_t = torch::zeros({B, H}, torch::kFloat32);  // (B, H) the cell
  torch::Tensor tc = torch::empty({B, H}, torch::kFloat32);   // (B, H) tanh of the cell
  float* c = c_t.data_ptr<float>();
  const float* tcp = tc.data_ptr<float>();
  torch::Tensor g1 = gates.view({B * G}), h1 = h.view({B * H});  // used only at B = 1
  torch::Tensor w_hh_t = layer.w_hh.t();
  float* g = gates.data_ptr<float>();
  float* hp = h.data_ptr<float>();
  float* out = hs.data_ptr<float>();
  for (int64_t t = 0; t < L; ++t) {
    for (int64_t b = 0; b < B; ++b)
      std::memcpy(g + b * G, pre_data + b * pre_b + t * pre_t, sizeof(float) * G);
    if (t > 0) {  // h = 0 before the first step
      if (B == 1)
        at::addmv_out(g1, g1, layer.w_hh, h1);  // (4H) += W_hh h
      else
        at::addmm_out(gates, gates, h, w_hh_t);  // (B, 4H) += h W_hh^T
    }
    // sigmoid(x) = (1 + tanh(x/2)) / 2, so one vectorised tanh covers all four gates: glibc's
    // scalar tanhf took as long as the GEMVs.
    for (int64_t b = 0; b < B; ++b) {
      float* gb = g + b * G;
      for (int64_t j = 0; j < 2 * H; ++j) gb[j] *= 0.5f;      // i, f
      for (int64_t j = 3 * H; j < G; ++j) gb[j] *= 0.5f;      // o
    }
    at::tanh_(gates);
    for (int64_t b = 0; b < B; ++b) {
      const float* gb = g + b * G;
      float* cb = c + b * H;
      for (int64_t j = 0; j < H; ++j) {
        const float i = 0.5f + 0.5f * gb[j];
        const float f = 0.5f + 0.5f * gb[H + j];
        cb[j] = f * cb[j] + i * gb[2 * H + j];  // c' = f*c + i*g
      }
    }
    at::tanh_out(tc, c_t);
    for (int64_t b = 0; b < B; ++b) {
      const float* gb = g + b * G;
      const float* tb = tcp + b * H;
      float* hb = hp + b * H;
      float* ob = out + (b * L + t) * H;
      for (int64_t j = 0; j < H; ++j) {
        const float hn = (0.5f + 0.5f * gb[3 * H + j]) * tb[j];  // h' = o*tanh(c')
        hb[j] = hn;
        ob[j] = hn;
      }
    }
  }
  return hs;
}

torch::Tensor LstmVaeDecoder::decode(const torch::Tensor& z, int64_t length) const {
  torch::NoGradGuard no_grad;
  TORCH_CHECK(z.dim() == 2 && z.size(1) == dense_w_.size(1), "fast VAE decoder: z must be (B, ",
              dense_w_.size(1), ")");
  const torch::Tensor zc = z.to(torch::kFloat32).contiguous();
  const int64_t B = zc.size(0), L = length, E = dense_width_;
  const torch::Tensor e = torch::relu(torch::addmm(dense_b_, zc, dense_w_.t()));  // (B, E)
  torch::Tensor x;  // (B, L, H) the layer below's h at every step
  for (size_t k = 0; k < layers_.size(); ++k) {
    const Layer& l = layers_[k];
    const int64_t G = 4 * l.hidden;
    torch::Tensor pre;  // (B, L, 4H)
    if (k == 0) {
      // Layer 0 reads dense(z) at every step: its product is one row per phrase.
      const torch::Tensor row = torch::addmm(l.bias, e, l.w_ih.narrow(1, 0, E).t());  // (B, 4H)
      if (time_input_) {
        // The clock as SeqVaeImpl::decode builds it; its product is the same for every phrase.
        torch::Tensor t = torch::arange(L, e.options()) / double(L);
        torch::Tensor clock = torch::stack({t, torch::sin(2 * M_PI * t), torch::cos(2 * M_PI * t)}, 1);  // (L, 3)
        const torch::Tensor tick = torch::mm(clock, l.w_ih.narrow(1, E, kTimeChannels).t());  // (L, 4H)
        pre = row.unsqueeze(1) + tick.unsqueeze(0);
      } else {
        pre = row.unsqueeze(1).expand({B, L, G});
      }
    } else {
      pre = torch::addmm(l.bias, x.view({B * L, l.input}), l.w_ih.t()).view({B, L, G});
    }
    x = run_layer(l, pre);
  }
  const int64_t H = layers_.back().hidden;
  return torch::addmm(out_b_, x.view({B * L, H}), out_w_.t()).view({B, L, out_w_.size(0)});  // (B, L, D)
}

}  // namespace choreo
