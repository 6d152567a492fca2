// The studio load generator: client threads, the request mix, latency statistics, and the
// small HTTP helpers the load test and choreo-studio-load use to set a studio up.
#include "load_client.h"

#include <algorithm>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <thread>

#include "studio/http.h"

namespace choreo::load {

namespace {

using Clock = std::chrono::steady_clock;

constexpr size_t kKeptErrors = 5;        // error messages kept per kind
constexpr size_t kErrorBodyChars = 300;  // of each error reply's body

// Timeouts on every request, and TCP_NODELAY as browsers set it: without it each request's
// body waits for the ACK of its headers (Nagle + delayed ACK, ~40 ms on loopback).
void set_timeouts(httplib::Client& cli, double timeout_s) {
  cli.set_tcp_nodelay(true);
  const auto sec = time_t(timeout_s);
  const auto usec = time_t((timeout_s - double(sec)) * 1e6);
  cli.set_connection_timeout(sec, usec);
  cli.set_read_timeout(sec, usec);
  cli.set_write_timeout(sec, usec);
}

Reply to_reply(const httplib::Result& res) {
  Reply r;
  if (res) {
    r.status = res->status;
    r.body = res->body;
  } else {
    r.body = httplib::to_string(res.error());
  }
  return r;
}

// One rotation of the mix with the kinds interleaved (v g v g i k rather than v v g g i k), so
// that a short run still sees every kind early.
std::vector<RequestKind> rotation(const LoadOptions& o) {
  int left[kRequestKinds] = {std::max(0, o.vary_weight), std::max(0, o.generate_weight),
                             std::max(0, o.import_weight), std::max(0, o.keep_weight)};
  std::vector<RequestKind> out;
  for (bool any = true; any;) {
    any = false;
    for (int k = 0; k < kRequestKinds; ++k)
      if (left[k] > 0) {
        out.push_back(RequestKind(k));
        --left[k];
        any = true;
      }
  }
  return out;
}

struct Sample {
  double sent_s;  // since the start of the run
  double ms;      // latency
};

struct ClientResult {
  std::vector<Sample> latency[kRequestKinds];
  KindReport kinds[kRequestKinds];
};

// Shared by run_load() and its client threads; the threads own a reference, so one that
// outlives run_load() (a hung request) still writes into live memory.
struct Shared {
  LoadOptions options;
  Clock::time_point start, deadline;
  std::mutex mutex;
  std::condition_variable finished_cv;
  int finished = 0;
  Clock::time_point last_reply;
  std::vector<ClientResult> results;
};

void run_client(std::shared_ptr<Shared> shared, int index) {
  const LoadOptions& o = shared->options;  // never written after the threads start
  httplib::Client cli(o.host, o.port);
  cli.set_keep_alive(true);
  set_timeouts(cli, o.request_timeout_s);
  const std::vector<RequestKind> mix = rotation(o);
  std::string last_vid;  // this client's latest variation, for "keep"
  const std::string import_path = "/api/import?name=" + o.import_name;
  for (size_t n = 0; Clock::now() < shared->deadline; ++n) {
    RequestKind kind = mix[(n + size_t(index)) % mix.size()];
    if (kind == RequestKind::Keep && last_vid.empty())
      kind = o.vary_weight > 0 ? RequestKind::Vary : RequestKind::Generate;
    const uint64_t seed = uint64_t(index) * 1000003u + n;
    std::string path;
    nlohmann::json body;
    int expected = 201;
    switch (kind) {
      case RequestKind::Vary:
        path = "/api/vary";
        body = {{"model_id", o.vae_model_id}, {"take_id", o.vary_take_id}, {"sigma", o.vary_sigma},
                {"count", o.vary_count},      {"start", (n * 37) % 1000},  {"seed", seed}};
        expected = 200;
        break;
      case RequestKind::Generate:
        path = "/api/generate";
        body = {{"model_id", o.rnn_model_id},
                {"frames", o.generate_frames},
                {"temperature", 1.0},
                {"seed", seed}};
        if (o.vary_take_id) {
          body["take_id"] = o.vary_take_id;
          body["seed_frames"] = 20;
        }
        break;
      case RequestKind::Import:
        path = import_path;
        break;
      case RequestKind::Keep:
        path = "/api/vary/keep";
        body = {{"vid", last_vid}};
        last_vid.clear();  // keep each variation once
        break;
    }
    const auto t0 = Clock::now();
    httplib::Result res = kind == RequestKind::Import
                              ? cli.Post(path.c_str(), o.import_bytes, "application/octet-stream")
                              : cli.Post(path.c_str(), body.dump(), "application/json");
    const auto t1 = Clock::now();
    const double ms = std::chrono::duration<double, std::milli>(t1 - t0).count();
    const bool ok = res && res->status == expected;
    if (ok && kind == RequestKind::Vary) {
      const auto reply = nlohmann::json::parse(res->body, nullptr, /*allow_exceptions=*/false);
      if (reply.is_object() && reply.contains("variations") && !reply["variations"].empty())
        last_vid = reply["variations"][0].value("vid", "");
    }
    std::lock_guard<std::mutex> lock(shared->mutex);
    shared->last_reply = std::max(shared->last_reply, t1);
    ClientResult& r = shared->results[size_t(index)];
    KindReport& k = r.kinds[int(kind)];
    ++k.count;
    r.latency[int(kind)].push_back({std::chrono::duration<double>(t0 - shared->start).count(), ms});
    if (!ok) {
      ++k.errors;
      if (k.first_errors.size() < kKeptErrors) {
        const std::string what =
            res ? std::to_string(res->status) + ": " + res->body.substr(0, kErrorBodyChars)
                : "no reply (" + httplib::to_string(res.error()) + ")";
        k.first_errors.push_back("POST " + path + " -> " + what);
      }
    }
  }
  std::lock_guard<std::mutex> lock(shared->mutex);
  ++shared->finished;
  shared->finished_cv.notify_all();
}

double percentile(const std::vector<double>& sorted, double q) {
  if (sorted.empty()) return 0.0;
  const size_t i = std::min(sorted.size() - 1, size_t(q * double(sorted.size() - 1) + 0.5));
  return sorted[i];
}

}  // namespace

const char* to_string(RequestKind kind) {
  switch (kind) {
    case RequestKind::Vary:
      return "vary";
    case RequestKind::Generate:
      return "generate";
    case RequestKind::Import:
      return "import";
    case RequestKind::Keep:
      return "keep";
  }
  return "?";
}

int64_t LoadReport::requests() const {
  int64_t n = 0;
  for (const auto& k : kinds) n += k.count;
  return n;
}

int64_t LoadReport::errors() const {
  int64_t n = 0;
  for (const auto& k : kinds) n += k.errors;
  return n;
}

std::vector<std::string> LoadReport::error_messages() const {
  std::vector<std::string> out;
  for (const auto& k : kinds) out.insert(out.end(), k.first_errors.begin(), k.first_errors.end());
  return out;
}

LoadReport run_load(const LoadOptions& options) {
  if (options.clients < 1) throw std::invalid_argument("load: clients must be at least 1");
  if (options.port <= 0) throw std::invalid_argument("load: no port");
  const std::vector<RequestKind> mix = rotation(options);
  if (mix.empty()) throw std::invalid_argument("load: every request weight is 0");
  for (RequestKind k : mix) {
    if ((k == RequestKind::Vary || k == RequestKind::Keep) &&
        (!options.vae_model_id || !options.vary_take_id))
      throw std::invalid_argument("load: vary/keep requests need vae_model_id and vary_take_id");
    if (k == RequestKind::Generate && !options.rnn_model_id)
      throw std::invalid_argument("load: generate requests need rnn_model_id");
    if (k == RequestKind::Import && options.import_bytes.empty())
      throw std::invalid_argument("load: import requests need import_bytes");
  }

  auto shared = std::make_shared<Shared>();
  shared->options = options;
  shared->results.resize(size_t(options.clients));
  const auto start = Clock::now();
  shared->start = start;
  shared->last_reply = start;
  shared->deadline = start + std::chrono::duration_cast<Clock::duration>(
                                 std::chrono::duration<double>(options.seconds));
  for (int i = 0; i < options.clients; ++i) std::thread(run_client, shared, i).detach();

  // A client still inside a request at the deadline gets that request's timeout and a little
  // more; after that it counts as hung (a deadlock on the server) and is left behind.
  const auto give_up =
      shared->deadline + std::chrono::duration_cast<Clock::duration>(
                             std::chrono::duration<double>(options.request_timeout_s + 5.0));
  std::unique_lock<std::mutex> lock(shared->mutex);
  shared->finished_cv.wait_until(lock, give_up,
                                 [&] { return shared->finished == options.clients; });

  LoadReport report;
  report.clients = options.clients;
  report.clients_finished = shared->finished;
  report.seconds = std::chrono::duration<double>(shared->last_reply - start).count();
  for (int k = 0; k < kRequestKinds; ++k) {
    std::vector<double> all, first, last;
    KindReport& out = report.kinds[k];
    for (const ClientResult& r : shared->results) {
      const KindReport& c = r.kinds[k];
      out.count += c.count;
      out.errors += c.errors;
      for (const auto& e : c.first_errors)
        if (out.first_errors.size() < kKeptErrors) out.first_errors.push_back(e);
      for (const Sample& x : r.latency[k]) {
        all.push_back(x.ms);
        if (x.sent_s < 0.2 * options.seconds) first.push_back(x.ms);
        if (x.sent_s >= 0.8 * options.seconds) last.push_back(x.ms);
      }
    }
    for (auto* v : {&all, &first, &last}) std::sort(v->begin(), v->end());
    out.first_p50_ms = percentile(first, 0.50);
    out.last_p50_ms = percentile(last, 0.50);
    out.p50_ms = percentile(all, 0.50);
    out.p95_ms = percentile(all, 0.95);
    out.max_ms = all.empty() ? 0.0 : all.back();
  }
  return report;
}

std::string format_report(const LoadReport& r) {
  std::string out;
  char line[256];
  std::snprintf(line, sizeof line, "%-10s %8s %7s %8s %8s %8s %16s %8s\n", "request", "count",
                "errors", "p50 ms", "p95 ms", "max ms", "p50 first/last", "req/s");
  out += line;
  for (int k = 0; k < kRequestKinds; ++k) {
    const KindReport& x = r.kinds[k];
    if (!x.count) continue;
    char split[40];
    std::snprintf(split, sizeof split, "%.1f / %.1f", x.first_p50_ms, x.last_p50_ms);
    std::snprintf(line, sizeof line, "%-10s %8lld %7lld %8.1f %8.1f %8.1f %16s %8.2f\n",
                  to_string(RequestKind(k)), (long long)x.count, (long long)x.errors, x.p50_ms,
                  x.p95_ms, x.max_ms, split, r.seconds > 0 ? x.count / r.seconds : 0.0);
    out += line;
  }
  std::snprintf(line, sizeof line, "%-10s %8lld %7lld %43s %8.2f\n", "all", (long long)r.requests(),
                (long long)r.errors(), "", r.requests_per_second());
  out += line;
  std::snprintf(line, sizeof line, "%d of %d clients finished; %.1f s of requests\n",
                r.clients_finished, r.clients, r.seconds);
  out += line;
  for (const auto& e : r.error_messages()) out += "  error: " + e + "\n";
  return out;
}

// --- helpers -------------------------------------------------------------------------------

nlohmann::json Reply::json() const {
  auto j = nlohmann::json::parse(body, nullptr, /*allow_exceptions=*/false);
  return j.is_discarded() ? nlohmann::json() : j;
}

Reply http_get(const std::string& host, int port, const std::string& path, double timeout_s) {
  httplib::Client cli(host, port);
  set_timeouts(cli, timeout_s);
  return to_reply(cli.Get(path.c_str()));
}

Reply http_post(const std::string& host, int port, const std::string& path, const std::string& body,
                const std::string& content_type, double timeout_s) {
  httplib::Client cli(host, port);
  set_timeouts(cli, timeout_s);
  return to_reply(cli.Post(path.c_str(), body, content_type.c_str()));
}

Reply http_post_json(const std::string& host, int port, const std::string& path,
                     const nlohmann::json& body, double timeout_s) {
  return http_post(host, port, path, body.dump(), "application/json", timeout_s);
}

nlohmann::json wait_for_job(const std::string& host, int port, int64_t id, double timeout_s) {
  const auto deadline = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(timeout_s));
  while (Clock::now() < deadline) {
    const nlohmann::json jobs = http_get(host, port, "/api/jobs").json();
    if (jobs.is_object() && jobs["jobs"].is_array())
      for (const auto& j : jobs["jobs"])
        if (j.value("id", int64_t(0)) == id && j.value("status", "") != "running") return j;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
  }
  return nullptr;
}

