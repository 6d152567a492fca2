// The pose autoencoder (models/pose_ae.h): one pose at a time, augmented by turns, stretches
// and offsets on the floor, scored by how closely it gives the pose back.
#include "train/families/family_training.h"

namespace choreo {

namespace {

torch::Tensor train_loss(const Network& net, const LossSetup& s, const torch::Tensor& data,
                         const torch::Tensor& starts, uint64_t seed, long long step) {
  const ModelOptions& o = s.options;
  const int64_t B = starts.size(0);
  torch::Tensor x = mirrored_half(data.index_select(0, starts), s, seed, step);  // (B, D)
  if (o.pose_ae.offset_augment > 0) {
    auto gen = step_generator(seed, step);
    torch::Tensor r = torch::rand({B, 2}, gen).to(x.device()) * o.pose_ae.offset_augment;  // (B, 2)
    auto [a, b] = horizontal_axes(s.pipeline.up);
    torch::Tensor off = torch::zeros({B, 3}, x.options());
    off.select(1, a).copy_(r.select(1, 0));
    off.select(1, b).copy_(r.select(1, 1));
    x = (x.view({B, -1, 3}) + off.unsqueeze(1)).view({B, -1});  // (B, P*3)
  }
  if (o.pose_ae.augment) {
    // Per pose: a turn about the up axis and a stretch along and across it. Rotation
    // matrices (B, 3, 3) built from the angles, applied as (B, P, 3) x (B, 3, 3)^T.
    auto gen = step_generator(seed ^ 0xA5A5A5A5ull, step);
    torch::Tensor theta = torch::rand({B}, gen) * (2.0 * M_PI);                 // (B)
    torch::Tensor stretch = 0.9 + 0.2 * torch::rand({B, 2}, gen);              // (B, 2)
    auto [a, b] = horizontal_axes(s.pipeline.up);
    const int64_t u = 3 - a - b;
    torch::Tensor rot = torch::zeros({B, 3, 3});
    torch::Tensor c = theta.cos(), sn = theta.sin();
    torch::Tensor across = stretch.select(1, 0), along = stretch.select(1, 1);
    rot.select(1, a).select(1, a).copy_(c * across);
    rot.select(1, a).select(1, b).copy_(-sn * across);
    rot.select(1, b).select(1, a).copy_(sn * across);
    rot.select(1, b).select(1, b).copy_(c * across);
    rot.select(1, u).select(1, u).copy_(along);
    x = torch::bmm(x.view({B, -1, 3}), rot.to(x.device()).transpose(1, 2)).reshape({B, -1});
  }
  return torch::mse_loss(net.pose_ae->forward(x), x);
}

torch::Tensor val_loss(const Network& net, const LossSetup&, const torch::Tensor& data,
                       const torch::Tensor& starts) {
  torch::Tensor x = data.index_select(0, starts);
  return torch::mse_loss(net.pose_ae->forward(x), x);
}

void score(const EvalData& d, const torch::Tensor& st, EvalSums& sums) {
  torch::Tensor x = d.canonical.index_select(0, st);  // (B, D)
  sums.point_error += point_error_sum(d.model.net.pose_ae->forward(x), x).item<double>();
  sums.frames += st.size(0);
}

}  // namespace

// extern: named by train/families/families.cpp.
extern const FamilyTraining kPoseAeTraining = {
    .family = Family::PoseAe,
    .epochs = [](const ModelOptions& o) { return o.pose_ae.epochs; },
    .batch = [](const ModelOptions& o) { return o.pose_ae.batch; },
    .lr_at = [](const ModelOptions& o, long long, long long) { return o.pose_ae.lr; },
    .windows = [](const ModelOptions&) { return TrainingWindows{}; },  // one frame each
    .frames_per_window = [](const ModelOptions&) -> long long { return 1; },
    // A dense layer's 2·B·in·out, the widest of its layers.
    .step_gemm_mflop =
        [](const ModelOptions& o, int dims) {
          const double h = o.pose_ae.hidden;
          return 2.0 * o.pose_ae.batch * std::max({double(dims) * h, h * h, h * o.pose_ae.latent}) / 1e6;
        },
    .training_loss = train_loss,
    .validation_loss = val_loss,
    .score = score,
};

}  // namespace choreo
