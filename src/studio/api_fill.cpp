// /api/fill: directed generation for the Direct panel, a thin layer over fill_motion
// (generate/fill.h), as `choreo fill` is. The stretches to make anew, an optional body region,
// keys and a floor path come as JSON; the K choices come back as unsaved variations (each sends
// only the frames around the gaps, `shown`), kept with /api/vary/keep as a new take whose parent
// is the source. The source take is never changed, so going back to it is the undo.
#include <algorithm>
#include <cmath>
#include <sstream>

#include "generate/fill.h"
#include "motion/body_regions.h"
#include "studio/ml_state.h"

namespace choreo::studio {

namespace {

// A number as the library's text readers take it back without loss (nlohmann writes the
// shortest spelling that round-trips).
std::string number_text(const nlohmann::json& v) { return v.dump(); }

std::vector<Gap> gaps_of(const nlohmann::json& body) {
  const char* expected =
      "'gaps' must be a non-empty array of [start, end] frame pairs, e.g. [[120, 180]]";
  if (!body.contains("gaps") || !body["gaps"].is_array() || body["gaps"].empty())
    throw ApiError(400, expected);
  std::vector<Gap> gaps;
  for (const nlohmann::json& g : body["gaps"]) {
    if (!g.is_array() || g.size() != 2 || !g[0].is_number_integer() || !g[1].is_number_integer())
      throw ApiError(400, std::string(expected) + "; got " + g.dump());
    const auto clamp = [](int64_t v) { return int(std::clamp<int64_t>(v, -1, 1 << 30)); };
    gaps.push_back({clamp(g[0].get<int64_t>()), clamp(g[1].get<int64_t>())});
  }
  return gaps;
}

// The keys as the keys file spells them ("FRAME, JOINT [, X, Y, Z]"), read by the library's
// own reader, so that an unknown joint or a bad frame gets the message the CLI gives (its line
// is the key's place in the list: "keys:2: ...").
std::vector<FillKey> keys_of(const nlohmann::json& body, const Motion& take) {
  if (!body.contains("keys") || body["keys"].is_null()) return {};
  const char* expected =
      "'keys' must be an array of {\"frame\": F, \"joint\"?: NAME, \"at\"?: [x, y, z]} objects";
  if (!body["keys"].is_array()) throw ApiError(400, expected);
  std::ostringstream text;
  for (const nlohmann::json& k : body["keys"]) {
    if (!k.is_object() || !k.contains("frame") || !k["frame"].is_number_integer())
      throw ApiError(400, std::string(expected) + "; got " + k.dump());
    std::string joint = "*";
    if (k.contains("joint") && !k["joint"].is_null()) {
      if (!k["joint"].is_string() || k["joint"].get<std::string>().empty())
        throw ApiError(
            400, "a key's 'joint' must be a joint name, or left out for the whole body; got " +
                     k["joint"].dump());
      joint = k["joint"].get<std::string>();
      if (joint.find_first_of(",#\n\r") != std::string::npos)
        throw ApiError(400, "a key's joint '" + joint + "' is not one of the take's joint names");
    }
    text << k["frame"].get<int64_t>() << ", " << joint;
    if (k.contains("at") && !k["at"].is_null()) {
      const nlohmann::json& at = k["at"];
      if (!at.is_array() || at.size() != 3 || !at[0].is_number() || !at[1].is_number() ||
          !at[2].is_number())
        throw ApiError(
            400, "a key's 'at' must be [x, y, z] (the take's room and unit); got " + at.dump());
      text << ", " << number_text(at[0]) << ", " << number_text(at[1]) << ", "
           << number_text(at[2]);
    }
    text << "\n";
  }
  return parse_keys(text.str(), "keys", take);
}

// [[seconds, x, z], ...] as the path file's rows, read by the library's reader.
std::vector<PathPoint> path_of(const nlohmann::json& body) {
  if (!body.contains("path") || body["path"].is_null()) return {};
  const char* expected =
      "'path' must be an array of [seconds, x, z] rows (the take's horizontal coordinates)";
  if (!body["path"].is_array()) throw ApiError(400, expected);
  if (body["path"].empty()) return {};
  std::ostringstream text;
  for (const nlohmann::json& row : body["path"]) {
    if (!row.is_array() || row.size() != 3 || !row[0].is_number() || !row[1].is_number() ||
        !row[2].is_number())
      throw ApiError(400, std::string(expected) + "; got " + row.dump());
    text << number_text(row[0]) << ", " << number_text(row[1]) << ", " << number_text(row[2])
         << "\n";
  }
  return parse_path(text.str(), "path");
}

}  // namespace

void add_fill_routes(httplib::Server& http, Context& ctx) {
  http.Post("/api/fill", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    const int64_t take_id = take_id_of(body);
    const TakeRecord t = require_take(ctx, take_id);
    const auto source = ctx.workspace->load_take(take_id);
    // The whole request is checked before the model loads or works, as `choreo fill` does.
    FillRequest request;
    request.gaps = gaps_of(body);
    const std::string joints = json_string(body, "joints", "");
    if (!joints.empty()) request.joints = resolve_region(*source, joints);
    request.keys = keys_of(body, *source);
    request.path = path_of(body);
    request.keys_file = "keys";  // messages name the field and the key's place: "keys:2: ..."
    request.path_file = "path";
    validate_fill_request(request, *source);
    FillOptions o;
    o.count = bounded(body, "count", 1, 1, kMaxCount);
    // The frames each choice sends: the gaps and `context` frames either side (the rest is the
    // source's own, which the page has); the whole take is kept.
    const int context =
        bounded(body, "context", int(std::lround(source->fps * 0.5f)), 0, source->frames);
    o.seed = seed_of(body);
    auto m = cached_model(ctx, body);
    std::vector<Motion> out;
    {
      std::lock_guard<std::mutex> lock(m->mutex);
      out = fill_motion(m->model, *source, request, o);
    }
    nlohmann::json gaps = nlohmann::json::array();
    for (const Gap& g : request.gaps) gaps.push_back({g.start, g.end});
    const int first = std::max(0, request.gaps.front().start - context);
    const int last = std::min(source->frames, request.gaps.back().end + context);
    nlohmann::json choices = nlohmann::json::array();
    for (size_t k = 0; k < out.size(); ++k) {
      GeneratedTakeRecord settings;
      settings.kind = TakeKind::Fill;
      settings.start = 0;
      settings.extra["gaps"] = gaps;
      if (!joints.empty()) settings.extra["joints"] = joints;
      if (!request.keys.empty()) settings.extra["keys"] = body["keys"];
      if (!request.path.empty()) settings.extra["path"] = body["path"];
      choices.push_back(loose_reply(ctx, std::move(out[k]),
                                    generated_info(m->record, take_id, settings, o.seed + k),
                                    t.name + "-fill", first, last - first));
    }
    send_json(res, {{"choices", choices}, {"gaps", gaps}, {"shown", {first, last}}});
  });
}

}  // namespace choreo::studio
