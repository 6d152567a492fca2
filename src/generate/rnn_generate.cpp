#include "generate/rnn_generate.h"

#include <fmt/format.h>

#include <cmath>

#include "motion/error.h"

namespace choreo {

namespace {

struct Context {
  std::vector<float> frames;  // (m, D) canonical
  std::vector<FrameTransform> transforms;
  std::string what;
};

// The unconditional start: see the header for the order tried.
Context unconditional_context(const Model& model, int m, uint64_t seed) {
  const ModelMeta& meta = model.meta();
  const size_t D = size_t(model.dims());
  Context c;
  if (meta.seed_rows > 0) {
    const int rows = meta.seed_rows;
    const int start = rows > m ? int(seed % uint64_t(rows - m + 1)) : 0;
    for (int i = 0; i < m; ++i) {
      const size_t r = size_t(std::min(start + i, rows - 1));
      c.frames.insert(c.frames.end(), meta.seed_frames.begin() + r * D,
                      meta.seed_frames.begin() + (r + 1) * D);
    }
    c.what = "seed_frames";
    return c;
  }
  if (model.pca()) {
    for (int i = 0; i < m; ++i) c.frames.insert(c.frames.end(), model.pca()->mean.begin(), model.pca()->mean.end());
    c.what = "mean pose";
    return c;
  }
  throw_bad_argument(
      "the model stores no seed frames (it was written before choreo 0.2) and has no PCA mean "
      "pose: pass --prompt FILE to start from");
}

}  // namespace

void require_model_points(const Model& model, const Motion& take, const std::string& what) {
  require_same_points(take, model.points(), model.like().names, what, "the model");
}

RnnGenerated generate_rnn(const Model& model, const Motion* prompt, int prompt_start,
                          const RnnGenerateOptions& o) {
  if (model.family() != Family::Rnn)
    throw_bad_argument(fmt::format("generate needs a rnn model, this is a {} model",
                                   to_string(model.family())));
  if (o.frames < 1) throw_bad_argument(fmt::format("frames must be >= 1, got {}", o.frames));
  if (o.count < 1) throw_bad_argument(fmt::format("count must be >= 1, got {}", o.count));
  if (!(o.temperature >= 0))
    throw_bad_argument(fmt::format("temperature must be >= 0, got {}", o.temperature));
  if (!(o.sigma_scale >= 0))
    throw_bad_argument(fmt::format("sigma_scale must be >= 0, got {}", o.sigma_scale));
  if (!(o.noise_seconds >= 0 && o.noise_seconds <= 3600))
    throw_bad_argument(fmt::format("noise-seconds must be in [0, 3600], got {}", o.noise_seconds));
  const int m = model.lookback();
  const int D = model.dims();
  Context ctx;
  if (prompt) {
    require_model_points(model, *prompt, "the prompt");
    if (prompt_start < 0 || prompt_start + m > prompt->frames)
      throw_bad_argument(fmt::format(
          "the prompt is too short: the model continues {} frames of context, the prompt has {} "
          "frames from frame {}",
          m, std::max(0, prompt->frames - std::max(0, prompt_start)), prompt_start));
    Prepared p = apply_pipeline(model.pipeline(), prompt->slice(prompt_start, prompt_start + m));
    ctx.frames = std::move(p.data);
    ctx.transforms = {p.transforms.back()};
    ctx.what = "prompt";
  } else {
    ctx = unconditional_context(model, m, o.seed);
  }

  RnnGenerated out;
  out.context = ctx.what;
  out.context_frames = m;
  out.stateful = o.stateful.value_or(model.options().rnn.mode == RnnMode::TeacherForced);

  RolloutOptions r;
  r.frames = o.frames;
  r.count = o.count;
  r.temperature = o.temperature;
  r.sigma_scale = o.sigma_scale;
  r.mean = o.mean;
  const double fps = model.like().fps > 0 ? model.like().fps : 30.0;
  r.smoothness = o.noise_seconds > 0 ? float(std::exp(-1.0 / (o.noise_seconds * fps))) : 0.0f;
  r.seed = o.seed;
  r.stateful = out.stateful;
  r.keep_body = o.keep_body;
  const std::vector<float> made = model.rollout(ctx.frames.data(), m, r);  // (count, frames, D)

  for (int b = 0; b < o.count; ++b)
    out.takes.push_back(
        invert_pipeline(model.pipeline(), made.data() + size_t(b) * o.frames * D, o.frames,
                        ctx.transforms.empty() ? nullptr : &ctx.transforms, model.like()));
  return out;
}

}  // namespace choreo
