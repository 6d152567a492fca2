// Held-out evaluation of a trained model (what `choreo eval` prints). Torch-free header.
//   pose AE / VAE: reconstruction error as the mean per-point position error (MPJPE), in data
//   units and in millimetres when the source unit is known;
//   LSTM+MDN: NLL per predicted frame (natural log, model space) and the MPJPE of the mean of the
//   most likely component against the true next frame.
#pragma once

#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "models/options.h"
#include "motion/io.h"

namespace choreo {

struct EvalRequest {
  std::string model;
  std::vector<std::string> data;
  ReadOptions read;
  bool all_frames = false;   // false: only the validation split (the model's val_split, by time)
  std::string device;
  int threads = 0;
};

struct EvalResult {
  Family family = Family::Rnn;
  long long frames = 0;            // frames scored (predicted frames for the RNN)
  long long windows = 0;
  double mpjpe = 0.0;              // data units
  std::optional<double> mpjpe_mm;  // when the unit is known
  std::optional<double> nll;       // RNN only
  // A VAE that refines its latents (refine_steps): the MPJPE of the encoder's μ alone.
  std::optional<double> encoder_mpjpe, encoder_mpjpe_mm;
  std::string unit;
  // {family, frames, windows, mpjpe, mpjpe_mm, nll, unit, encoder_mpjpe(_mm) where refined}
  nlohmann::json to_json() const;
};

EvalResult evaluate_model(const EvalRequest& request);

}  // namespace choreo
