#include "generate/rnn_generate.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "generate/sampling_controls.h"
#include "motion/error.h"

namespace choreo {

namespace {

struct Context {
  std::vector<float> frames;  // (m, D) canonical
  std::vector<float> steps;   // (m, 2) their centre steps, for a travelling RNN; else empty
  std::vector<FrameTransform> transforms;
  std::string what;
  const float* steps_or_null() const { return steps.empty() ? nullptr : steps.data(); }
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
      if (meta.travels())  // one step per seed frame (read_fields checks)
        c.steps.insert(c.steps.end(), meta.seed_steps.begin() + r * 2, meta.seed_steps.begin() + (r + 1) * 2);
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

void require_model_fps(const Model& model, const Motion& take, const std::string& what) {
  const float model_fps = model.like().fps;
  if (model_fps > 0 && std::abs(take.fps - model_fps) > 0.01f * model_fps)
    throw_bad_argument(fmt::format(
        "{} is at {:g} fps, the model dances at {:g} fps: resample it first (choreo convert IN OUT "
        "--fps {:g})", what, take.fps, model_fps, model_fps));
}

void check_sampling_controls(const RnnGenerateOptions& o) {
  check_control(kTemperature, o.temperature);
  if (o.sigma_scale) check_control(kSigmaScale, *o.sigma_scale);
  if (o.noise_seconds) check_control(kNoiseSeconds, *o.noise_seconds);
  check_control(kDriftSeconds, o.drift_seconds);
}

namespace {

void require_rnn(const Model& model) {
  if (model.family() != Family::Rnn)
    throw_bad_argument(fmt::format("generate needs a rnn model, this is a {} model",
                                   to_string(model.family())));
}

// The last `rows` frames of `take` ending at frame `end`, canonical, and the room they stand in.
Context room_context(const Model& model, const Motion& take, int end, int rows) {
  Prepared p = apply_pipeline(model.pipeline(), take.slice(end - rows, end));
  Context c;
  if (model.meta().travels())
    c.steps = travel_steps(model.pipeline(), p.transforms, p.data.data(), model.meta().travel_point);
  c.frames = std::move(p.data);
  c.transforms = {p.transforms.back()};
  return c;
}

// Where a travelling RNN's take walks from: the context's last frame (unprompted: a seed frame
// at the origin, facing forward).
TravelWalk walk_of(const Model& model, const Context& ctx) {
  const size_t D = size_t(model.dims());
  return TravelWalk(model.pipeline(), ctx.transforms.empty() ? FrameTransform{} : ctx.transforms.back(),
                    ctx.frames.size() >= D ? ctx.frames.data() + ctx.frames.size() - D : nullptr,
                    model.meta().travel_point);
}

Context prompt_or_seed_context(const Model& model, const Motion* prompt, int prompt_start,
                               uint64_t seed) {
  const int m = model.lookback();
  if (!prompt) return unconditional_context(model, m, seed);
  require_model_points(model, *prompt, "the prompt");
  require_model_fps(model, *prompt, "the prompt");
  if (prompt_start < 0 || prompt_start + m > prompt->frames)
    throw_bad_argument(fmt::format(
        "the prompt is too short: the model continues {} frames of context, the prompt has {} "
        "frames from frame {}",
        m, std::max(0, prompt->frames - std::max(0, prompt_start)), prompt_start));
  Context c = room_context(model, *prompt, prompt_start + m, m);
  c.what = "prompt";
  return c;
}

RolloutOptions rollout_options(const Model& model, const RnnGenerateOptions& o, bool stateful) {
  RolloutOptions r;
  r.frames = o.frames;
  r.count = o.count;
  r.temperature = o.temperature;
  r.sigma_scale = sigma_scale_for(model, o);
  r.sigma_points = o.sigma_points;
  r.rest_sigma_scale = model.fitted_sigma_scale().value_or(kDefaultSigmaScale);
  r.mean = o.mean;
  const double fps = model.like().fps > 0 ? model.like().fps : 30.0;
  const float noise = noise_seconds_for(model, o);
  r.smoothness = noise > 0 ? float(std::exp(-1.0 / (noise * fps))) : 0.0f;
  r.seed = o.seed;
  r.stateful = stateful;
  r.keep_body = o.keep_body;
  r.keep_joints = o.keep_joints;
  r.drift_seconds = o.drift_seconds;
  return r;
}

bool stateful_of(const Model& model, const RnnGenerateOptions& o) {
  return o.stateful.value_or(model.options().rnn.mode == RnnMode::TeacherForced);
}

// Model::rollout in blocks, looking at `stop` between them (a rollout's frames are the same
// however they are asked for): (count, frames made, D) into *made and a travelling RNN's steps
// (count, frames made, 2) into *steps. Returns the frames made, r.frames unless stopped.
int stoppable_rollout(const Model& model, const Context& ctx, const RolloutOptions& r,
                      const std::atomic<bool>& stop, std::vector<float>* made,
                      std::vector<float>* steps) {
  // A block's cost: 32 frames of a 3 x 512 sliding-window rollout of 4 takes are a few tenths
  // of a second on one core.
  constexpr int kBlock = 32;
  const size_t D = size_t(model.dims());
  RnnRollout rollout = model.start_rollout(ctx.frames.data(), model.lookback(), r, ctx.steps_or_null());
  std::vector<std::vector<float>> poses, walks;  // per block: (count, block, D), (count, block, 2)
  std::vector<int> sizes;
  int have = 0;
  while (have < r.frames && !stop.load()) {
    const int n = std::min(kBlock, r.frames - have);
    walks.emplace_back();
    poses.push_back(rollout.next(n, &walks.back()));
    sizes.push_back(n);
    have += n;
  }
  made->assign(size_t(r.count) * have * D, 0.0f);
  const bool travels = !walks.empty() && !walks.front().empty();
  steps->assign(travels ? size_t(r.count) * have * 2 : 0, 0.0f);
  for (int b = 0, at = 0; b < r.count; ++b, at = 0)
    for (size_t k = 0; k < sizes.size(); at += sizes[k], ++k) {
      const size_t n = size_t(sizes[k]);
      std::copy_n(&poses[k][b * n * D], n * D, &(*made)[(size_t(b) * have + at) * D]);
      if (travels) std::copy_n(&walks[k][b * n * 2], n * 2, &(*steps)[(size_t(b) * have + at) * 2]);
    }
  return have;
}

}  // namespace

float sigma_scale_for(const Model& model, const RnnGenerateOptions& o) {
  return o.sigma_scale.value_or(model.fitted_sigma_scale().value_or(kDefaultSigmaScale));
}

float noise_seconds_for(const Model& model, const RnnGenerateOptions& o) {
  return o.noise_seconds.value_or(model.fitted_noise_seconds().value_or(kDefaultNoiseSeconds));
}

RnnGenerated generate_rnn(const Model& model, const Motion* prompt, int prompt_start,
                          const RnnGenerateOptions& o) {
  require_rnn(model);
  if (o.frames < 1) throw_bad_argument(fmt::format("frames must be >= 1, got {}", o.frames));
  if (o.count < 1) throw_bad_argument(fmt::format("count must be >= 1, got {}", o.count));
  check_sampling_controls(o);
  const int m = model.lookback();
  const int D = model.dims();
  const Context ctx = prompt_or_seed_context(model, prompt, prompt_start, o.seed);

  RnnGenerated out;
  out.context = ctx.what;
  out.context_frames = m;
  out.stateful = stateful_of(model, o);
  out.sigma_scale = sigma_scale_for(model, o);
  out.noise_seconds = noise_seconds_for(model, o);
  std::vector<float> steps;  // (count, frames, 2) for a travelling RNN
  const RolloutOptions r = rollout_options(model, o, out.stateful);
  int frames = o.frames;
  std::vector<float> made;  // (count, frames, D)
  if (!o.stop) {
    made = model.rollout(ctx.frames.data(), m, r, ctx.steps_or_null(), &steps);
  } else {
    frames = stoppable_rollout(model, ctx, r, *o.stop, &made, &steps);
    out.interrupted = frames < o.frames;
    if (frames == 0) return out;  // no takes: stopped before the first block
  }

  for (int b = 0; b < o.count; ++b) {
    // A travelling take walks by its own steps; any other holds the context's place.
    const float* take = made.data() + size_t(b) * frames * D;
    const std::vector<FrameTransform> where =
        steps.empty() ? ctx.transforms
                      : walk_of(model, ctx).walk(take, steps.data() + size_t(b) * frames * 2, frames);
    out.takes.push_back(invert_pipeline(model.pipeline(), take, frames,
                                        where.empty() ? nullptr : &where, model.like()));
  }
  return out;
}

struct RnnStream::State {
  const Model& model;
  RnnGenerateOptions options;
  bool stateful;
  Context ctx;  // what the frames continue; its frames are dropped once read
  RnnRollout rollout;
  TravelWalk walk;  // a travelling RNN's place, from one call to the next

