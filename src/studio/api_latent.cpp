// The pose AE's latent map (/api/models/:id/latent), two dancers compared on it
// (/api/models/:id/compare: both trajectories and their distance after time warping), drawing a
// path on it (/api/latent/decode) and the paper's sinusoidal perturbation (/api/latent/perturb), through the library's
// encode_trajectory, fit_latent_plane, resample_path, lift_from_plane and decode_trajectory.
#include <algorithm>
#include <cmath>

#include "eval/dtw.h"
#include "studio/ml_state.h"

namespace choreo::studio {

namespace {

std::shared_ptr<LatentMap> latent_map(Context& ctx, CachedModel& m) {
  {
    std::lock_guard<std::mutex> lock(ctx.ml->mutex);
    auto it = ctx.ml->latent_maps.find(m.record.id);
    if (it != ctx.ml->latent_maps.end()) return it->second;
  }
  std::vector<float> codes;
  std::vector<float> times;
  int rows = 0;
  const int latent = m.model.latent();
  for (int64_t id : m.record.trained_from) {
    if (!ctx.workspace->find_take(id)) continue;  // deleted since: its poses are no longer known
    const auto take = ctx.workspace->load_take(id);
    LatentTrajectory tr;
    {
      std::lock_guard<std::mutex> lock(m.mutex);
      tr = encode_trajectory(m.model, *take);
    }
    codes.insert(codes.end(), tr.codes.begin(), tr.codes.end());
    for (int f = 0; f < tr.frames; ++f)
      times.push_back(tr.frames > 1 ? float(f) / (tr.frames - 1) : 0.0f);
    rows += tr.frames;
  }
  if (rows < 2)
    throw ApiError(409, "model " + std::to_string(m.record.id) + " (" + m.record.name +
                            "): none of the takes it was trained on are in the workspace any more");
  auto map = std::make_shared<LatentMap>();
  map->plane = fit_latent_plane(codes, rows, latent);
  const std::vector<float> p2 = project_to_plane(map->plane, codes, rows);
  float extent = 1e-6f;
  for (float v : p2) extent = std::max(extent, std::abs(v));
  map->scale = 0.95f / extent;
  const int stride = std::max(1, int((rows + kLatentMapPoints - 1) / kLatentMapPoints));
  nlohmann::json points = nlohmann::json::array(), t = nlohmann::json::array();
  nlohmann::json drawn_codes = nlohmann::json::array();  // for t-SNE / UMAP in the browser
  for (int r = 0; r < rows; r += stride) {
    points.push_back({p2[size_t(r) * 2] * map->scale, p2[size_t(r) * 2 + 1] * map->scale});
    t.push_back(times[r]);
    drawn_codes.push_back(std::vector<float>(codes.begin() + size_t(r) * latent,
                                             codes.begin() + size_t(r + 1) * latent));
  }
  map->body = {{"model_id", m.record.id}, {"poses", rows},        {"points", points},
               {"t", t},                  {"latent", latent},     {"codes", drawn_codes}};
  std::lock_guard<std::mutex> lock(ctx.ml->mutex);
  return ctx.ml->latent_maps.emplace(m.record.id, map).first->second;
}

}  // namespace

void add_latent_routes(httplib::Server& http, Context& ctx) {
  http.Get(
      R"(/api/models/([^/]+)/latent)", [&ctx](const httplib::Request& req, httplib::Response& res) {
        auto m = cached_model(ctx, {{"model_id", path_id(req)}});
        require_family(*m, Family::PoseAe, "the latent map");
        auto map = latent_map(ctx, *m);
        nlohmann::json body = map->body;
        // ?codes=1: the latent codes of the drawn poses (and of the take), for the browser's
        // own projections (t-SNE, UMAP); without it the reply stays small.
        const bool with_codes = req.has_param("codes") && req.get_param_value("codes") == "1";
        if (!with_codes) body.erase("codes");
        if (req.has_param("take_id")) {
          const int64_t id = query_id(req, "take_id");
          const auto take = ctx.workspace->load_take(require_take(ctx, id).id);
          LatentTrajectory tr;
          {
            std::lock_guard<std::mutex> lock(m->mutex);
            tr = encode_trajectory(m->model, *take);
          }
          const std::vector<float> p2 = project_to_plane(map->plane, tr.codes, tr.frames);
          nlohmann::json path = nlohmann::json::array();
          for (int f = 0; f < tr.frames; ++f)
            path.push_back({p2[size_t(f) * 2] * map->scale, p2[size_t(f) * 2 + 1] * map->scale});
          body["take_path"] = path;
          if (with_codes) {
            nlohmann::json take_codes = nlohmann::json::array();
            for (int f = 0; f < tr.frames; ++f)
              take_codes.push_back(std::vector<float>(tr.codes.begin() + size_t(f) * tr.latent,
                                                      tr.codes.begin() + size_t(f + 1) * tr.latent));
            body["take_codes"] = take_codes;
          }
        }
        send_json(res, body);
      });

  // "By comparing trajectories in the same latent space, students can track their mastery":
  // both takes on the model's map, aligned in time (DTW on the latent codes), the distance per
  // aligned pair and the moments where it is largest.
  http.Get(R"(/api/models/([^/]+)/compare)", [&ctx](const httplib::Request& req,
                                                   httplib::Response& res) {
    auto m = cached_model(ctx, {{"model_id", path_id(req)}});
    require_family(*m, Family::PoseAe, "comparing two dancers");
    if (!req.has_param("a") || !req.has_param("b"))
      throw ApiError(400, "comparing two dancers needs ?a=TAKE_ID&b=TAKE_ID");
    const TakeRecord ra = require_take(ctx, query_id(req, "a"));
    const TakeRecord rb = require_take(ctx, query_id(req, "b"));
    const auto ta = ctx.workspace->load_take(ra.id), tb = ctx.workspace->load_take(rb.id);
    auto map = latent_map(ctx, *m);
    LatentTrajectory ea, eb;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      ea = encode_trajectory(m->model, *ta);
      eb = encode_trajectory(m->model, *tb);
    }
    const DtwAlignment al = align_dtw(ea.codes, ea.frames, eb.codes, eb.frames, ea.latent);
    auto path = [&](const LatentTrajectory& tr) {
      const std::vector<float> p2 = project_to_plane(map->plane, tr.codes, tr.frames);
      nlohmann::json out = nlohmann::json::array();
      for (int f = 0; f < tr.frames; ++f)
        out.push_back({p2[size_t(f) * 2] * map->scale, p2[size_t(f) * 2 + 1] * map->scale});
      return out;
    };
    nlohmann::json pairs = nlohmann::json::array(), moments = nlohmann::json::array();
    for (const auto& [i, j] : al.pairs) pairs.push_back({i, j});
    const int gap = std::max(1, int(al.pairs.size() / 20));
    for (int k : largest_differences(al, /*k=*/3, gap))
      moments.push_back({{"a_frame", al.pairs[k].first},
                         {"b_frame", al.pairs[k].second},
                         {"distance", al.distance[k]},
                         {"step", k}});
    send_json(res, {{"a", {{"take_id", ra.id}, {"name", ra.name}, {"path", path(ea)}}},
                    {"b", {{"take_id", rb.id}, {"name", rb.name}, {"path", path(eb)}}},
                    {"pairs", pairs},
                    {"distance", al.distance},
                    {"mean_distance", al.total / double(al.pairs.size())},
                    {"moments", moments}});
  });

