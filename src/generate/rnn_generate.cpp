#include "generate/rnn_generate.h"

#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "generate/rnn_sampler.h"
#include "models/model_impl.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo {

namespace {

bool generic_names(const std::vector<std::string>& names) {
  for (size_t i = 0; i < names.size(); ++i)
    if (names[i] != "p" + std::to_string(i)) return false;
  return true;
}

// Canonical (rows, D) -> the model's space (PCA codes for a PCA model).
std::vector<float> to_model(const Model& model, const std::vector<float>& canonical, int rows) {
  if (!model.pca()) return canonical;
  return model.pca()->transform(canonical.data(), rows);
}

struct Context {
  std::vector<float> frames;  // (m, D) canonical
  std::vector<FrameTransform> transforms;
  std::string what;
};

// The unconditional start: see the header for the order tried.
Context unconditional_context(const Model& model, int m, uint64_t seed) {
  const int D = model.dims();
  Context c;
  const auto& meta = model.meta();
  if (meta.contains("seed_frames") && meta["seed_frames"].is_array() && !meta["seed_frames"].empty()) {
    std::vector<std::vector<float>> rows = meta["seed_frames"].get<std::vector<std::vector<float>>>();
    for (const auto& r : rows)
      if (int(r.size()) != D) throw_bad_input("model", fmt::format("seed_frames rows have {} values, expected {}", r.size(), D));
    const int start = int(rows.size()) > m ? int(seed % uint64_t(rows.size() - m + 1)) : 0;
    for (int i = 0; i < m; ++i) {
      const auto& r = rows[std::min<size_t>(size_t(start + i), rows.size() - 1)];
      c.frames.insert(c.frames.end(), r.begin(), r.end());
    }
    c.what = "seed_frames";
    return c;
  }
  if (meta.contains("data") && meta["data"].contains("files") && meta["data"]["files"].is_array()) {
    const auto& files = meta["data"]["files"];
    for (size_t i = 0; i < files.size(); ++i) {
      const auto& f = files[(seed + i) % files.size()];
      const std::string path = f.value("path", "");
      if (path.empty() || !std::filesystem::exists(path)) continue;
      try {
        ReadOptions read;
        read.fps = model.like().fps;
        Motion take = read_motion(path, read);
        if (take.points != model.points() || take.frames < m) continue;
        Prepared p = apply_pipeline(model.pipeline(), take);
        const int start = int((seed * 2654435761ull) % uint64_t(take.frames - m + 1));
        c.frames.assign(p.data.begin() + size_t(start) * D, p.data.begin() + size_t(start + m) * D);
        c.what = fmt::format("training file {} frame {}", path, start);
        return c;
      } catch (const Error&) {
        continue;  // a moved or changed file: try the next one
      }
    }
  }
  if (model.pca()) {
    for (int i = 0; i < m; ++i) c.frames.insert(c.frames.end(), model.pca()->mean.begin(), model.pca()->mean.end());
    c.what = "mean pose";
    return c;
  }
  throw_bad_argument(
      "the model stores no seed frames, its training files are not readable and it has no PCA "
      "mean pose: pass --prompt FILE to start from");
}

}  // namespace

void require_model_points(const Model& model, const Motion& take, const std::string& what) {
  const Motion& like = model.like();
  if (take.points != model.points())
    throw_bad_argument(fmt::format("{} has {} points, the model was trained on {} points", what,
                                   take.points, model.points()));
  if (!generic_names(take.names) && !generic_names(like.names))
    for (int p = 0; p < take.points; ++p)
      if (take.names[p] != like.names[p])
        throw_bad_argument(fmt::format("{}: point {} is '{}', the model's point {} is '{}'", what, p,
                                       take.names[p], p, like.names[p]));
}

RnnGenerated generate_rnn(const Model& model, const Motion* prompt, int prompt_start,
                          const RnnGenerateOptions& o) {
  if (model.family() != Family::Rnn)
    throw_bad_argument(fmt::format("generate needs a rnn model, this is a {} model",
                                   to_string(model.family())));
  if (o.frames < 1) throw_bad_argument(fmt::format("--frames must be >= 1, got {}", o.frames));
  if (o.count < 1) throw_bad_argument(fmt::format("--count must be >= 1, got {}", o.count));
  if (!(o.temperature >= 0)) throw_bad_argument(fmt::format("--temperature must be >= 0, got {}", o.temperature));
  if (!(o.sigma_scale >= 0)) throw_bad_argument(fmt::format("--sigma-scale must be >= 0, got {}", o.sigma_scale));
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

  torch::NoGradGuard no_grad;
  const auto& impl = model.impl();
  RnnSampler sampler(*impl.net.rnn);
  const int Dm = sampler.dims();
  const std::vector<float> seed_one = to_model(model, ctx.frames, m);  // (m, Dm)
  std::vector<float> seed(size_t(o.count) * m * Dm);
  for (int b = 0; b < o.count; ++b) std::copy(seed_one.begin(), seed_one.end(), seed.begin() + size_t(b) * m * Dm);
  std::vector<std::mt19937_64> rngs;
  for (int b = 0; b < o.count; ++b) rngs.emplace_back(o.seed + uint64_t(b));
  MdnSampling s;
  s.temperature = o.temperature;
  s.sigma_scale = o.sigma_scale;
  const double fps = model.like().fps > 0 ? model.like().fps : 30.0;
  s.smoothness = o.noise_seconds > 0 ? float(std::exp(-1.0 / (o.noise_seconds * fps))) : 0.0f;
  s.mean = o.mean;
  RnnSampler::Constrain constrain;
  const BodyModel& body = model.body();
  const Placement& where = impl.placement;
  auto keep = [&](float* frame) {
    project_onto_body(body, frame);
    keep_in_place(where, frame);
  };
  if (o.keep_body && (!body.empty() || !where.empty())) {
    constrain = [&](float* frames, int count) {
      if (!model.pca()) {
        for (int i = 0; i < count; ++i) keep(frames + size_t(i) * D);
        return;
      }
      std::vector<float> canonical = model.pca()->inverse(frames, count);  // (count, D)
      for (int i = 0; i < count; ++i) keep(canonical.data() + size_t(i) * D);
      const std::vector<float> codes = model.pca()->transform(canonical.data(), count);
      std::copy(codes.begin(), codes.end(), frames);
    };
  }
  std::vector<float> made =
      sampler.rollout(seed.data(), o.count, m, o.frames, m, out.stateful, s, rngs, constrain);

  for (int b = 0; b < o.count; ++b) {
    const float* rows = made.data() + size_t(b) * o.frames * Dm;
    std::vector<float> canonical = model.pca() ? model.pca()->inverse(rows, o.frames)
                                               : std::vector<float>(rows, rows + size_t(o.frames) * D);
    // PCA codes cannot hold the body exactly: project once more after the last inverse.
    if (constrain && model.pca())
      for (int t = 0; t < o.frames; ++t) keep(canonical.data() + size_t(t) * D);
    out.takes.push_back(invert_pipeline(model.pipeline(), canonical.data(), o.frames,
                                        ctx.transforms.empty() ? nullptr : &ctx.transforms, model.like()));
  }
  return out;
}

}  // namespace choreo
