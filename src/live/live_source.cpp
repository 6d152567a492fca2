#include "live/live_source.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <utility>

#include "edit/stitch.h"
#include "generate/rnn_generate.h"
#include "generate/vae_vary.h"
#include "motion/body_regions.h"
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

// The points of a region spec for this model (cached: a spec is resolved once per source). The
// stream checked the spec against the model of the moment; a model switched in since that lacks
// the region plays σ on the whole body.
class RegionOf {
 public:
  const std::vector<int>& operator()(const Model& model, const std::string& spec) {
    if (spec == spec_) return points_;
    spec_ = spec;
    points_.clear();
    try {
      if (!spec.empty()) points_ = resolve_region(model.like(), spec);
    } catch (const Error&) {
    }
    return points_;
  }

 private:
  std::string spec_;
  std::vector<int> points_;
};

// One RnnStream for the source's life: a chunk costs only its frames, and the controls of the
// moment apply to the next frame made. After a cut the stream takes back the frames that were
// dropped (or, when it cannot, restarts from the frames that were played), so a dropped chunk
// is never continued.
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
  int respond_frames() const override { return model_->lookback(); }
  int phrase_frames() const override {
    return std::max(1, int(std::lround(model_->like().fps > 0 ? model_->like().fps : 30.0)));
  }

  void respond(const Motion& performer, bool in_place) override {
    require_model_points(*model_, performer, "the performer's pose stream");
    if (performer.frames < 1) throw_bad_argument("no pose received from the performer yet");
    if (!stream_) {  // nothing played yet: the performer is the prompt
      prompt_ = performer;
      return;
    }
    stream_->restart(performer, in_place);
  }

  Motion next_chunk(const Motion& recent, const LiveControls& c, int frames, bool cut,
                    int dropped) override {
    RnnGenerateOptions o;
    if (c.sigma) o.sigma_scale = *c.sigma;
    if (c.sigma) o.sigma_points = region_(*model_, c.joints);
    if (c.temperature) o.temperature = *c.temperature;
    o.seed = c.seed;
    // The stream's frames, unless another dancer's model made them (a model switch).
    const bool recent_fits = recent.frames > 0 && recent.points == model_->points() &&
                             recent.names == model_->like().names;
    if (!stream_) {
      const Motion* context = nullptr;
      if (prompt_) context = &*prompt_;
      else if (recent_fits && recent.frames >= model_->lookback()) context = &recent;
      if (context && context->frames < model_->lookback()) {  // a performer's first few poses
        stream_.emplace(*model_, nullptr, 0, o);
        stream_->restart(*context);
      } else {
        stream_.emplace(*model_, context, context ? context->frames - model_->lookback() : 0, o);
      }
      prompt_.reset();  // from now on the stream's own frames are the context
    } else {
      stream_->set_options(o);
      if (cut && !(dropped > 0 && stream_->rewind(dropped)) && recent_fits) stream_->restart(recent);
    }
    return stream_->next(std::max(1, frames));
  }

 private:
  std::shared_ptr<const Model> model_;
  std::optional<Motion> prompt_;
  std::optional<RnnStream> stream_;
  RegionOf region_;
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
  int respond_frames() const override { return model_->seq_len(); }
  int phrase_frames() const override { return model_->seq_len() - overlap_; }

  void respond(const Motion& performer, bool in_place) override {
    require_model_points(*model_, performer, "the performer's pose stream");
    const int l = model_->seq_len();
    if (performer.frames < l)
      throw_bad_argument(fmt::format(
          "the performer's pose stream has {} frames so far, a phrase of this model needs {}",
          performer.frames, l));
    theme_ = encode_phrase(*model_, performer, performer.frames - l, l, /*overlap=*/0);
    if (!in_place) respond_from_ = performer.slice(performer.frames - 1, performer.frames);
  }

  Motion next_chunk(const Motion& stream_recent, const LiveControls& c, int, bool cut,
                    int) override {
    if (c.seed != seed_) seed_ = c.seed, phrase_ = 0;
    const float sigma = c.sigma.value_or(kDefaultSigma);
    const uint64_t seed = chunk_seed(seed_, phrase_++);
    const auto make = [&](float s) {
      if (!theme_) return std::move(sample_phrases(*model_, 1, s, seed).front());
      VaryOptions o;
      o.sigma = s;
      o.seed = seed;
      return std::move(vary_encoded(*model_, *theme_, o).front());
    };
    Motion phrase = make(sigma);
    // σ on a region: the same noise at the default σ for the rest of the body, the region at σ.
    if (const std::vector<int>& region = region_(*model_, c.joints); !region.empty() && sigma != kDefaultSigma)
      phrase = attach_region(phrase, make(kDefaultSigma), 0, region);
    const int l = phrase.frames, floats = phrase.points * 3;
    // A response starts from the performer's last pose, as after a cut.
    const bool responding = respond_from_.has_value();
    const Motion recent = responding ? *std::exchange(respond_from_, std::nullopt) : stream_recent;
    if (responding) cut = true;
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
  std::optional<Motion> respond_from_;  // the performer's last pose, for the next phrase
  uint64_t seed_ = 0, phrase_ = 0;
  RegionOf region_;
  static constexpr float kDefaultSigma = 1.0f;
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
