// Endless generation for `choreo live`, chunk by chunk, each continuing the frames the stream
// has actually queued (so a chunk dropped after a control change is never continued):
//   RNN (LSTM+MDN)  continuation through generate_rnn: each chunk re-reads the stream's last
//                   lookback frames as its prompt (in the room: the dancer keeps travelling).
//   seq-VAE         a chain of phrases: σ-variations of the prompt's phrase (with a prompt) or
//                   samples (without), each moved to where the stream stands and cross-faded in
//                   over l/4 frames. σ and the seed apply to each new phrase.
// The first chunk of a source with a prompt starts from the prompt; without one it continues
// whatever the stream played before (a model switch mid-stream), or starts afresh.
//
//   auto model = std::make_shared<const Model>(Model::load("dancer.rnn.choreo"));
//   auto source = make_live_source(model, nullptr, 0);
//   Motion chunk = source->next_chunk(Motion(), LiveControls{}, /*frames=*/30, /*cut=*/false);
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "models/model.h"
#include "motion/motion.h"

namespace choreo {

struct LiveControls {
  // Unset: the family's default (RNN: the model's own σ scale, temperature 0.1, as `choreo
  // generate`; VAE: σ 1). For an RNN σ scales the picked Gaussian, for a VAE the latent noise.
  std::optional<float> sigma;
  std::optional<float> temperature;  // RNN only: softmax temperature of the component pick
  uint64_t seed = 0;
  bool paused = false;
  // σ applies to this body region only (motion/body_regions.h: "arms", "left-leg", joint
  // names); the rest of the body moves at the family's default σ. Empty: the whole body.
  std::string joints;
};

class LiveSource {
 public:
  virtual ~LiveSource() = default;
  // How many of the stream's last frames next_chunk wants in `recent`.
  virtual int context_frames() const = 0;
  // The frames after `recent` (the stream's last frames, oldest first, in the room; empty at
  // the start), at the model's fps. `frames` is a wish the RNN honours (small after a control
  // change, so the change shows at once); the VAE always returns a phrase less its overlap.
  // `cut`: `recent` does not end with this source's last chunk (queued frames were dropped, or
  // it is a performer's), so a VAE blends from recent's last frame instead of its own
  // held-back phrase end, and an RNN continues `recent`. `dropped` > 0: `recent` is this
  // source's own frames less the last `dropped` it made, which an RNN takes back (the next
  // frame is then redrawn from the mixture already computed, without an LSTM step).
  virtual Motion next_chunk(const Motion& recent, const LiveControls& controls, int frames,
                            bool cut, int dropped = 0) = 0;
  virtual const Model& model() const = 0;

  // How many of a performer's last frames respond() wants: the RNN's lookback, a VAE phrase.
  virtual int respond_frames() const = 0;
  // A phrase, the partner mode's period: what one VAE phrase plays, an RNN's second.
  virtual int phrase_frames() const = 0;
  // From the next chunk on, answer `performer` (frames in the room, oldest first): the RNN
  // continues its last frames, the VAE varies its last phrase from now on (as a prompt). A
  // response stands where the performer stands; in_place (the partner mode), where the stream
  // stands. Throws choreo::Error (BadArgument) when the frames do not fit the model (other
  // points, shorter than a VAE phrase).
  virtual void respond(const Motion& performer, bool in_place) = 0;
};

// Throws choreo::Error (BadArgument) for a pose autoencoder, a prompt whose points differ from
// the model's, or one shorter than prompt_start + the model's lookback (RNN) or phrase (VAE).
std::unique_ptr<LiveSource> make_live_source(std::shared_ptr<const Model> model,
                                             const Motion* prompt, int prompt_start);

}  // namespace choreo
