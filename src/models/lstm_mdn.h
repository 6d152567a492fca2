// LSTM+MDN (the paper's `rnn`): a stack of LSTM layers reading frames, an MDN head proposing
// the next n frames at every timestep. The sliding-window mode uses only the last timestep;
// the teacher-forced mode trains on all of them.
//
// Legend: B batch, T timesteps, D input dims (points*3 or PCA components), K mixtures,
// O = n*D.
#pragma once

#include <torch/torch.h>

#include <optional>
#include <tuple>

#include "models/mdn.h"
#include "models/options.h"

namespace choreo {

using LstmState = std::tuple<torch::Tensor, torch::Tensor>;  // h, c: (layers, B, H)

struct LstmMdnImpl : torch::nn::Module {
  LstmMdnImpl(int64_t dims, const LstmMdnOptions& options);
  // x (B, T, D) -> params over (B, T); `state` (if given) is read and replaced by the final one.
  MdnParams forward(const torch::Tensor& x, std::optional<LstmState>* state = nullptr);

  int64_t dims;
  LstmMdnOptions options;
  torch::nn::LSTM lstm{nullptr};
  MdnHead head{nullptr};
};
TORCH_MODULE(LstmMdn);

}  // namespace choreo