JobProgress read_job_progress(const std::string& host, int port, int64_t id, double timeout_s) {
  httplib::Client cli(host, port);
  set_timeouts(cli, timeout_s);
  std::string stream;
  // The server first sends everything reported so far, then one event per report (or a
  // keep-alive comment each second). The client hands the body over in 4 KiB pieces, so a piece
  // that happens to end with a blank line says nothing about where the backlog ends: listen for
  // a moment past the first byte and keep the last complete event.
  constexpr auto kListen = std::chrono::milliseconds(300);
  Clock::time_point first{};
  cli.Get(("/api/jobs/" + std::to_string(id) + "/events").c_str(), [&](const char* data, size_t n) {
    if (stream.empty()) first = Clock::now();
    stream.append(data, n);
    const bool at_event_end =
        stream.size() >= 2 && stream.compare(stream.size() - 2, 2, "\n\n") == 0;
    return !(at_event_end && Clock::now() - first >= kListen) &&
           stream.find("event: end\n") == std::string::npos;
  });
  JobProgress p;
  nlohmann::json progress;
  // Complete events only ("event: KIND\ndata: JSON\n\n"); a torn last one is ignored.
  for (size_t pos = 0; (pos = stream.find("event: ", pos)) != std::string::npos;) {
    const size_t nl = stream.find('\n', pos);
    const size_t data = stream.find("data: ", pos);
    const size_t stop = data == std::string::npos ? data : stream.find("\n\n", data);
    if (nl == std::string::npos || stop == std::string::npos) break;
    const std::string kind = stream.substr(pos + 7, nl - pos - 7);
    const auto j = nlohmann::json::parse(stream.substr(data + 6, stop - data - 6), nullptr, false);
    if (kind == "progress" && j.is_object()) progress = j;
    if (kind == "end") {
      p.done = true;
      if (j.is_object() && j.contains("progress") && j["progress"].is_object() &&
          j["progress"].contains("step"))
        progress = j["progress"];
    }
    pos = stop;
  }
  if (progress.is_object() && progress.contains("step")) {
    p.step = progress.value("step", int64_t(-1));
    p.total_steps = progress.value("total_steps", int64_t(0));
  }
  return p;
}

