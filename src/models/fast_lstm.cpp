// FastLstm on ATen's BLAS entry points (addmv_/addmm_ out= into fixed buffers), which reach the
// same OpenBLAS LibTorch links, with the gate nonlinearities fused into one loop.
#include "models/fast_lstm.h"

#include <torch/torch.h>

#include <cmath>
#include <cstring>

#include "motion/error.h"

namespace choreo {

namespace {

inline float sigmoid(float x) { return 1.0f / (1.0f + std::exp(-x)); }

}  // namespace

struct FastLstm::Impl {
  struct Layer {
    int input = 0, hidden = 0;
    at::Tensor w;     // (4H, input + H): [W_ih | W_hh]
    at::Tensor wt;    // w.t(), a view for the batched GEMM
    at::Tensor bias;  // (4H): b_ih + b_hh
    at::Tensor xh;    // (B, input + H): this step's input followed by the previous h
    at::Tensor gates; // (B, 4H)
    at::Tensor c;     // (B, H)
  };
  std::vector<Layer> layers;
  at::Tensor out;  // (B, H) top layer h
  int batch = 0;
};

FastLstm::FastLstm(const std::vector<LstmWeights>& layers) : impl_(std::make_unique<Impl>()) {
  if (layers.empty()) throw_bad_argument("FastLstm: no layers");
  torch::NoGradGuard no_grad;
  for (size_t k = 0; k < layers.size(); ++k) {
    const LstmWeights& L = layers[k];
    const int in = L.input, H = L.hidden;
    if (k > 0 && in != layers[k - 1].hidden)
      throw_bad_argument("FastLstm: layer " + std::to_string(k) + " reads " + std::to_string(in) +
                         " inputs, the layer below has " + std::to_string(layers[k - 1].hidden));
    if (L.w_ih.size() != size_t(4) * H * in || L.w_hh.size() != size_t(4) * H * H ||
        L.b_ih.size() != size_t(4) * H || L.b_hh.size() != size_t(4) * H)
      throw_bad_argument("FastLstm: layer " + std::to_string(k) + " has weights of the wrong size");
    Impl::Layer l;
    l.input = in;
    l.hidden = H;
    l.w = torch::empty({4 * H, in + H}, torch::kFloat32);
    float* w = l.w.data_ptr<float>();
    for (int r = 0; r < 4 * H; ++r) {
      std::memcpy(w + size_t(r) * (in + H), &L.w_ih[size_t(r) * in], sizeof(float) * in);
      std::memcpy(w + size_t(r) * (in + H) + in, &L.w_hh[size_t(r) * H], sizeof(float) * H);
    }
    l.wt = l.w.t();
    l.bias = torch::empty({4 * H}, torch::kFloat32);
    for (int r = 0; r < 4 * H; ++r) l.bias.data_ptr<float>()[r] = L.b_ih[r] + L.b_hh[r];
    impl_->layers.push_back(std::move(l));
  }
  reset(1);
}

FastLstm::FastLstm(FastLstm&&) noexcept = default;
FastLstm& FastLstm::operator=(FastLstm&&) noexcept = default;
FastLstm::~FastLstm() = default;

int FastLstm::input_size() const { return impl_->layers.front().input; }
int FastLstm::hidden_size() const { return impl_->layers.back().hidden; }
int FastLstm::layers() const { return int(impl_->layers.size()); }
int FastLstm::batch() const { return impl_->batch; }

void FastLstm::reset(int batch) {
  if (batch < 1) throw_bad_argument("FastLstm: batch must be >= 1");
  if (batch != impl_->batch) {
    for (auto& l : impl_->layers) {
      l.xh = torch::zeros({batch, l.input + l.hidden}, torch::kFloat32);
      l.gates = torch::empty({batch, 4 * l.hidden}, torch::kFloat32);
      l.c = torch::zeros({batch, l.hidden}, torch::kFloat32);
    }
    impl_->out = torch::zeros({batch, impl_->layers.back().hidden}, torch::kFloat32);
    impl_->batch = batch;
    return;
  }
  for (auto& l : impl_->layers) {
    l.xh.zero_();
    l.c.zero_();
  }
  impl_->out.zero_();
}

void FastLstm::set_state(const float* h, const float* c) {
  const int B = impl_->batch;
  for (size_t k = 0; k < impl_->layers.size(); ++k) {
    auto& l = impl_->layers[k];
    const size_t off = k * size_t(B) * l.hidden;  // every layer has its own H; torch needs equal H
    float* xh = l.xh.data_ptr<float>();
    for (int b = 0; b < B; ++b)
      std::memcpy(xh + size_t(b) * (l.input + l.hidden) + l.input, h + off + size_t(b) * l.hidden,
                  sizeof(float) * l.hidden);
    std::memcpy(l.c.data_ptr<float>(), c + off, sizeof(float) * B * l.hidden);
  }
}

void FastLstm::get_state(float* h, float* c) const {
  const int B = impl_->batch;
  for (size_t k = 0; k < impl_->layers.size(); ++k) {
    const auto& l = impl_->layers[k];
    const size_t off = k * size_t(B) * l.hidden;
    const float* xh = l.xh.data_ptr<float>();
    for (int b = 0; b < B; ++b)
      std::memcpy(h + off + size_t(b) * l.hidden, xh + size_t(b) * (l.input + l.hidden) + l.input,
                  sizeof(float) * l.hidden);
    std::memcpy(c + off, l.c.data_ptr<float>(), sizeof(float) * B * l.hidden);
  }
}

const float* FastLstm::step(const float* x) {
  torch::NoGradGuard no_grad;
  const int B = impl_->batch;
  auto& layers = impl_->layers;
  {
    auto& l0 = layers.front();
    float* xh = l0.xh.data_ptr<float>();
    for (int b = 0; b < B; ++b)
      std::memcpy(xh + size_t(b) * (l0.input + l0.hidden), x + size_t(b) * l0.input,
                  sizeof(float) * l0.input);
  }
  for (size_t k = 0; k < layers.size(); ++k) {
    auto& l = layers[k];
    const int H = l.hidden, W = l.input + H;
    if (B == 1) {
      auto g = l.gates.view({4 * H});
      at::addmv_out(g, l.bias, l.w, l.xh.view({W}));  // (4H) = b + W [x; h]
    } else {
      at::addmm_out(l.gates, l.bias, l.xh, l.wt);  // (B, 4H) = b + [x; h] W^T
    }
    if (B > 1) {
      // Batched: torch's vectorised sigmoid/tanh beat a scalar loop over B*4H gates.
      at::Tensor i = l.gates.narrow(1, 0, H).sigmoid_();
      at::Tensor f = l.gates.narrow(1, H, H).sigmoid_();
      at::Tensor gg = l.gates.narrow(1, 2 * H, H).tanh_();
      at::Tensor o = l.gates.narrow(1, 3 * H, H).sigmoid_();
      l.c.mul_(f).addcmul_(i, gg);                       // c' = f*c + i*g
      at::Tensor h = l.xh.narrow(1, l.input, H);         // this layer's h, read by the next step
      at::tanh_out(h, l.c);
      h.mul_(o);                                         // h' = o*tanh(c')
      if (k + 1 < layers.size())
        layers[k + 1].xh.narrow(1, 0, H).copy_(h);
      else
        impl_->out.copy_(h);
      continue;
    }
    const float* g = l.gates.data_ptr<float>();
    float* c = l.c.data_ptr<float>();
    float* xh = l.xh.data_ptr<float>();
    float* next = k + 1 < layers.size() ? layers[k + 1].xh.data_ptr<float>() : impl_->out.data_ptr<float>();
    const int next_stride = k + 1 < layers.size() ? layers[k + 1].input + layers[k + 1].hidden : H;
    for (int b = 0; b < B; ++b) {
      const float* gb = g + size_t(b) * 4 * H;
      float* cb = c + size_t(b) * H;
      float* hb = xh + size_t(b) * W + l.input;  // this layer's h, read by the next step
      float* nb = next + size_t(b) * next_stride;
      for (int j = 0; j < H; ++j) {
        const float i = sigmoid(gb[j]);
        const float f = sigmoid(gb[H + j]);
        const float gg = std::tanh(gb[2 * H + j]);
        const float o = sigmoid(gb[3 * H + j]);
        const float cn = f * cb[j] + i * gg;
        cb[j] = cn;
        const float h = o * std::tanh(cn);
        hb[j] = h;
        nb[j] = h;
      }
    }
  }
  return impl_->out.data_ptr<float>();
}

}  // namespace choreo
