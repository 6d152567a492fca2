// Training the duet partner (`choreo train duet`, models/partner_model.h): duet takes (duet/
// duet_take.h) resampled to one frame rate; each couple read both ways (the follower from the
// lead, and the lead from the follower, the role an input of the network) and, by default, also
// as its left-right mirror image, so 12 couples give 48 sequences. Windows of a few seconds are
// drawn at random; the loss is the squared error of the partner's features and of their frame-to-
// frame changes (without the second a regression smooths the dance into a slow average).
#pragma once

#include <atomic>
#include <functional>
#include <string>
#include <vector>

#include "motion/io.h"

namespace choreo {

struct PartnerTrainOptions {
  float fps = 30.0f;     // takes are resampled to it; the model generates at it
  int hidden = 128, layers = 2;
  int steps = 1500, batch = 32;
  float window_seconds = 4.0f;  // the length of a training window
  float lr = 1e-3f;
  float change_weight = 1.0f;   // weight of the frame-to-frame change term
  bool mirror = true;
  uint64_t seed = 0;
  int threads = 0;              // 0: every core not busy
  double max_seconds = 0.0;     // 0: no time budget; else stop (and write) after this long
  ReadOptions read;
};

struct PartnerTrainResult {
  long long steps = 0;
  double seconds = 0.0;
  double first_loss = 0.0, final_loss = 0.0;  // means over the first and the last 50 steps
  int couples = 0;
  long long frames = 0;  // frames per dancer at the model's fps, before augmentation
  int threads = 1;
  bool interrupted = false;  // `stop` was set: the model so far is written
};

// Reads every duet take under `data` (files or directories), trains, writes `out` atomically.
// Throws choreo::Error naming the file for a solo take ("… is a solo take: choreo train duet
// needs duet takes (choreo duet join LEAD FOLLOW OUT)"), couples whose dancers have other points
// than each other or than the first couple, a take shorter than a window, or bad options.
PartnerTrainResult train_partner(const std::vector<std::string>& data, const std::string& out,
                                 const PartnerTrainOptions& options,
                                 const std::atomic<bool>* stop = nullptr,
                                 const std::function<void(const std::string&)>& log = {});

}  // namespace choreo
