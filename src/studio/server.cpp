// The studio's HTTP server: routing, access control, error replies and the static front-end.
// The routes themselves live in api_takes.cpp (data), api_train.cpp, api_generate.cpp and
// api_latent.cpp (the ML layer) and api_pieces.cpp (the timeline).
#include "studio/server.h"

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <random>

#include "motion/error.h"
#include "studio/api.h"
#include "studio/http.h"

namespace choreo {
namespace fs = std::filesystem;

namespace {

// Shown at / when the front-end has not been built yet.
const char* kSetupPage = R"html(<!doctype html>
<html><head><meta charset="utf-8"><title>choreo studio</title></head>
<body style="font-family: sans-serif; max-width: 40em; margin: 4em auto">
<h1>choreo studio</h1>
<p>The server is running, but the browser app has not been built.</p>
<p>Run the setup command (<code>scripts/setup.sh</code>), or build the front-end alone with
<code>npm ci --prefix web &amp;&amp; npm run build --prefix web</code>, then reload this page.</p>
<p>The JSON API is available under <code>/api/</code> (see docs/studio.md).</p>
</body></html>
)html";

int status_for(const Error& e) {
  switch (e.kind()) {
    case ErrorKind::BadInput:
      return 400;
    case ErrorKind::BadArgument:
      return 400;
    case ErrorKind::Unsupported:
      return 415;
    case ErrorKind::Io:
      return 500;
  }
  return 500;
}

}  // namespace

bool is_loopback_host(const std::string& host) {
  if (host == "localhost" || host == "::1" || host == "[::1]") return true;
  if (host.rfind("127.", 0) != 0) return false;
  int dots = 0;
  for (char c : host) {
    if (c == '.')
      ++dots;
    else if (c < '0' || c > '9')
      return false;
  }
  return dots == 3;
}

bool request_authorized(const std::string& expected_token, const std::string& authorization,
                        const std::string& query_token) {
  if (expected_token.empty()) return true;
  auto same = [&](const std::string& given) {
    if (given.size() != expected_token.size()) return false;
    unsigned char diff = 0;
    for (size_t i = 0; i < given.size(); ++i) diff |= given[i] ^ expected_token[i];
    return diff == 0;
  };
  const std::string bearer = "Bearer ";
  if (authorization.rfind(bearer, 0) == 0 && same(authorization.substr(bearer.size()))) return true;
  return !query_token.empty() && same(query_token);
}

std::string random_token() {
  std::random_device rd;
  std::string out;
  const char* hex = "0123456789abcdef";
  for (int i = 0; i < 16; ++i) {
    const unsigned v = rd() & 0xff;
    out += hex[v >> 4];
    out += hex[v & 15];
  }
  return out;
}

std::string default_web_dist() {
  if (const char* env = std::getenv("CHOREO_WEB_DIST"); env && *env) return env;
#ifdef CHOREO_WEB_DIST
  return CHOREO_WEB_DIST;
#else
  return "web/dist";
#endif
}

namespace studio {

void send_json(httplib::Response& res, const nlohmann::json& body, int status) {
  res.status = status;
  // JSON is UTF-8; naming it also keeps cpp-httplib 0.11 from compressing the reply (it
  // compares the type as a whole string), should a request reach here with Accept-Encoding.
  res.set_content(body.dump(), "application/json; charset=utf-8");
}

void send_error(httplib::Response& res, int status, const std::string& message) {
  send_json(res, {{"error", message}, {"status", status}}, status);
}

}  // namespace studio

struct StudioServer::Impl {
  Workspace& workspace;
  StudioOptions options;
  httplib::Server http;
  studio::Context ctx;
  int port = 0;
  bool front_end = false;

  Impl(Workspace& ws, StudioOptions o) : workspace(ws), options(std::move(o)) {}
};

