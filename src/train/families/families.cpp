#include "train/families/family_training.h"

#include <fmt/format.h>

#include <stdexcept>

namespace choreo {

extern const FamilyTraining kRnnTraining, kPoseAeTraining, kSeqVaeTraining;

const FamilyTraining& family_training(Family family) {
  // Every family's training half; a new family is one entry here.
  for (const FamilyTraining* f : {&kRnnTraining, &kPoseAeTraining, &kSeqVaeTraining})
    if (f->family == family) return *f;
  throw std::logic_error(fmt::format("no training descriptor for family {}", to_string(family)));
}

torch::Tensor training_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                            const torch::Tensor& starts, uint64_t seed, long long step) {
  return family_training(s.options.family).training_loss(net, s, data, starts, seed, step);
}

torch::Tensor validation_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                              const torch::Tensor& starts) {
  return family_training(s.options.family).validation_loss(net, s, data, starts);
}

}  // namespace choreo
