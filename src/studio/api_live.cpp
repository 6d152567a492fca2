// /api/live: the studio's Live panel drives one `choreo live` stream (src/live/live_stream.h)
// from the server: start it to HOST:PORT with a layout, read its figures (frames/s, drops, the
// last OSC error), move σ and temperature while it runs, stop it. One stream per studio; a new
// start replaces the old one. The stream has its own copy of the model (its threads use it
// without the cached model's lock).
#include <fmt/format.h>

#include "generate/sampling_controls.h"
#include "live/live_stream.h"
#include "studio/ml_state.h"

namespace choreo::studio {

struct LiveState {
  std::mutex mutex;  // guards the fields below; the stream guards itself
  std::unique_ptr<LiveStream> stream;
  nlohmann::json started;  // what it was started with: model, to, layout
};

std::shared_ptr<LiveState> make_live_state() { return std::make_shared<LiveState>(); }

void stop_live(LiveState& live) {
  std::lock_guard<std::mutex> lock(live.mutex);
  live.stream.reset();
}

namespace {

nlohmann::json status_json(const LiveState& live) {
  if (!live.stream) return {{"running", false}};
  const LiveStats s = live.stream->stats();
  nlohmann::json j = live.started;
  j["running"] = true;
  j["family"] = s.model;
  j["fps"] = s.fps;
  j["stream_fps"] = s.stream_fps;
  j["frames_sent"] = s.frames_sent;
  j["dropped"] = s.dropped;
  j["starved"] = s.starved;
  j["send_errors"] = s.send_errors;
  j["last_error"] = s.last_error;
  j["control_latency_ms"] = s.control_shown_ms;
  j["sigma"] = s.controls.sigma ? nlohmann::json(*s.controls.sigma) : nlohmann::json(nullptr);
  j["temperature"] =
      s.controls.temperature ? nlohmann::json(*s.controls.temperature) : nlohmann::json(nullptr);
  return j;
}

// σ and temperature as the stream takes them, refused as OSC and the CLI refuse them.
std::optional<float> control_of(const nlohmann::json& body, const SamplingControl& control) {
  const std::string key(control.name);
  if (!body.contains(key) || body[key].is_null()) return std::nullopt;
  const double v = json_number(body, key.c_str(), 0);
  check_control(control, v);
  return float(v);
}

}  // namespace

void add_live_routes(httplib::Server& http, Context& ctx) {
  http.Post("/api/live/start", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    // The address and the layout first: a typo fails before a model loads.
    const std::string to = json_string(body, "to", "");
    if (to.empty()) throw ApiError(400, "'to' is required: where to send, HOST:PORT");
    const OscEndpoint out = parse_osc_endpoint(to, "to");
    LiveStreamOptions o;
    o.layout = parse_osc_layout(json_string(body, "layout", "aitoolbox"));
    o.convention = default_convention(o.layout);
    o.fps = json_number(body, "fps", 0);
    if (!(o.fps >= 0 && o.fps <= 1000)) throw ApiError(400, "'fps' must be in [0, 1000] (0: the model's)");
    o.controls.sigma = control_of(body, kSigma);
    o.controls.temperature = control_of(body, kTemperature);
    auto m = cached_model(ctx, body);
    if (m->record.family != "rnn" && m->record.family != "seq-vae")
      throw ApiError(400, "/api/live/start needs a rnn or seq-vae model, this is a " +
                              m->record.family + " model");
    auto model = std::make_shared<const Model>(
        Model::load(ctx.workspace->resolve(m->record.file), "cpu"));
    auto stream = std::make_unique<LiveStream>(model, std::nullopt, 0, out, o);
    std::lock_guard<std::mutex> lock(ctx.live->mutex);
    ctx.live->stream.reset();  // one stream at a time: the new one replaces it
    ctx.live->stream = std::move(stream);
    ctx.live->stream->start();
    ctx.live->started = {{"model_id", m->record.id}, {"model", m->record.name}, {"to", out.text()},
                         {"layout", to_string(o.layout)}};
    send_json(res, status_json(*ctx.live), 201);
  });

  http.Get("/api/live", [&ctx](const httplib::Request&, httplib::Response& res) {
    std::lock_guard<std::mutex> lock(ctx.live->mutex);
    send_json(res, status_json(*ctx.live));
  });

  http.Post("/api/live/controls", [&ctx](const httplib::Request& req, httplib::Response& res) {
    const nlohmann::json body = parse_json_body(req);
    const std::optional<float> sigma = control_of(body, kSigma);
    const std::optional<float> temperature = control_of(body, kTemperature);
    std::lock_guard<std::mutex> lock(ctx.live->mutex);
    if (!ctx.live->stream) throw ApiError(409, "no live stream is running: start one first");
    if (sigma) ctx.live->stream->set_sigma(*sigma);
    if (temperature) ctx.live->stream->set_temperature(*temperature);
    send_json(res, status_json(*ctx.live));
  });

  http.Post("/api/live/stop", [&ctx](const httplib::Request&, httplib::Response& res) {
    std::lock_guard<std::mutex> lock(ctx.live->mutex);
    const bool was = ctx.live->stream != nullptr;
    ctx.live->stream.reset();
    ctx.live->started = nlohmann::json::object();
    send_json(res, {{"running", false}, {"stopped", was}});
  });
}

}  // namespace choreo::studio
