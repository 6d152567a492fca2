// A small load generator for the studio's HTTP API, shared by tests/studio/load_test.cpp and
// bench/studio/studio_load_bench.cpp (choreo-studio-load). No gtest here: the bench links it too.
//
//   choreo::load::LoadOptions o;
//   o.port = port;  o.clients = 4;  o.seconds = 10;
//   o.vae_model_id = vae;  o.vary_take_id = take;  o.rnn_model_id = rnn;
//   o.import_bytes = small_file;  o.import_name = "walk.bvh";
//   choreo::load::LoadReport r = choreo::load::run_load(o);
//   std::printf("%s", choreo::load::format_report(r).c_str());
//
// Each client is one thread with its own connection; it walks the request mix (a weighted
// rotation, every client starting at a different place) until the deadline. Every request has a
// connect/read/write timeout and run_load() returns by seconds + request_timeout_s + 5 even if a
// client hangs, so a deadlocked server shows as clients_finished < clients, never as a hung run.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace choreo::load {

enum class RequestKind { Vary, Generate, Import, Keep };
constexpr int kRequestKinds = 4;
const char* to_string(RequestKind kind);  // "vary", "generate", "import", "keep"

struct LoadOptions {
  std::string host = "127.0.0.1";
  int port = 0;
  int clients = 4;
  double seconds = 10.0;            // how long the clients keep issuing requests
  double request_timeout_s = 60.0;  // connect, read and write timeout of every request

  int64_t vae_model_id = 0;  // a seq-vae model, for POST /api/vary
  int64_t vary_take_id = 0;  // the take whose phrases are varied (and the rnn's prompt)
  int64_t rnn_model_id = 0;  // an rnn model, for POST /api/generate
  std::string import_bytes;  // a small motion file for POST /api/import (raw body)
  std::string import_name = "load.json";  // ?name=: its extension picks the reader

  // The request mix: how many of each kind in one rotation (0 leaves a kind out). "keep" saves
  // the client's last variation as a take (POST /api/vary/keep).
  int vary_weight = 2;
  int generate_weight = 2;
  int import_weight = 1;
  int keep_weight = 1;

  int vary_count = 1;  // variations per /api/vary request
  double vary_sigma = 1.0;
  int generate_frames = 30;  // frames per /api/generate request
};

struct KindReport {
  int64_t count = 0;                      // requests sent (answered or not)
  int64_t errors = 0;                     // no reply, or a status other than the expected 200/201
  std::vector<std::string> first_errors;  // "POST /api/vary -> 500: {...}", the first few
  double p50_ms = 0, p95_ms = 0, max_ms = 0;  // latency of every request of this kind
  // p50 of the requests sent in the first and in the last fifth of the run: a server that slows
  // down as its workspace grows shows as last > first.
  double first_p50_ms = 0, last_p50_ms = 0;
};

struct LoadReport {
  KindReport kinds[kRequestKinds];  // indexed by RequestKind
  double seconds = 0;               // wall time from the first request to the last reply
  int clients = 0;
  int clients_finished = 0;  // threads that returned before run_load() gave up on them

  const KindReport& of(RequestKind k) const { return kinds[int(k)]; }
  bool all_finished() const { return clients_finished == clients; }
  int64_t requests() const;
  int64_t errors() const;
  double requests_per_second() const { return seconds > 0 ? requests() / seconds : 0.0; }
  std::vector<std::string> error_messages() const;  // every kind's first_errors, labelled
};

// Runs the clients until the deadline and reports. Throws std::invalid_argument when a kind in
// the mix lacks what it needs (no model id, no import bytes) or the mix is empty.
LoadReport run_load(const LoadOptions& options);

// A fixed-width table: kind, requests, errors, p50 / p95 / max ms, p50 in the first and last
// fifth, req/s; then totals.
std::string format_report(const LoadReport& report);

// --- small synchronous helpers for setting a studio up (used by the test and the bench) -----

struct Reply {
  int status = 0;               // 0: no reply (connection refused, timeout)
  std::string body;             // or the transport error's name when status is 0
  nlohmann::json json() const;  // body parsed; null when it is not JSON
};

Reply http_get(const std::string& host, int port, const std::string& path, double timeout_s = 30);
Reply http_post(const std::string& host, int port, const std::string& path, const std::string& body,
                const std::string& content_type, double timeout_s = 30);
Reply http_post_json(const std::string& host, int port, const std::string& path,
                     const nlohmann::json& body, double timeout_s = 30);

// POST /api/train bodies for models that train in seconds on one take: the studio tests and the
// bench are about the server, not the models. `name` "" lets the studio name the model.
nlohmann::json tiny_seq_vae_request(int64_t take, int steps, const std::string& name = "");
nlohmann::json tiny_rnn_request(int64_t take, int steps, int checkpoint_every,
                                const std::string& name = "");

// Polls GET /api/jobs until job `id` is no longer "running"; returns its row, or null on
// timeout.
nlohmann::json wait_for_job(const std::string& host, int port, int64_t id, double timeout_s);

// What a training job has reported so far on its event stream (GET /api/jobs/:id/events; the
// catalogue row behind GET /api/jobs only gets its progress when the job ends). step is -1 when
// the stream could not be read or held no progress yet. Takes about 0.3 s (see the .cpp).
struct JobProgress {
  int64_t step = -1;
  int64_t total_steps = 0;
  bool done = false;  // the stream ended with its "end" event
};
JobProgress read_job_progress(const std::string& host, int port, int64_t id, double timeout_s = 10);

// Resident memory of a process in KiB, from /proc/PID/status; 0 when it is gone.
long rss_kib_of(int pid);

}  // namespace choreo::load
