// The pose AE's latent map (/api/models/:id/latent), two dancers compared on it
// (/api/models/:id/compare: both trajectories and their distance after time warping), drawing a
// path on it (/api/latent/decode) and the paper's sinusoidal perturbation (/api/latent/perturb),
// through the library's fit_latent_map, decode_drawn_path (the same composition as `choreo
// latent decode`), encode_trajectory and project_to_plane.
#include <algorithm>
#include <cmath>

#include "eval/dtw.h"
#include "studio/ml_state.h"

namespace choreo::studio {

namespace {

std::shared_ptr<LatentMapReply> latent_map(Context& ctx, CachedModel& m) {
  {
    std::lock_guard<std::mutex> lock(ctx.ml->mutex);
    auto it = ctx.ml->latent_maps.find(m.record.id);
    if (it != ctx.ml->latent_maps.end()) return it->second;
  }
  std::vector<std::shared_ptr<const Motion>> takes;  // deleted since: their poses are gone
  std::vector<const Motion*> views;
  for (int64_t id : m.record.trained_from) {
    if (!ctx.workspace->find_take(id)) continue;
    takes.push_back(ctx.workspace->load_take(id));
    views.push_back(takes.back().get());
  }
  int poses = 0;
  for (const Motion* t : views) poses += t->frames;
  if (poses < 2)
    throw ApiError(409, "model " + std::to_string(m.record.id) + " (" + m.record.name +
                            "): none of the takes it was trained on are in the workspace any more");
  LatentMap fit;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    fit = fit_latent_map(m.model, views);
  }
  auto map = std::make_shared<LatentMapReply>();
  map->plane = fit.plane;
  map->scale = fit.scale;
  map->fit = std::move(fit);
  std::lock_guard<std::mutex> lock(ctx.ml->mutex);
  return ctx.ml->latent_maps.emplace(m.record.id, map).first->second;
}

// min(poses, max_points) poses spread evenly over all of them; their codes only when asked for.
nlohmann::json map_body(const CachedModel& m, const LatentMap& fit, size_t max_points,
                        bool with_codes) {
  const int rows = fit.rows, latent = fit.latent;
  const size_t kept = std::min(size_t(rows), max_points);
  nlohmann::json points = nlohmann::json::array(), t = nlohmann::json::array();
  nlohmann::json codes = nlohmann::json::array();
  for (size_t i = 0; i < kept; ++i) {
    const size_t r = i * size_t(rows) / kept;
    points.push_back({fit.points[size_t(r) * 2], fit.points[size_t(r) * 2 + 1]});
    t.push_back(fit.times[r]);
    if (with_codes)
      codes.push_back(std::vector<float>(fit.codes.begin() + size_t(r) * latent,
                                         fit.codes.begin() + size_t(r + 1) * latent));
  }
  nlohmann::json body = {{"model_id", m.record.id}, {"poses", rows}, {"points", points},
                         {"t", t},                  {"latent", latent}};
  if (with_codes) body["codes"] = codes;
  return body;
}

}  // namespace

void add_latent_routes(httplib::Server& http, Context& ctx) {
  http.Get(
      R"(/api/models/([^/]+)/latent)", [&ctx](const httplib::Request& req, httplib::Response& res) {
        auto m = cached_model(ctx, {{"model_id", path_id(req)}});
        require_family(*m, Family::PoseAe, "the latent map");
        auto map = latent_map(ctx, *m);
        // ?codes=1: the latent codes of the drawn poses (and of the take), for the browser's
        // own projections (t-SNE, UMAP); without it the reply stays small.
        const bool with_codes = req.has_param("codes") && req.get_param_value("codes") == "1";
        size_t max_points = kLatentMapPoints;
        if (req.has_param("points")) {
          int64_t n = -1;  // not a number: the range's message below says what is expected
          try {
            n = query_id(req, "points");
          } catch (const ApiError&) {
          }
          if (n < 2 || n > kLatentMapMaxPoints)
            throw ApiError(400, "?points=" + req.get_param_value("points") +
                                    ": expected a number of poses from 2 to " +
                                    std::to_string(kLatentMapMaxPoints));
          max_points = size_t(n);
        }
        nlohmann::json body = map_body(*m, map->fit, max_points, with_codes);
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
    // A path drawn on a map the browser made (t-SNE, UMAP) comes already lifted to latent
    // codes; one drawn on the PCA map comes as 2-D points in the map's plane.
    std::vector<float> points;
    int rows = 0, dims = 0;
    const LatentPlane* plane = nullptr;
    std::shared_ptr<LatentMapReply> map;
    if (body.contains("codes")) {
      dims = m->model.latent();
      const std::string expected = "'codes' must be an array of at least two arrays of " +
                                   std::to_string(dims) + " numbers (the model's latent size)";
      if (!body["codes"].is_array() || body["codes"].size() < 2) throw ApiError(400, expected);
      for (const auto& c : body["codes"]) {
        if (!c.is_array() || c.size() != size_t(dims)) throw ApiError(400, expected);
        for (const auto& v : c) {
          if (!v.is_number()) throw ApiError(400, expected);
          points.push_back(v.get<float>());
        }
      }
      rows = int(body["codes"].size());
    } else {
      if (!body.contains("path") || !body["path"].is_array() || body["path"].size() < 2)
        throw ApiError(400, "'path' must be an array of at least two [x, y] points");
      map = latent_map(ctx, *m);
      for (const auto& p : body["path"]) {
        if (!p.is_array() || p.size() != 2 || !p[0].is_number() || !p[1].is_number())
          throw ApiError(400, "'path' points must be [x, y] number pairs");
        points.push_back(p[0].get<float>() / map->scale);
        points.push_back(p[1].get<float>() / map->scale);
      }
      rows = int(points.size() / 2);
      dims = 2;
      plane = &map->plane;
    }
    Motion dance;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      dance = decode_drawn_path(m->model, points, rows, dims, frames, plane);
    }
    GeneratedTakeRecord settings;
    settings.kind = TakeKind::LatentPath;
    settings.frames = frames;
    settings.extra = {{"path", body.contains("path") ? body["path"] : nlohmann::json()},
                      {"projection", json_string(body, "projection", "pca")}};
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
    GeneratedTakeRecord settings;
    settings.kind = TakeKind::Perturb;
    settings.extra = {{"amplitude", p.amplitude}, {"frequency", p.frequency}};
    send_json(
        res,
        {{"variations",
          {loose_reply(ctx, std::move(out), generated_info(m->record, take_id, settings, p.seed),
                       t.name + "-perturbed")}}});
  });
}

}  // namespace choreo::studio