long rss_kib_of(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("VmRSS:", 0) == 0) return std::atol(line.c_str() + 6);
  return 0;
}

nlohmann::json tiny_seq_vae_request(int64_t take, int steps, const std::string& name) {
  nlohmann::json r = {{"take_ids", {take}},
                      {"family", "seq-vae"},
                      {"preset", "quick"},
                      {"settings",
                       {{"steps", steps},
                        {"seq-len", 16},
                        {"layers", 1},
                        {"hidden", 16},
                        {"dense", 16},
                        {"latent", 8},
                        {"batch", 8},
                        {"stride", 32},
                        {"checkpoint-every", std::max(1, steps / 2)}}}};
  if (!name.empty()) r["name"] = name;
  return r;
}

nlohmann::json tiny_rnn_request(int64_t take, int steps, int checkpoint_every,
                                const std::string& name) {
  nlohmann::json r = {{"take_ids", {take}},
                      {"family", "rnn"},
                      {"preset", "quick"},
                      {"settings",
                       {{"steps", steps},
                        {"lookback", 4},
                        {"layers", 1},
                        {"hidden", 16},
                        {"batch", 8},
                        {"checkpoint-every", checkpoint_every}}}};
  if (!name.empty()) r["name"] = name;
  return r;
}

}  // namespace choreo::load