StudioServer::StudioServer(Workspace& workspace, StudioOptions options)
    : impl_(std::make_unique<Impl>(workspace, std::move(options))) {
  Impl& s = *impl_;
  if (!is_loopback_host(s.options.host) && s.options.token.empty())
    throw_bad_argument("host " + s.options.host +
                       " is not loopback: an access token is required (the CLI makes one)");
  if (s.options.web_dist.empty()) s.options.web_dist = default_web_dist();
  s.ctx.workspace = &workspace;
  s.ctx.max_upload_bytes = s.options.max_upload_bytes;
  s.ctx.ml = studio::make_ml_state();
  s.ctx.live = studio::make_live_state();

  httplib::Server& http = s.http;
  http.set_payload_max_length(s.options.max_upload_bytes);
  http.set_read_timeout(60);
  http.set_write_timeout(60);
  // cpp-httplib writes a reply's headers and body separately: with Nagle on, the body waits for
  // the client's delayed ACK, ~40 ms added to every API reply (measured by choreo-studio-load).
  http.set_tcp_nodelay(true);

  const std::string token = s.options.token;
  http.set_pre_routing_handler([token](const httplib::Request& req, httplib::Response& res) {
    // No compressed replies: cpp-httplib 0.11 compresses text and JSON with Brotli at its
    // slowest quality whenever the browser offers "br", 2 s for the page's script on each load
    // (measured on a 2-core machine) and 160 ms for a variation's reply, for a studio that
    // runs on loopback or a LAN. httplib decides from the request's Accept-Encoding after this
    // handler and offers no switch, so the header is dropped here (the Request is the server's
    // own mutable object, handed to handlers as const).
    const_cast<httplib::Request&>(req).headers.erase("Accept-Encoding");
    if (req.path.rfind("/api/", 0) != 0) return httplib::Server::HandlerResponse::Unhandled;
    const std::string query = req.has_param("token") ? req.get_param_value("token") : "";
    if (request_authorized(token, req.get_header_value("Authorization"), query))
      return httplib::Server::HandlerResponse::Unhandled;
    studio::send_error(res, 401,
                       "access token required: send 'Authorization: Bearer TOKEN' or ?token=TOKEN "
                       "(printed by `choreo studio` at start)");
    return httplib::Server::HandlerResponse::Handled;
  });

  http.set_exception_handler(
      [](const httplib::Request& req, httplib::Response& res, std::exception_ptr ep) {
        try {
          std::rethrow_exception(ep);
        } catch (const studio::ApiError& e) {
          studio::send_error(res, e.status, e.what());
        } catch (const Error& e) {
          studio::send_error(res, status_for(e), e.what());
        } catch (const nlohmann::json::exception& e) {
          studio::send_error(res, 400, req.path + ": bad JSON value: " + e.what());
        } catch (const std::exception& e) {
          studio::send_error(res, 500, std::string("internal error: ") + e.what());
        } catch (...) {
          studio::send_error(res, 500, "internal error");
        }
      });

  // Errors that never reached a handler (404 routes, 413 payload too large, 400 bad requests):
  // give them a JSON body too, unless a handler already wrote one.
  const size_t limit = s.options.max_upload_bytes;
  http.set_error_handler([limit](const httplib::Request& req, httplib::Response& res) {
    if (!res.body.empty()) return;
    std::string message;
    switch (res.status) {
      case 404:
        message = "no such route: " + req.method + " " + req.path;
        break;
      case 413:
        // curl's --data-binary sends a form content type unless told otherwise, and the HTTP
        // library reads a form body only up to a few KiB: say how to send a file instead.
        if (req.get_header_value("Content-Type").rfind("application/x-www-form-urlencoded", 0) == 0)
          message = "a form-encoded body (curl's default for --data-binary) is read only up to "
                    "a few KiB: send the file as the raw body with its own content type, e.g. "
                    "curl --data-binary @take.bvh -H 'Content-Type: application/octet-stream' "
                    "'http://HOST:PORT" + req.path + "?name=take.bvh'";
        else
          message = "upload larger than the limit of " + std::to_string(limit >> 20) + " MiB";
        break;
      default:
        message = "request failed with HTTP status " + std::to_string(res.status);
    }
    studio::send_error(res, res.status, message);
  });

  if (s.options.log_requests)
    http.set_logger([](const httplib::Request& req, const httplib::Response& res) {
      std::fprintf(stderr, "%s %s -> %d\n", req.method.c_str(), req.path.c_str(), res.status);
    });

  http.Get("/health", [&workspace](const httplib::Request&, httplib::Response& res) {
    studio::send_json(res, {{"status", "ok"}, {"workspace", workspace.root()}});
  });

  studio::add_take_routes(http, s.ctx);
  studio::add_train_routes(http, s.ctx);
  studio::add_generate_routes(http, s.ctx);
  studio::add_fill_routes(http, s.ctx);
  studio::add_latent_routes(http, s.ctx);
  studio::add_piece_routes(http, s.ctx);
  studio::add_recording_routes(http, s.ctx);
  studio::add_live_routes(http, s.ctx);

  std::error_code ec;
  s.front_end = fs::is_regular_file(fs::path(s.options.web_dist) / "index.html", ec);
  if (s.front_end) {
    http.set_mount_point("/", s.options.web_dist);
    http.set_file_extension_and_mimetype_mapping("mjs", "text/javascript");
  } else {
    http.Get("/", [](const httplib::Request&, httplib::Response& res) {
      res.set_content(kSetupPage, "text/html; charset=utf-8");
    });
  }
}

StudioServer::~StudioServer() { stop(); }

int StudioServer::bind() {
  Impl& s = *impl_;
  if (s.options.port == 0) {
    s.port = s.http.bind_to_any_port(s.options.host);
    if (s.port < 0) throw_io(s.options.host, "cannot bind any port");
  } else {
    if (!s.http.bind_to_port(s.options.host, s.options.port))
      throw_io(s.options.host + ":" + std::to_string(s.options.port),
               "cannot listen (is another studio running there? try --port)");
    s.port = s.options.port;
  }
  return s.port;
}

void StudioServer::listen() { impl_->http.listen_after_bind(); }

void StudioServer::stop() {
  if (!impl_) return;
  if (impl_->ctx.ml) studio::stop_ml_jobs(*impl_->ctx.ml);
  if (impl_->ctx.live) studio::stop_live(*impl_->ctx.live);
  impl_->http.stop();
}

std::string StudioServer::url() const {
  const std::string& host = impl_->options.host;
  const bool v6 = host.find(':') != std::string::npos && host.front() != '[';
  std::string shown = host == "0.0.0.0" ? "127.0.0.1" : host;
  if (v6) shown = "[" + host + "]";
  std::string out = "http://" + shown + ":" + std::to_string(impl_->port) + "/";
  if (!impl_->options.token.empty()) out += "?token=" + impl_->options.token;
  return out;
}

bool StudioServer::serving_front_end() const { return impl_->front_end; }

}  // namespace choreo
