// Sequence-VAE phrases: unprompted samples z ~ N(c, σ²S²) and σ-variations of a real phrase
// (encode to μ, add σ·S·ε, decode), window by window with cross-fades for inputs longer than l.
// c and S are where the dancer's training phrases lie in the latent space, per unit (the model
// file's latent_stats): c the mean of their μ, S the standard deviation of z (Var μ + E σ²);
// samples use the spread of μ alone (S_μ): a new phrase comes from the cloud of real phrases'
// codes. Files of choreo 0.1 have no stats and use the prior, c = 0 and S = S_μ = 1.
// Torch-free header: the CLI (`choreo sample`, `choreo vary`) and the studio (/api/vary) call
// these.
//
//   Model vae = Model::load("phrases.choreo");
//   VaryOptions o; o.sigma = 1.0f; o.count = 3; o.seed = 1;
//   std::vector<Motion> v = vary_phrase(vae, take, /*start=*/200, /*frames=*/0, o);
//   // v[k] frame t lies in the same room as take frame 200 + t: compare point by point.
//
// The paper: σ < 0.5 gives subtle timing changes, 1–2 inventive variations, 3–4 warping.
#pragma once

#include <cstdint>
#include <vector>

#include "models/model.h"
#include "motion/motion.h"
#include "preprocess/canonical.h"

namespace choreo {

struct VaryOptions {
  float sigma = 1.0f;     // noise scale in standard deviations of the dancer's phrases (kSigma in
                          // generate/sampling_controls.h)
  int count = 1;          // variations, decoded together in one batch
  uint64_t seed = 0;      // variation k uses the generator seeded with seed + k
  int overlap = -1;       // cross-faded frames between consecutive windows; -1 = l / 4
  bool keep_body = true;  // decoded frames put back onto the dancer's bone lengths
};

// The encoder's half of vary_phrase, kept so that one phrase can be varied again and again
// (another σ, another seed) without encoding it each time: the studio's σ slider only decodes.
struct PhraseEncoding {
  int start = 0, frames = 0, overlap = 0;
  std::vector<int> window_starts;                       // each window's first frame, from start
  std::vector<std::vector<float>> means;                // the encoder's μ per window, (latent)
  std::vector<std::vector<FrameTransform>> transforms;  // what the pipeline removed, per window
};

// Checks and windows as vary_phrase below; `overlap` -1 = l / 4.
PhraseEncoding encode_phrase(const Model& vae, const Motion& source, int start, int frames,
                             int overlap = -1);
// vary_phrase from an encoding (options.overlap is the encoding's, whatever options says).
std::vector<Motion> vary_encoded(const Model& vae, const PhraseEncoding& phrase,
                                 const VaryOptions& options);

// Varies frames [start, start + frames) of `source` (frames 0 = the model's l). Longer inputs are
// covered by windows of l frames every l - overlap frames (the last one aligned to the end),
// each varied with its own noise and put back into the room with its source frames' transforms,
// then blended linearly across each overlap. Throws choreo::Error (BadArgument) for a model that
// is not a sequence VAE, points that differ from the model's, a sigma outside kSigma, count < 1,
// frames < l, or a range outside the source.
std::vector<Motion> vary_phrase(const Model& vae, const Motion& source, int start, int frames,
                                const VaryOptions& options);

// count phrases of l frames decoded from z ~ N(c, sigma² S_μ²), at the origin facing forward.
std::vector<Motion> sample_phrases(const Model& vae, int count, float sigma, uint64_t seed,
                                   bool keep_body = true);

// The decoder's output for the latent codes (count, latent), in canonical space
// (count, l, D): the building block of the two calls above. keep_body: every frame put back
// onto the model's body (a no-op for models without one).
std::vector<float> decode_phrases(const Model& vae, const std::vector<float>& z, int count,
                                  bool keep_body = true);

}  // namespace choreo
