// /api/generate (RNN continuation, or a dance from scratch without a take), /api/vary and
// /api/vary/keep (sequence-VAE variations of a phrase; with "joints", of one body region only,
// the rest the source's, as `choreo vary --joints`), /api/sample (phrases from the VAE's
// prior, as long as asked) and /api/variations/:vid/frames: each handler calls the library entry point the CLI
// uses (generate_rnn, vary_encoded, sample_chained) on a cached model.
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "edit/stitch.h"
#include "generate/phrase_chain.h"
#include "generate/rnn_generate.h"
#include "generate/sampling_controls.h"
#include "generate/vae_vary.h"
#include "motion/body_regions.h"
#include "motion/error.h"
#include "studio/ml_state.h"
#include "studio/take_io.h"

namespace choreo::studio {

void add_generate_routes(httplib::Server& http, Context& ctx) {
  http.Post("/api/generate", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    auto m = cached_model(ctx, body);
    require_family(*m, Family::Rnn, "/api/generate");
    RnnGenerateOptions o;
    o.frames = bounded(body, "frames", 120, 1, kMaxGenerateFrames);
    o.count = bounded(body, "count", 1, 1, kMaxCount);
    o.temperature = float(json_number(body, "temperature", o.temperature));
    // Unset: the model's own σ scale (generate/sigma_fit.h).
    if (body.contains("sigma_scale") && !body["sigma_scale"].is_null())
      o.sigma_scale = float(json_number(body, "sigma_scale", kDefaultSigmaScale));
    o.seed = seed_of(body);
    std::optional<int64_t> parent;
    std::shared_ptr<const Motion> prompt;
    int start = 0;
    if (body.contains("take_id") && !body["take_id"].is_null()) {
      parent = take_id_of(body);
      require_take(ctx, *parent);
      prompt = ctx.workspace->load_take(*parent);
      // "seed_frames": continue after this frame (the model reads the lookback frames before it).
      const int after =
          bounded(body, "seed_frames", std::min(prompt->frames, 30), 1, prompt->frames);
      start = std::max(0, after - m->model.lookback());
    }
    RnnGenerated g;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      g = generate_rnn(m->model, prompt.get(), start, o);
    }
    nlohmann::json takes = nlohmann::json::array();
    for (size_t k = 0; k < g.takes.size(); ++k) {
      GeneratedTakeRecord settings;
      settings.kind = TakeKind::Continue;
      settings.frames = o.frames;
      settings.temperature = o.temperature;
      settings.extra = {{"prompt_start", start}, {"context", g.context}};
      NewTake info = generated_info(m->record, parent, settings, o.seed + k);
      const std::string base = parent ? require_take(ctx, *parent).name : m->record.name;
      info.name = base + "-continued";
      takes.push_back(ctx.workspace->add_take(g.takes[k], info).to_json());
    }
    send_json(res, {{"take", takes[0]}, {"takes", takes}}, 201);
  });

  http.Post("/api/vary", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    auto m = cached_model(ctx, body);
    require_family(*m, Family::SeqVae, "/api/vary");
    const int64_t take_id = take_id_of(body);
    const TakeRecord t = require_take(ctx, take_id);
    const auto source = ctx.workspace->load_take(take_id);
    VaryOptions o;
    o.sigma = float(json_number(body, "sigma", 1.0));
    check_control(kSigma, o.sigma);  // a bad σ is a 400 like every Error
    o.count = bounded(body, "count", 1, 1, kMaxCount);
    o.seed = seed_of(body);
    const int l = m->model.seq_len();
    if (source->frames < l)
      throw ApiError(400, "take " + std::to_string(take_id) + " (" + t.name + ") has " +
                              std::to_string(source->frames) +
                              " frames; the model varies phrases of " + std::to_string(l));
    // The phrase starting at the frame on stage, moved back so that a whole phrase fits.
    const int start =
        int(std::clamp<int64_t>(json_integer(body, "start", 0), 0, source->frames - l));
    const int frames = bounded(body, "frames", l, l, source->frames - start);
    const std::string joints = json_string(body, "joints", "");
    const std::vector<int> region =
        joints.empty() ? std::vector<int>{} : resolve_region(*source, joints);
    std::vector<Motion> out;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      out = vary_encoded(m->model, m->encoding(take_id, *source, start, frames), o);
    }
    nlohmann::json list = nlohmann::json::array();
    for (size_t k = 0; k < out.size(); ++k) {
      char sigma[16];
      std::snprintf(sigma, sizeof sigma, "%.2f", o.sigma);
      GeneratedTakeRecord settings;
      settings.kind = TakeKind::Vary;
      settings.sigma = o.sigma;
      settings.start = start;
      settings.frames = frames;
      if (!joints.empty()) settings.extra["joints"] = joints;
      if (!region.empty()) out[k] = attach_region(out[k], *source, start, region);
      list.push_back(loose_reply(ctx, std::move(out[k]),
                                 generated_info(m->record, take_id, settings, o.seed + k),
                                 t.name + "-vary-s" + sigma));
    }
    send_json(res, {{"variations", list}, {"start", start}});
  });

  http.Post("/api/vary/keep", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    const std::string vid = json_string(body, "vid", "");
    Loose loose;
    {
      std::lock_guard<std::mutex> lock(ctx.ml->mutex);
      auto it = ctx.ml->loose.find(vid);
      if (it == ctx.ml->loose.end())
        throw ApiError(404, "no variation '" + vid + "' to keep (only the last " +
                                std::to_string(kKeptVariations) + " are remembered)");
      loose = it->second;
    }
    send_json(res, {{"take", ctx.workspace->add_take(loose.motion, loose.info).to_json()}}, 201);
  });

  http.Post("/api/sample", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    auto m = cached_model(ctx, body);
    require_family(*m, Family::SeqVae, "/api/sample");
    const int count = bounded(body, "count", 1, 1, kMaxCount);
    const float sigma = float(json_number(body, "sigma", 1.0));
    check_control(kSigma, sigma);
    const uint64_t seed = seed_of(body);
    // As long as asked ("frames", or "seconds"; 4 s by default): the model's phrases chained
    // with seams it generates, as `choreo sample --frames`.
    const float fps = m->model.like().fps;
    int frames = 0;
    if (body.contains("frames")) {
      frames = bounded(body, "frames", 1, 1, kMaxGenerateFrames);
    } else {
      const double asked = std::round(json_number(body, "seconds", kDefaultChainSeconds) * fps);
      if (!(asked >= 1 && asked <= kMaxGenerateFrames))
        throw_bad_argument(fmt::format("'seconds' gives {:g} frames at the model's {:g} fps; expected 1 to {}",
                                       asked, fps, kMaxGenerateFrames));
      frames = int(asked);
    }
    ChainOptions chain;
    chain.frames = frames;
    chain.count = count;
    chain.sigma = sigma;
    chain.seed = seed;
    std::vector<Motion> out;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      out = sample_chained(m->model, chain);
    }
    nlohmann::json list = nlohmann::json::array();
    GeneratedTakeRecord settings;
    settings.kind = TakeKind::Sample;
    settings.sigma = sigma;
    for (size_t k = 0; k < out.size(); ++k)
      list.push_back(loose_reply(ctx, std::move(out[k]),
                                 generated_info(m->record, std::nullopt, settings, seed + k),
                                 m->record.name + "-sample"));
    send_json(res, {{"variations", list}});
  });
}

}  // namespace choreo::studio
