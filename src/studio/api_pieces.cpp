// /api/pieces: the timeline. A piece's body is {"clips":[{"take_id","in","out"}],
// "seams":[{"frames", "model_id"?, "seed"?}]}: clips play in order, and seam k joins clip k to
// clip k + 1 over its frames (compose/piece.h lays them out and cross-fades them). A seam that
// names an rnn or seq-vae model is *generated*: its frames are made anew by fill_motion
// (generate/fill.h) so that the dance flows from clip k's frames before it into clip k + 1's
// after it, as the dancer would move, not as an average of two bodies (the seam's "seed", 0 when
// absent, makes every composition of a version the same). A seam naming a pose AE walks its
// latent space in a straight line from the seam's first pose to its last. Pieces saved before
// seams were generated keep their bodies: a sequence-VAE seam, which used to be the VAE's σ = 0
// reading of the cross-faded frames, is generated now. The catalogue keeps every saved version
// (undo/redo survive a reload); frames and exports compose the piece from its takes on each
// request.
#include <algorithm>
#include <cmath>

#include "compose/piece.h"
#include "export/html_player.h"
#include "generate/fill.h"
#include "generate/latent_paths.h"
#include "motion/error.h"
#include "motion/take_record.h"
#include "studio/ml_state.h"
#include "studio/take_io.h"