  State(const Model& m, const RnnGenerateOptions& o, bool s, Context c)
      : model(m), options(o), stateful(s), ctx(std::move(c)),
        rollout(m.start_rollout(ctx.frames.data(), m.lookback(), one_take(m, o, s),
                                ctx.steps_or_null())),
        walk(walk_of(m, ctx)) {
    ctx.frames.clear();
    ctx.steps.clear();
  }
  static RolloutOptions one_take(const Model& m, const RnnGenerateOptions& o, bool s) {
    RolloutOptions r = rollout_options(m, o, s);
    r.count = 1;
    return r;
  }
};

RnnStream::RnnStream(const Model& model, const Motion* prompt, int prompt_start,
                     const RnnGenerateOptions& o) {
  require_rnn(model);
  check_sampling_controls(o);
  state_ = std::make_unique<State>(model, o, stateful_of(model, o),
                                   prompt_or_seed_context(model, prompt, prompt_start, o.seed));
}

RnnStream::RnnStream(RnnStream&&) noexcept = default;
RnnStream::~RnnStream() = default;

Motion RnnStream::next(int frames) {
  if (frames < 1) throw_bad_argument(fmt::format("frames must be >= 1, got {}", frames));
  State& s = *state_;
  std::vector<float> steps;
  const std::vector<float> made = s.rollout.next(frames, &steps);  // (frames, D)
  const std::vector<FrameTransform> where =
      steps.empty() ? s.ctx.transforms : s.walk.walk(made.data(), steps.data(), frames);
  return invert_pipeline(s.model.pipeline(), made.data(), frames,
                         where.empty() ? nullptr : &where, s.model.like());
}

void RnnStream::set_options(const RnnGenerateOptions& o) {
  check_sampling_controls(o);
  State& s = *state_;
  s.rollout.set_sampling(State::one_take(s.model, o, s.stateful));
  if (o.seed != s.options.seed) s.rollout.reseed(o.seed);
  s.options = o;
}

void RnnStream::restart(const Motion& context, bool keep_room) {
  State& s = *state_;
  require_model_points(s.model, context, "the context");
  if (context.frames < 1) throw_bad_argument("the context has no frames to continue from");
  const int rows = std::min(context.frames, s.model.lookback());
  Context c = room_context(s.model, context, context.frames, rows);
  s.rollout.restart(c.frames.data(), rows, c.steps_or_null());
  if (!keep_room) {
    s.walk = walk_of(s.model, c);
    s.ctx.transforms = std::move(c.transforms);
  }
  s.ctx.what = "restart";
}

bool RnnStream::rewind(int frames) {
  State& s = *state_;
  if (!s.model.meta().travels()) return s.rollout.rewind(frames);
  // Both or neither: a travelling take's place goes back with its frames.
  TravelWalk walk = s.walk;
  if (!walk.rewind(frames) || !s.rollout.rewind(frames)) return false;
  s.walk = std::move(walk);
  return true;
}

const std::string& RnnStream::context() const { return state_->ctx.what; }

}  // namespace choreo
