// What the API handler files share: the server's state, the error type handlers throw, and
// small request/response helpers. Handlers stay thin: parse the request, call the library,
// send JSON (always built with nlohmann::json) or binary frames.
#pragma once

#include <cstdint>
#include <memory>
#include <nlohmann/json.hpp>
#include <stdexcept>
#include <string>

#include "studio/http.h"
#include "studio/workspace.h"

namespace choreo::studio {

// Thrown by handlers for a reply other than 400/500: 404 unknown id, 409 name clash, 413, 501.
struct ApiError : std::runtime_error {
  ApiError(int status, const std::string& message) : std::runtime_error(message), status(status) {}
  int status;
};

struct MlState;  // models cache and jobs (ml_state.h)
struct LiveState;  // the Live panel's stream (api_live.cpp)

struct Context {
  Workspace* workspace = nullptr;
  size_t max_upload_bytes = 0;
  std::shared_ptr<MlState> ml;
  std::shared_ptr<LiveState> live;
};

void send_json(httplib::Response& res, const nlohmann::json& body, int status = 200);
void send_error(httplib::Response& res, int status, const std::string& message);

// The request body as a JSON object; throws ApiError(400) naming what was wrong.
nlohmann::json parse_json_body(const httplib::Request& req);
// The numeric id in req.matches[index]; throws ApiError(400) when it does not parse.
int64_t path_id(const httplib::Request& req, int index = 1);
// The id in the query parameter `key` (?take_id=3); throws ApiError(400) when it is not one.
int64_t query_id(const httplib::Request& req, const char* key);
// A field of a JSON object with its type checked; `fallback` when absent.
double json_number(const nlohmann::json& body, const char* key, double fallback);
int64_t json_integer(const nlohmann::json& body, const char* key, int64_t fallback);
std::string json_string(const nlohmann::json& body, const char* key, const std::string& fallback);

TakeRecord require_take(Context& ctx, int64_t id);  // ApiError(404) when unknown

// Route registration, one call per handler file.
void add_take_routes(httplib::Server& server, Context& ctx);
void add_train_routes(httplib::Server& server, Context& ctx);     // api_train.cpp
void add_generate_routes(httplib::Server& server, Context& ctx);  // api_generate.cpp
void add_fill_routes(httplib::Server& server, Context& ctx);      // api_fill.cpp
void add_latent_routes(httplib::Server& server, Context& ctx);    // api_latent.cpp
void add_piece_routes(httplib::Server& server, Context& ctx);     // api_pieces.cpp
void add_recording_routes(httplib::Server& server, Context& ctx); // api_recordings.cpp
void add_live_routes(httplib::Server& server, Context& ctx);     // api_live.cpp
std::shared_ptr<MlState> make_ml_state();
std::shared_ptr<LiveState> make_live_state();
void stop_live(LiveState& live);  // stops the stream, if one runs
void stop_ml_jobs(MlState& ml);  // asks running jobs to stop and waits for them

}  // namespace choreo::studio
