// Tiny models trained once per test binary on the paper's own dancer (15 markers, 35 fps), for
// the generation tests. Few dozen steps: enough that the weights are trained, not random.
#pragma once

#include <torch/torch.h>

#include <map>
#include <string>

#include "models/options.h"
#include "test_support.h"
#include "train/trainer.h"

namespace choreo::test {

inline std::string mariel_file() { return shared_file("mariel/mariel_selected_15x2000.json"); }

// A tiny RNN's σ scale and noise time fitted over 10-s takes and two noise times instead of
// a minute and seven: the same fit, a few seconds less per test model. Without a time limit:
// these models train in about a second, less than the fit takes.
inline SigmaFitOptions short_sampling_fit() {
  SigmaFitOptions o;
  o.seconds = 10;
  o.settle_seconds = 2;
  o.noise_times = {0.1f, 0.2f};
  o.training_share = 0;
  return o;
}

// Trains (once) and returns the path of a tiny model of `family`.
inline std::string tiny_model(Family family) {
  static std::map<Family, std::string> cache;
  auto it = cache.find(family);
  if (it != cache.end()) return it->second;
  torch::set_num_threads(1);
  const std::string dir = scratch_dir(std::string("gen-models-") + to_string(family));
  TrainRequest req;
  req.options = preset_options(family, "quick");
  auto& o = req.options;
  o.rnn.layers = 2;
  o.rnn.hidden = 32;
  o.rnn.lookback = 10;
  o.rnn.mixtures = 3;
  o.rnn.batch = 16;
  o.pose_ae.latent = 8;
  o.pose_ae.hidden = 32;
  o.pose_ae.batch = 64;
  o.seq_vae.seq_len = 16;
  o.seq_vae.layers = 1;
  o.seq_vae.hidden = 32;
  o.seq_vae.dense = 32;
  o.seq_vae.latent = 8;
  o.seq_vae.batch = 8;
  // The VAE gets more, and faster: an ELBO decoder ignores z until its encoder has learned
  // something (600 steps at 3e-3 take ~4 s; at 200 steps σ 3 moved nothing).
  o.common.steps = family == Family::PoseAe ? 300 : family == Family::SeqVae ? 600 : 40;
  // A higher KL floor than the shipped 0.05 keeps this tiny VAE's units from collapsing early.
  if (family == Family::SeqVae) o.seq_vae.lr = 3e-3, o.seq_vae.free_bits = 0.5;
  o.common.checkpoint_every = 1000;
  o.common.max_val_windows = 32;
  req.data = {mariel_file()};
  req.out = dir + "/model.choreo";
  req.threads = 1;
  req.write_metrics = false;
  req.device = "cpu";
  req.sampling_fit = short_sampling_fit();
  train_model(req);
  cache[family] = req.out;
  return req.out;
}

}  // namespace choreo::test
