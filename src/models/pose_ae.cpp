#include "models/pose_ae.h"

namespace choreo {
namespace {

constexpr double kLeakySlope = 0.2;  // the paper's α

torch::nn::Sequential dense_stack(int64_t in, int64_t hidden, int layers, int64_t out) {
  torch::nn::Sequential s;
  int64_t width = in;
  for (int i = 0; i < layers; ++i) {
    s->push_back(torch::nn::Linear(width, hidden));
    s->push_back(torch::nn::LeakyReLU(torch::nn::LeakyReLUOptions().negative_slope(kLeakySlope)));
    width = hidden;
  }
  s->push_back(torch::nn::Linear(width, out));
  return s;
}

}  // namespace

PoseAeImpl::PoseAeImpl(int64_t dims_, const PoseAeOptions& options_)
    : dims(dims_), options(options_) {
  encoder = register_module("encoder",
                            dense_stack(dims, options.hidden, options.layers, options.latent));
  decoder = register_module("decoder",
                            dense_stack(options.latent, options.hidden, options.layers, dims));
}

torch::Tensor PoseAeImpl::encode(const torch::Tensor& x) { return encoder->forward(x); }
torch::Tensor PoseAeImpl::decode(const torch::Tensor& z) { return decoder->forward(z); }

}  // namespace choreo
