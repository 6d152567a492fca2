// Inference-only decoder of the LSTM sequence VAE (arch "lstm"), for the studio's σ slider and
// `choreo sample`/`vary`: the same function as SeqVaeImpl::decode, to float rounding, in about
// half the time at batch 1. The module's decoder spends most of a phrase in per-timestep
// dispatch and in layer 0's input product, which it computes for all l steps although layer 0
// reads the same dense(z) at every step. Here each layer's input product is one GEMM over the
// whole phrase (layer 0's is one row, plus the clock's 3 channels when time_input), and each
// timestep is one GEMV/GEMM of W_hh with h into a preallocated buffer, then the gates through two
// vectorised tanh calls (sigmoid written as a tanh). Weights are copied from the module once; decode() allocates its
// own buffers, so one decoder may serve several threads. Internal to choreo_ml (LibTorch).
//
//   LstmVaeDecoder fast(*vae);                   // vae: a SeqVae with arch "lstm", on the CPU
//   torch::Tensor x = fast.decode(z, /*length=*/128);  // (B, Z) -> (B, L, D), as vae->decode
//
// Legend: B batch, L phrase length, D dims, H LSTM width, E dense width, Z latent.
#pragma once

#include <torch/torch.h>

#include <vector>

#include "models/seq_vae.h"

namespace choreo {

class LstmVaeDecoder {
 public:
  // Throws choreo::Error (Unsupported) for a conv VAE or one whose weights are not on the CPU.
  explicit LstmVaeDecoder(SeqVaeImpl& vae);

  // (B, Z) float32 on the CPU -> (B, L, D)
  torch::Tensor decode(const torch::Tensor& z, int64_t length) const;

 private:
  struct Layer {
    int64_t input = 0, hidden = 0;
    torch::Tensor w_ih;  // (4H, input)
    torch::Tensor w_hh;  // (4H, H)
    torch::Tensor bias;  // (4H): b_ih + b_hh
  };
  // Runs one layer over the phrase. pre: (B, L, 4H) its input product plus biases (any
  // strides); returns its h at every step, (B, L, H).
  static torch::Tensor run_layer(const Layer& layer, const torch::Tensor& pre);

  int64_t dense_width_ = 0;
  bool time_input_ = false;
  torch::Tensor dense_w_, dense_b_;  // (E, Z), (E)
  std::vector<Layer> layers_;
  torch::Tensor out_w_, out_b_;  // (D, H), (D)
};

}  // namespace choreo
