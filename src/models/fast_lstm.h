// A lean LSTM stack for generation: one timestep at a time, weights packed once, no autograd and
// no allocation per step. LibTorch's nn::LSTM spends most of a single-frame step in dispatch and
// allocation (~1.4 ms for 3 × 512 at batch 1); here each layer is one fused GEMV (batch 1) or
// GEMM (batch > 1) of [W_ih | W_hh] with [x; h] into preallocated buffers, then one pass of
// sigmoid/tanh over the gates. Torch-free header.
//
//   FastLstm lstm(pack_lstm(module));           // models/lstm_pack.h, or LstmWeights by hand
//   lstm.reset(/*batch=*/64);                   // zero state
//   const float* h = lstm.step(x);              // x (B, input) -> top layer's h (B, H)
//
// Gate order and equations are torch's: i, f, g, o; c' = f*c + i*g; h' = o*tanh(c').
#pragma once

#include <memory>
#include <vector>

namespace choreo {

// One layer as torch stores it: weight_ih (4H, input), weight_hh (4H, H), bias_ih, bias_hh (4H).
struct LstmWeights {
  int input = 0;
  int hidden = 0;
  std::vector<float> w_ih, w_hh, b_ih, b_hh;
};

class FastLstm {
 public:
  // Throws choreo::Error (BadArgument) when sizes disagree (layer k's input must be layer k-1's
  // hidden size).
  explicit FastLstm(const std::vector<LstmWeights>& layers);
  FastLstm(FastLstm&&) noexcept;
  FastLstm& operator=(FastLstm&&) noexcept;
  ~FastLstm();

  int input_size() const;
  int hidden_size() const;  // of the top layer
  int layers() const;
  int batch() const;

  // Sets the batch size and zeroes h and c of every layer.
  void reset(int batch);
  // (layers, B, H) each, torch's layout; for continuing from a state computed elsewhere.
  void set_state(const float* h, const float* c);
  void get_state(float* h, float* c) const;

  // Advances every layer by one timestep. x: (B, input). Returns the top layer's h (B, H), valid
  // until the next call.
  const float* step(const float* x);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace choreo
