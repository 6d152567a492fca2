// An LSTM stack with its own backward pass (backpropagation through time written out), run on
// the weights of a torch::nn::LSTM, so model files and the CUDA path keep LibTorch's module.
//
// Why not LibTorch's own LSTM on the CPU: its backward is autograd over every time step's
// operations, so each of the l steps of each layer adds a small weight-gradient product and a
// dozen tiny nodes; here the sequential part is one (B x 4H)·(4H x H) product per step, and the
// weight gradients of the whole phrase are one large product per layer after the loop. That
// also lets the products run in bfloat16 (oneDNN's AVX512_BF16 kernels) with fp32 gates, cell
// state and weights, which LibTorch 1.13's CPU autocast cannot do for its fused LSTM.
//
//   torch::Tensor h = lstm_bptt(dec_lstm, x, LstmMath::Bf16);               // x (B, L, In)
//   torch::Tensor h = lstm_bptt_repeated(dec_lstm, e, 128, LstmMath::Fp32);  // e (B, In) every step
//
// Both return the last layer's hidden states (B, L, H), like torch::nn::LSTM with batch_first.
// Zero initial state, unidirectional, no projection or dropout (what the sequence VAE uses).
#pragma once

#include <torch/torch.h>

namespace choreo {

// The precision of the matrix products; gates, cell state, weights and gradients stay fp32.
enum class LstmMath { Fp32, Bf16 };

// Whether this CPU multiplies bfloat16 matrices in hardware (AVX512_BF16 or AMX): elsewhere a
// bf16 product is emulated and slower than fp32.
bool cpu_has_bf16_matmul();

torch::Tensor lstm_bptt(const torch::nn::LSTM& lstm, const torch::Tensor& x, LstmMath math);

// The same stack reading one input vector at every one of `length` steps (the VAE decoder's
// dense(z)): the first layer's input product is made once per phrase instead of once per step.
torch::Tensor lstm_bptt_repeated(const torch::nn::LSTM& lstm, const torch::Tensor& x,
                                 int64_t length, LstmMath math);

}  // namespace choreo
