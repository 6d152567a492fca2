// Phrases of any length from a sequence VAE (`choreo sample --frames N`): sampled phrases laid
// end to end, each turned and moved to where the one before it ends, with a seam of generated
// frames between every two, made by the same model's directed generation (generate/fill.h:
// its latent moved until the decoder meets both phrases) — not cross-faded. Torch-free header.
//
//   ChainOptions o;  o.frames = 240;  o.count = 4;  o.seed = 1;
//   std::vector<Motion> takes = sample_chained(vae, o);   // 4 takes of 240 frames
#pragma once

#include <cstdint>
#include <vector>

#include "models/model.h"
#include "motion/motion.h"

namespace choreo {

struct ChainOptions {
  int frames = 0;        // per take; <= the model's phrase: one phrase, cut
  int count = 1;
  float sigma = 1.0f;    // of each phrase's z, as sample_phrases
  uint64_t seed = 0;     // take k's phrases and seams from seed + k
  bool keep_body = true;
  int seam_frames = 0;   // frames generated between two phrases; 0: half a phrase
};

// `choreo sample`'s length when none is asked for (the paper's phrases are 128 frames at 35 fps,
// 3.7 s).
inline constexpr double kDefaultChainSeconds = 4.0;
// The longest take sample_chained makes: an hour at the model's frame rate.
inline constexpr double kMaxChainSeconds = 3600.0;

// Throws choreo::Error (BadArgument): a model that is not a sequence VAE, frames < 1 or beyond
// kMaxChainSeconds, count < 1, seam_frames < 0, a sigma outside kSigma.
std::vector<Motion> sample_chained(const Model& vae, const ChainOptions& options);

}  // namespace choreo
