#include "train/families/family_training.h"

namespace choreo {

const FamilyTraining& family_training(Family family) { return *family_info(family).training; }

torch::Tensor training_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                            const torch::Tensor& starts, uint64_t seed, long long step) {
  return family_training(s.options.family).training_loss(net, s, data, starts, seed, step);
}

torch::Tensor validation_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                              const torch::Tensor& starts) {
  return family_training(s.options.family).validation_loss(net, s, data, starts);
}

}  // namespace choreo