namespace choreo::studio {

namespace {

constexpr int kMaxClips = 500;

struct ParsedPiece {
  nlohmann::json body;  // normalised: every clip with its in and out
  std::vector<int64_t> take_ids;
  std::vector<ClipSpan> spans;
  std::vector<int> seams;
  std::vector<std::optional<int64_t>> seam_models;  // a pose AE, rnn or sequence VAE per model seam
  std::vector<uint64_t> seam_seeds;
};

int clip_field(const nlohmann::json& clip, const char* key, int fallback, size_t k) {
  if (!clip.contains(key)) return fallback;
  if (!clip[key].is_number_integer())
    throw ApiError(400, "clip " + std::to_string(k + 1) + ": '" + key + "' must be a frame number");
  return int(std::clamp<int64_t>(clip[key].get<int64_t>(), -1, 1 << 30));
}

// Checks a piece body against the catalogue: every clip names a take that exists, trims lie
// inside it, seams are at least a frame and no two clips overlap. An empty piece is allowed
// (the timeline before anything is placed on it).
ParsedPiece parse_piece(Context& ctx, const nlohmann::json& body) {
  ParsedPiece p;
  const nlohmann::json clips = body.contains("clips") ? body["clips"] : nlohmann::json::array();
  const nlohmann::json seams = body.contains("seams") ? body["seams"] : nlohmann::json::array();
  if (!clips.is_array())
    throw ApiError(400, "'clips' must be an array of {take_id, in, out} objects");
  if (!seams.is_array()) throw ApiError(400, "'seams' must be an array of {frames} objects");
  if (clips.size() > size_t(kMaxClips))
    throw ApiError(400, "a piece holds at most " + std::to_string(kMaxClips) + " clips");
  p.body = {{"clips", nlohmann::json::array()}, {"seams", nlohmann::json::array()}};
  for (size_t k = 0; k < clips.size(); ++k) {
    const nlohmann::json& c = clips[k];
    const std::string where = "clip " + std::to_string(k + 1);
    if (!c.is_object() || !c.contains("take_id") || !c["take_id"].is_number_integer())
      throw ApiError(400, where + ": expected {\"take_id\": ID, \"in\": FRAME, \"out\": FRAME}");
    const int64_t id = c["take_id"].get<int64_t>();
    const auto take = ctx.workspace->find_take(id);
    if (!take) throw ApiError(400, where + ": no take with id " + std::to_string(id));
    const int in = clip_field(c, "in", 0, k);
    const int out = clip_field(c, "out", take->frames, k);
    p.take_ids.push_back(id);
    p.spans.push_back({take->frames, in, out});
    p.body["clips"].push_back({{"take_id", id}, {"in", in}, {"out", out}});
  }
  for (size_t k = 0; k < seams.size(); ++k) {
    const nlohmann::json& s = seams[k];
    if (!s.is_object() || !s.contains("frames") || !s["frames"].is_number_integer())
      throw ApiError(400, "seam " + std::to_string(k + 1) + ": expected {\"frames\": N}");
    const int frames = int(std::clamp<int64_t>(s["frames"].get<int64_t>(), -1, 1 << 30));
    p.seams.push_back(frames);
    nlohmann::json seam = {{"frames", frames}};
    std::optional<int64_t> model;
    if (s.contains("model_id") && !s["model_id"].is_null()) {
      if (!s["model_id"].is_number_integer())
        throw ApiError(400, "seam " + std::to_string(k + 1) +
                                ": 'model_id' must be the id of an rnn or seq-vae model (a "
                                "generated seam) or a pose autoencoder (a latent walk), or null "
                                "for a cross-fade");
      model = s["model_id"].get<int64_t>();
      const auto record = ctx.workspace->find_model(*model);
      const bool usable = record && (record->family == "pose-ae" || record->family == "seq-vae" ||
                                     record->family == "rnn");
      if (!usable)
        throw ApiError(400, "seam " + std::to_string(k + 1) + ": model " + std::to_string(*model) +
                                (record ? " is a " + record->family + " model" : " does not exist") +
                                "; a seam is generated by an rnn or seq-vae model or walks a pose "
                                "autoencoder's latent space");
      seam["model_id"] = *model;
    }
    uint64_t seed = 0;
    if (s.contains("seed") && !s["seed"].is_null()) {
      if (!s["seed"].is_number_unsigned())
        throw ApiError(400, "seam " + std::to_string(k + 1) +
                                ": 'seed' must be a non-negative integer");
      seed = s["seed"].get<uint64_t>();
      seam["seed"] = seed;
    }
    p.seam_models.push_back(model);
    p.seam_seeds.push_back(seed);
    p.body["seams"].push_back(seam);
  }
  if (!p.spans.empty() || !p.seams.empty()) lay_out_piece(p.spans, p.seams);  // throws (400)
  return p;
}

// The piece row for the browser, with where each clip starts and the piece's length.
nlohmann::json piece_json(Context& ctx, const PieceRecord& piece) {
  nlohmann::json j = piece.to_json();
  j["layout"] = {{"starts", nlohmann::json::array()}, {"frames", 0}};
  try {
    const ParsedPiece p = parse_piece(ctx, piece.body);
    if (!p.spans.empty()) {
      const PieceLayout l = lay_out_piece(p.spans, p.seams);
      j["layout"] = {{"starts", l.starts}, {"frames", l.frames}};
    }
  } catch (const std::exception& e) {
    // A take it uses was deleted since: the piece is listed, with the reason it cannot play.
    j["problem"] = e.what();
  }
  return j;
}

PieceRecord require_piece(Context& ctx, int64_t id) {
  auto p = ctx.workspace->find_piece(id);
  if (!p) throw ApiError(404, "no piece with id " + std::to_string(id));
  return *p;
}

// The cross-faded seam gives the frames' places in the room (their transforms) and the two
// ends; its poses are replaced by the pose AE's decoding of the straight line between the ends.
void pose_ae_seam(CachedModel& m, Motion& out, int at, int n) {
  require_family(m, Family::PoseAe, "a latent seam");
  const Motion seam = out.slice(at, at + n);
  Motion walked;
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    const LatentTrajectory tr = encode_trajectory(m.model, seam);
    std::vector<float> codes(tr.codes.size());
    for (int f = 0; f < n; ++f) {
      const float t = n > 1 ? float(f) / (n - 1) : 0.0f;
      for (int z = 0; z < tr.latent; ++z)
        codes[size_t(f) * tr.latent + z] =
            (1.0f - t) * tr.codes[z] + t * tr.codes[size_t(n - 1) * tr.latent + z];
    }
    walked = decode_trajectory(m.model, codes, n, &tr.transforms);
  }
  if (walked.frames != n || walked.points != out.points)
    throw ApiError(500, "a latent seam decoded to " + std::to_string(walked.frames) +
                            " frames of " + std::to_string(walked.points) + " points, expected " +
                            std::to_string(n) + " of " + std::to_string(out.points));
  std::copy(walked.positions.begin(), walked.positions.end(),
            out.positions.begin() + size_t(at) * out.points * 3);
}

// The seam's frames [at, at + n) made anew by the model, as the Direct panel's Regenerate makes
// a stretch of a take: the frames before it are clip k's, those after it clip k + 1's (already
// moved and turned to meet it by compose_piece), and everything outside the seam stays exactly
// as composed. The library's refusals (an rnn seam at the piece's first frame, a model of other
// points) are 400s naming the seam.
void generated_seam(CachedModel& m, Motion& out, int at, int n, uint64_t seed, size_t k) {
  FillRequest request;
  request.gaps = {{at, at + n}};
  FillOptions o;
  o.seed = seed;
  std::vector<Motion> made;
  try {
    std::lock_guard<std::mutex> lock(m.mutex);
    made = fill_motion(m.model, out, request, o);
  } catch (const Error& e) {
    if (e.kind() != ErrorKind::BadArgument && e.kind() != ErrorKind::BadInput) throw;
    throw ApiError(400, "seam " + std::to_string(k + 1) + " (" + m.record.name + "): " + e.what());
  }
  out = std::move(made.at(0));
}

Motion compose(Context& ctx, const PieceRecord& piece) {
  const ParsedPiece p = parse_piece(ctx, piece.body);
  if (p.spans.empty())
    throw ApiError(409, "piece " + std::to_string(piece.id) + " (" + piece.name +
                            ") has no clips yet: place a take on the timeline first");
  std::vector<std::shared_ptr<const Motion>> takes;
  std::vector<PieceClip> clips;
  for (size_t k = 0; k < p.take_ids.size(); ++k) {
    takes.push_back(ctx.workspace->load_take(p.take_ids[k]));
    clips.push_back({takes.back().get(), p.spans[k].begin, p.spans[k].end});
  }
  Motion out = compose_piece(clips, p.seams);
  const PieceLayout layout = lay_out_piece(p.spans, p.seams);
  for (size_t k = 0; k < p.seams.size(); ++k) {
    if (!p.seam_models[k]) continue;
    const int n = p.seams[k], at = layout.starts[k + 1];
    auto m = cached_model(ctx, {{"model_id", *p.seam_models[k]}});
    if (m->model.family() == Family::PoseAe)
      pose_ae_seam(*m, out, at, n);
    else
      generated_seam(*m, out, at, n, p.seam_seeds[k], k);
  }
  return out;
}

std::string piece_name(const nlohmann::json& body) {
  const std::string name = json_string(body, "name", "");
  if (name.size() > 200) throw ApiError(400, "'name' is longer than 200 characters");
  return name;
}

}  // namespace

