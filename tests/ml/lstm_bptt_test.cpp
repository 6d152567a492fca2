// The hand-written LSTM backward (models/lstm_bptt.h) against LibTorch's LSTM and autograd on
// the same weights: outputs and every gradient, in fp32 to float rounding, in bf16 to bf16's.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include "models/lstm_bptt.h"

namespace choreo {
namespace {

struct Grads {
  torch::Tensor out, dx;
  std::vector<torch::Tensor> dw;  // every parameter of the LSTM, in its order
};

// Runs `forward` on x, backpropagates a fixed random weighting of the outputs and collects the
// output and the gradients of x and of every LSTM parameter.
template <class Forward>
Grads run(torch::nn::LSTM& lstm, torch::Tensor x, const torch::Tensor& weighting, Forward forward) {
  for (auto& p : lstm->parameters()) p.mutable_grad() = torch::Tensor();
  x = x.detach().clone().requires_grad_(true);
  Grads g;
  g.out = forward(x);
  (g.out * weighting).sum().backward();
  g.out = g.out.detach();
  g.dx = x.grad().clone();
  for (auto& p : lstm->parameters()) g.dw.push_back(p.grad().clone());
  return g;
}

double rel_error(const torch::Tensor& a, const torch::Tensor& b) {
  return ((a - b).norm() / b.norm().clamp_min(1e-12)).item<double>();
}

void expect_close(const Grads& got, const Grads& want, double tolerance) {
  EXPECT_LT(rel_error(got.out, want.out), tolerance);
  EXPECT_LT(rel_error(got.dx, want.dx), tolerance);
  ASSERT_EQ(got.dw.size(), want.dw.size());
  for (size_t k = 0; k < got.dw.size(); ++k) EXPECT_LT(rel_error(got.dw[k], want.dw[k]), tolerance) << "parameter " << k;
}

// A random 2-layer LSTM (In → H, B × L) through LibTorch and through lstm_bptt in `math`.
std::pair<Grads, Grads> both_ways(int64_t in, int64_t hidden, int64_t batch, int64_t length,
                                  LstmMath math) {
  torch::nn::LSTM lstm(torch::nn::LSTMOptions(in, hidden).num_layers(2).batch_first(true));
  const torch::Tensor x = torch::randn({batch, length, in}), w = torch::randn({batch, length, hidden});
  const Grads want = run(lstm, x, w, [&](const torch::Tensor& t) { return std::get<0>(lstm->forward(t)); });
  const Grads got = run(lstm, x, w, [&](const torch::Tensor& t) { return lstm_bptt(lstm, t, math); });
  return {got, want};
}

TEST(LstmBptt, MatchesLibTorchsLstmAndItsGradients) {
  torch::manual_seed(3);
  const auto [got, want] = both_ways(5, 7, 3, 6, LstmMath::Fp32);
  expect_close(got, want, 1e-5);
  EXPECT_GT(want.dx.abs().max().item<float>(), 1e-3);  // the comparison is not of zeros
}

TEST(LstmBptt, RepeatedInputMatchesTheInputCopiedToEveryStep) {
  torch::manual_seed(4);
  torch::nn::LSTM lstm(torch::nn::LSTMOptions(4, 6).num_layers(3).batch_first(true));
  const torch::Tensor e = torch::randn({2, 4}), w = torch::randn({2, 9, 6});
  const Grads want = run(lstm, e, w, [&](const torch::Tensor& in) {
    return std::get<0>(lstm->forward(in.unsqueeze(1).expand({2, 9, 4}).contiguous()));
  });
  const Grads got = run(lstm, e, w, [&](const torch::Tensor& in) {
    return lstm_bptt_repeated(lstm, in, 9, LstmMath::Fp32);
  });
  expect_close(got, want, 1e-5);
}

// Without gradients the layers reuse one step's buffers instead of keeping every step's.
TEST(LstmBptt, InferenceWithoutGradientsGivesTheSameStates) {
  torch::manual_seed(6);
  torch::nn::LSTM lstm(torch::nn::LSTMOptions(4, 6).num_layers(2).batch_first(true));
  const torch::Tensor x = torch::randn({3, 7, 4}), e = torch::randn({3, 4});
  for (LstmMath math : {LstmMath::Fp32, LstmMath::Bf16}) {
    const torch::Tensor with = lstm_bptt(lstm, x, math).detach();
    const torch::Tensor with_repeated = lstm_bptt_repeated(lstm, e, 7, math).detach();
    torch::NoGradGuard no_grad;
    EXPECT_TRUE(torch::equal(lstm_bptt(lstm, x, math), with));
    EXPECT_TRUE(torch::equal(lstm_bptt_repeated(lstm, e, 7, math), with_repeated));
  }
  torch::NoGradGuard no_grad;
  EXPECT_LT(rel_error(lstm_bptt(lstm, x, LstmMath::Fp32), std::get<0>(lstm->forward(x))), 1e-5);
}

TEST(LstmBptt, Bfloat16ProductsStayWithinBfloat16Rounding) {
  torch::manual_seed(5);
  const auto [got, want] = both_ways(8, 16, 4, 10, LstmMath::Bf16);
  expect_close(got, want, 3e-2);  // bf16 keeps 8 bits of mantissa: ~0.4 % per product
  EXPECT_GT(rel_error(got.out, want.out), 1e-6);  // the products did run in bf16
}

}  // namespace
}  // namespace choreo
