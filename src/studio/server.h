// `choreo studio`: an HTTP server over a Workspace that serves the built front-end (web/dist)
// and the JSON API under /api/ (see docs/studio.md for every route).
//
//   auto ws = choreo::Workspace::open("choreo-workspace");
//   choreo::StudioServer server(*ws, {});            // 127.0.0.1:8765, no token
//   int port = server.bind();                        // throws choreo::Error when taken
//   server.listen();                                 // blocks until stop() from another thread
//
// Safety: loopback by default; any other host needs the access token on every /api/ request
// (`Authorization: Bearer T` or `?token=T`); uploads are capped; errors are JSON with a status.
#pragma once

#include <cstddef>
#include <memory>
#include <string>

#include "studio/workspace.h"

namespace choreo {

struct StudioOptions {
  std::string host = "127.0.0.1";
  int port = 8765;                              // 0: any free port (bind() returns it)
  std::string token;                            // "" = none; required off loopback
  std::string web_dist;                         // "" = default_web_dist()
  size_t max_upload_bytes = size_t(256) << 20;  // 256 MiB
  bool log_requests = false;
};

// 127.0.0.0/8, ::1 and "localhost".
bool is_loopback_host(const std::string& host);
// True when no token is expected, or the Authorization header is "Bearer <token>", or the
// query's token parameter equals it (compared in constant time).
bool request_authorized(const std::string& expected_token, const std::string& authorization,
                        const std::string& query_token);
// 32 hex characters from std::random_device.
std::string random_token();
// $CHOREO_WEB_DIST when set, else the web/dist folder of the source tree this was built from.
std::string default_web_dist();

class StudioServer {
 public:
  // Throws choreo::Error (BadArgument) for a non-loopback host without a token.
  StudioServer(Workspace& workspace, StudioOptions options);
  ~StudioServer();
  StudioServer(const StudioServer&) = delete;
  StudioServer& operator=(const StudioServer&) = delete;

  int bind();               // the bound port; throws choreo::Error (Io) when the address is taken
  void listen();            // serves until stop()
  void stop();              // safe from any thread; also stops background jobs
  std::string url() const;  // http://host:port/ (with ?token= when one is required)
  bool serving_front_end() const;  // web/dist/index.html exists

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace choreo