void add_piece_routes(httplib::Server& http, Context& ctx) {
  http.Get("/api/pieces", [&ctx](const httplib::Request&, httplib::Response& res) {
    nlohmann::json list = nlohmann::json::array();
    for (const auto& p : ctx.workspace->list_pieces()) list.push_back(piece_json(ctx, p));
    send_json(res, {{"pieces", list}});
  });

  http.Post("/api/pieces", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    const ParsedPiece p = parse_piece(ctx, body);
    send_json(res, {{"piece", piece_json(ctx, ctx.workspace->add_piece(piece_name(body), p.body))}},
              201);
  });

  http.Get(R"(/api/pieces/([^/]+))", [&ctx](const httplib::Request& req, httplib::Response& res) {
    send_json(res, {{"piece", piece_json(ctx, require_piece(ctx, path_id(req)))}});
  });

  // A new version; the body is the whole piece (clips and seams), optionally a new name.
  http.Put(R"(/api/pieces/([^/]+))", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const int64_t id = require_piece(ctx, path_id(req)).id;
    const nlohmann::json body = parse_json_body(req);
    const ParsedPiece p = parse_piece(ctx, body);
    const std::string name = piece_name(body);
    for (const auto& other : ctx.workspace->list_pieces())
      if (!name.empty() && other.name == name && other.id != id)
        throw ApiError(409, "a piece named '" + name + "' already exists (id " +
                                std::to_string(other.id) + ")");
    send_json(res, {{"piece", piece_json(ctx, ctx.workspace->save_piece(id, p.body, name))}});
  });

  for (const auto& [route, delta] : {std::pair{R"(/api/pieces/([^/]+)/undo)", -1},
                                     std::pair{R"(/api/pieces/([^/]+)/redo)", +1}}) {
    const int d = delta;
    http.Post(route, [&ctx, d](const httplib::Request& req, httplib::Response& res) {
      const PieceRecord piece = require_piece(ctx, path_id(req));
      if (d < 0 ? piece.version <= 1 : piece.version >= piece.latest)
        throw ApiError(409, "piece " + std::to_string(piece.id) + " has nothing to " +
                                (d < 0 ? "undo" : "redo"));
      send_json(res, {{"piece", piece_json(ctx, ctx.workspace->step_piece(piece.id, d))}});
    });
  }

  http.Delete(R"(/api/pieces/([^/]+))", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const int64_t id = path_id(req);
    if (!ctx.workspace->delete_piece(id)) throw ApiError(404, "no piece with id " + std::to_string(id));
    send_json(res, {{"deleted", id}});
  });

  // The composed piece as the stage draws it: metadata here, frames from /frames.
  http.Get(R"(/api/pieces/([^/]+)/meta)", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const PieceRecord piece = require_piece(ctx, path_id(req));
    nlohmann::json j = take_metadata(compose(ctx, piece));
    j["name"] = piece.name;
    j["version"] = piece.version;
    send_json(res, j);
  });

  http.Get(R"(/api/pieces/([^/]+)/frames)",
           [&ctx](const httplib::Request& req, httplib::Response& res) {
             const Motion m = compose(ctx, require_piece(ctx, path_id(req)));
             res.set_header("X-Frames", std::to_string(m.frames));
             res.set_header("X-Points", std::to_string(m.points));
             res.set_header("X-Fps", std::to_string(m.fps));
             res.set_content(frames_little_endian(m), "application/octet-stream");
           });

  http.Get(R"(/api/pieces/([^/]+)/export)", [&ctx](const httplib::Request& req,
                                                   httplib::Response& res) {
    const PieceRecord piece = require_piece(ctx, path_id(req));
    const std::string format = req.has_param("format") ? req.get_param_value("format") : "json";
    const std::string rig = req.has_param("rig") ? req.get_param_value("rig") : "source";
    const Motion m = compose(ctx, piece);
    ExportedFile file;
    if (format == "html") {
      file = {render_html({m}, {piece.name}, load_three_js(find_three_js(""))), "html",
              "text/html; charset=utf-8"};
    } else {
      try {
        file = export_motion(m, format, piece.name, rig);
      } catch (const Error& e) {
        const FormatInfo* f = find_format(format);
        if (f && f->fitted && e.kind() != ErrorKind::Io && e.kind() != ErrorKind::BadArgument)
          throw ApiError(422, e.what());
        if (e.kind() == ErrorKind::BadArgument) {
          const std::string what = e.what();
          throw ApiError(400, what.rfind("export format", 0) == 0 ? what + " (or html for a piece)" : what);
        }
        throw;
      }
    }
    res.set_header("Content-Disposition",
                   "attachment; filename=\"" + slug(piece.name) + "." + file.extension + "\"");
    res.set_content(file.bytes, file.content_type.c_str());
  });

  // The piece as a new generated take, so that it can be varied, continued or trained on.
  http.Post(R"(/api/pieces/([^/]+)/take)", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const PieceRecord piece = require_piece(ctx, path_id(req));
    NewTake info;
    info.name = piece.name;
    info.kind = "generated";
    GeneratedTakeRecord settings;
    settings.kind = TakeKind::Piece;
    settings.extra = {{"piece_id", piece.id}, {"version", piece.version}};
    info.settings = settings.to_json();
    send_json(res, {{"take", ctx.workspace->add_take(compose(ctx, piece), info).to_json()}}, 201);
  });
}

}  // namespace choreo::studio