  http.Post("/api/latent/decode", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    auto m = cached_model(ctx, body);
    require_family(*m, Family::PoseAe, "/api/latent/decode");
    const int frames = bounded(body, "frames", 120, 2, kMaxGenerateFrames);
    std::vector<float> codes;
    if (body.contains("codes")) {
      // A path drawn on a map the browser made (t-SNE, UMAP), already lifted to latent codes.
      const int latent = m->model.latent();
      const std::string expected = "'codes' must be an array of at least two arrays of " +
                                   std::to_string(latent) + " numbers (the model's latent size)";
      if (!body["codes"].is_array() || body["codes"].size() < 2) throw ApiError(400, expected);
      std::vector<float> raw;
      for (const auto& c : body["codes"]) {
        if (!c.is_array() || c.size() != size_t(latent)) throw ApiError(400, expected);
        for (const auto& v : c) {
          if (!v.is_number()) throw ApiError(400, expected);
          raw.push_back(v.get<float>());
        }
      }
      codes = resample_path(raw, int(body["codes"].size()), latent, frames);
    } else {
      if (!body.contains("path") || !body["path"].is_array() || body["path"].size() < 2)
        throw ApiError(400, "'path' must be an array of at least two [x, y] points");
      auto map = latent_map(ctx, *m);
      std::vector<float> points;
      for (const auto& p : body["path"]) {
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
          throw ApiError(400, "'path' points must be [x, y] number pairs");
        points.push_back(p[0].get<float>() / map->scale);
        points.push_back(p[1].get<float>() / map->scale);
      }
      const int rows = int(points.size() / 2);
      const std::vector<float> smooth = resample_path(points, rows, 2, frames);
      codes = lift_from_plane(map->plane, smooth, frames);
    }
    Motion dance;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      dance = decode_trajectory(m->model, codes, frames, nullptr);
    }
    const nlohmann::json settings = {{"kind", "latent-path"},
                                     {"path", body.contains("path") ? body["path"] : nlohmann::json()},
                                     {"projection", json_string(body, "projection", "pca")},
                                     {"frames", frames}};
    send_json(
        res,
        {{"variations",
          {loose_reply(ctx, std::move(dance), generated_info(m->record, std::nullopt, settings, 0),
                       m->record.name + "-drawn")}}});
  });

  http.Post("/api/latent/perturb", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    auto m = cached_model(ctx, body);
    require_family(*m, Family::PoseAe, "/api/latent/perturb");
    const int64_t take_id = take_id_of(body);
    const TakeRecord t = require_take(ctx, take_id);
    const auto take = ctx.workspace->load_take(take_id);
    Perturbation p;
    p.amplitude = float(json_number(body, "amplitude", 0.5));
    p.frequency = float(json_number(body, "frequency", 1.0));
    p.seed = seed_of(body);
    Motion out;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      const LatentTrajectory tr = encode_trajectory(m->model, *take);
      const std::vector<float> codes =
          perturb_trajectory(tr.codes, tr.frames, tr.latent, p, take->fps);
      out = decode_trajectory(m->model, codes, tr.frames, &tr.transforms);
    }
    const nlohmann::json settings = {
        {"kind", "perturb"}, {"amplitude", p.amplitude}, {"frequency", p.frequency}};
    send_json(
        res,
        {{"variations",
          {loose_reply(ctx, std::move(out), generated_info(m->record, take_id, settings, p.seed),
                       t.name + "-perturbed")}}});
  });
}

}  // namespace choreo::studio
