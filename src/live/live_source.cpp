#include "live/live_source.h"

#include <fmt/format.h>

#include <algorithm>

#include "generate/rnn_generate.h"
#include "generate/vae_vary.h"
#include "motion/error.h"
#include "preprocess/canonical.h"
#include "preprocess/pipeline.h"

namespace choreo {

namespace {

// Chunk k of seed s draws from its own generator: the same seed replays the same dance.
uint64_t chunk_seed(uint64_t seed, uint64_t chunk) { return seed * 1000003ull + chunk; }

void require_prompt_length(const Motion& prompt, int start, int needed, const char* what) {
  if (start < 0 || start + needed > prompt.frames)
    throw_bad_argument(fmt::format(
        "the prompt is too short: the model needs {} frames ({}) from frame {}, it has {}", needed,
        what, start, prompt.frames));
}

class RnnSource : public LiveSource {
 public:
  RnnSource(std::shared_ptr<const Model> model, const Motion* prompt, int start)
      : model_(std::move(model)) {
    if (prompt) {
      require_model_points(*model_, *prompt, "the prompt");
      require_prompt_length(*prompt, start, model_->lookback(), "its lookback");
      prompt_ = prompt->slice(start, start + model_->lookback());
    }
  }

  int context_frames() const override { return model_->lookback(); }
  const Model& model() const override { return *model_; }

  Motion next_chunk(const Motion& recent, const LiveControls& c, int frames, bool) override {
    if (c.seed != seed_) seed_ = c.seed, chunk_ = 0;
    RnnGenerateOptions o;
    o.frames = std::max(1, frames);
    if (c.sigma) o.sigma_scale = *c.sigma;
    if (c.temperature) o.temperature = *c.temperature;
    o.seed = chunk_seed(seed_, chunk_++);
    const int m = model_->lookback();
    const Motion* context = nullptr;
    if (prompt_) context = &*prompt_;
    // The stream's frames, unless another dancer's model made them (a model switch).
    else if (recent.frames >= m && recent.points == model_->points() &&
             recent.names == model_->like().names)
      context = &recent;
    Motion out = std::move(
        generate_rnn(*model_, context, context ? context->frames - m : 0, o).takes.front());
    prompt_.reset();  // from now on the stream's own frames are the context
    return out;
  }

 private:
  std::shared_ptr<const Model> model_;
  std::optional<Motion> prompt_;
  uint64_t seed_ = 0, chunk_ = 0;
};

// Moves `phrase` about the vertical so that its first frame stands where `target` (one frame)
// stands and faces the same way (the model's own notion of facing; none when it was trained
// without orientation removal).
void anchor_phrase(const PipelineState& pipeline, Motion& phrase, const Motion& target) {
  const FrameTransform from = apply_pipeline(pipeline, phrase.slice(0, 1)).transforms.front();
  const FrameTransform to = apply_pipeline(pipeline, target).transforms.front();
  place_frames(phrase.positions.data(), phrase.frames, phrase.points, phrase.up,
               {FrameTransform{-from.h0, -from.h1, 0.0f}});
  place_frames(phrase.positions.data(), phrase.frames, phrase.points, phrase.up,
               {FrameTransform{to.h0, to.h1, to.yaw - from.yaw}});
}

// out = (1 - w) a + w b over whole frames.
void lerp_frame(const float* a, const float* b, float w, int floats, float* out) {
  for (int i = 0; i < floats; ++i) out[i] = a[i] + w * (b[i] - a[i]);
}

class VaeSource : public LiveSource {
 public:
  VaeSource(std::shared_ptr<const Model> model, const Motion* prompt, int start)
      : model_(std::move(model)), overlap_(std::max(1, model_->seq_len() / 4)) {
    if (prompt) {
      require_model_points(*model_, *prompt, "the prompt");
      require_prompt_length(*prompt, start, model_->seq_len(), "one phrase");
      // Encoded once: every phrase after this only decodes (a new σ, a new seed).
      theme_ = encode_phrase(*model_, *prompt, start, model_->seq_len(), /*overlap=*/0);
    }
  }

  int context_frames() const override { return 1; }
  const Model& model() const override { return *model_; }

  Motion next_chunk(const Motion& recent, const LiveControls& c, int, bool cut) override {
    if (c.seed != seed_) seed_ = c.seed, phrase_ = 0;
    const float sigma = c.sigma.value_or(1.0f);
    const uint64_t seed = chunk_seed(seed_, phrase_++);
    Motion phrase;
    if (theme_) {
      VaryOptions o;
      o.sigma = sigma;
      o.seed = seed;
      phrase = std::move(vary_encoded(*model_, *theme_, o).front());
    } else {
      phrase = std::move(sample_phrases(*model_, 1, sigma, seed).front());
    }
    const int l = phrase.frames, floats = phrase.points * 3;
    // Blend from the previous phrase's held-back end when the stream still ends where it left
    // off; otherwise (start, cut, another model before) from the stream's last frame held.
    const bool continue_held = !cut && held_ && held_->points == phrase.points;
    const bool from_recent = !continue_held && recent.frames > 0 && recent.points == phrase.points;
    if (continue_held) anchor_phrase(model_->pipeline(), phrase, held_->slice(0, 1));
    else if (from_recent) anchor_phrase(model_->pipeline(), phrase, recent.slice(recent.frames - 1, recent.frames));
    if (continue_held || from_recent) {
      for (int t = 0; t < overlap_; ++t) {
        const float w = float(t + 1) / float(overlap_ + 1);
        const float* from = continue_held ? held_->at(t, 0) : recent.at(recent.frames - 1, 0);
        lerp_frame(from, phrase.at(t, 0), w, floats, phrase.at(t, 0));
      }
    }
    held_ = phrase.slice(l - overlap_, l);
    return phrase.slice(0, l - overlap_);
  }

 private:
  std::shared_ptr<const Model> model_;
  int overlap_;
  std::optional<PhraseEncoding> theme_;
  std::optional<Motion> held_;  // the last phrase's final overlap frames, not yet played
  uint64_t seed_ = 0, phrase_ = 0;
};

}  // namespace

std::unique_ptr<LiveSource> make_live_source(std::shared_ptr<const Model> model,
                                             const Motion* prompt, int prompt_start) {
  switch (model->family()) {
    case Family::Rnn: return std::make_unique<RnnSource>(std::move(model), prompt, prompt_start);
    case Family::SeqVae: return std::make_unique<VaeSource>(std::move(model), prompt, prompt_start);
    default:
      throw_bad_argument(fmt::format(
          "live needs a rnn or seq-vae model, this is a {} model (a pose autoencoder makes no "
          "motion of its own)",
          to_string(model->family())));
  }
}

}  // namespace choreo
