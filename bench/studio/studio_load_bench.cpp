// choreo-studio-load: the studio under load, for docs/reliability.md (not a test; figures vary
// with machine load, so read the ratios). It starts `choreo studio` over a scratch workspace (or
// attaches to one with --port), imports the mariel take, trains a tiny seq-vae and a tiny rnn
// through /api/train, starts a long pose-AE training job in the background, and then runs:
//   idle      no clients, --idle-seconds: the training job's steps/s on its own
//   1 client  the request mix from one client for --baseline-seconds (the throughput peer)
//   N clients the same mix from --clients clients (4) for --seconds (60)
// sampling the server's RSS every second. It prints per kind count / errors / p50 / p95 / max ms
// for both runs, the N-client : 1-client throughput ratio, RSS over the N-client run, and the
// training steps/s in each phase as a ratio of the idle rate.
//
// Usage: choreo-studio-load [--seconds 60] [--clients 4] [--baseline-seconds 15]
//          [--idle-seconds 5] [--choreo PATH] [--data DIR] [--workspace DIR]
//          [--import FILE] [--vary-count 1] [--generate-frames 30]
//          [--port P --pid PID --vae-model ID --rnn-model ID --take ID]   (attach instead)
// Exit status: 0 when every request succeeded and every client finished, 1 otherwise.
#include <fcntl.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "load_client.h"

namespace fs = std::filesystem;
using nlohmann::json;
using Clock = std::chrono::steady_clock;
using namespace choreo;

namespace {

constexpr const char* kHost = "127.0.0.1";

struct Flags {
  double seconds = 60;
  int clients = 4;
  double baseline_seconds = 15;
  double idle_seconds = 5;
  std::string choreo = CHOREO_EXE;
  std::string data = CHOREO_SHARED_DIR "/data";
  std::string workspace;  // "" = a fresh folder under the temp directory
  int port = 0;           // attach to a running studio instead of starting one
  int pid = 0;            // its process id, for RSS
  int64_t vae_model = 0, rnn_model = 0, take = 0;
  std::string import_file;  // "" = the Bandai dash_normal_001 BVH (28 KB)
  int vary_count = 1;
  int generate_frames = 30;
};

[[noreturn]] void usage(const char* why) {
  std::fprintf(stderr, "choreo-studio-load: %s\n", why);
  std::fprintf(stderr,
               "usage: choreo-studio-load [--seconds S] [--clients N] [--baseline-seconds S] "
               "[--idle-seconds S] [--choreo PATH] [--data DIR] [--workspace DIR] [--import FILE] "
               "[--vary-count N] [--generate-frames N] [--port P --pid PID --vae-model ID "
               "--rnn-model ID --take ID]\n");
  std::exit(2);
}

Flags parse_flags(int argc, char** argv) {
  Flags f;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) usage(("missing value after " + a).c_str());
    const std::string v = argv[++i];
    if (a == "--seconds")
      f.seconds = std::stod(v);
    else if (a == "--clients")
      f.clients = std::stoi(v);
    else if (a == "--baseline-seconds")
      f.baseline_seconds = std::stod(v);
    else if (a == "--idle-seconds")
      f.idle_seconds = std::stod(v);
    else if (a == "--choreo")
      f.choreo = v;
    else if (a == "--data")
      f.data = v;
    else if (a == "--workspace")
      f.workspace = v;
    else if (a == "--port")
      f.port = std::stoi(v);
    else if (a == "--pid")
      f.pid = std::stoi(v);
    else if (a == "--vae-model")
      f.vae_model = std::stoll(v);
    else if (a == "--rnn-model")
      f.rnn_model = std::stoll(v);
    else if (a == "--take")
      f.take = std::stoll(v);
    else if (a == "--import")
      f.import_file = v;
    else if (a == "--vary-count")
      f.vary_count = std::stoi(v);
    else if (a == "--generate-frames")
      f.generate_frames = std::stoi(v);
    else
      usage(("unknown flag " + a).c_str());
  }
  if (f.port && (!f.vae_model || !f.rnn_model || !f.take))
    usage("--port needs --vae-model, --rnn-model and --take");
  return f;
}

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    std::fprintf(stderr, "choreo-studio-load: cannot read %s\n", path.c_str());
    std::exit(2);
  }
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

[[noreturn]] void fail(const std::string& what) {
  std::fprintf(stderr, "choreo-studio-load: %s\n", what.c_str());
  std::exit(1);
}

// `choreo studio` in the background, its output in a log file; the port it prints.
struct Studio {
  pid_t pid = -1;
  int port = 0;
  std::string log;

  void start(const std::string& exe, const std::string& workspace) {
    log = workspace + ".log";
    pid = ::fork();
    if (pid == 0) {
      const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
      if (fd >= 0) {
        ::dup2(fd, 1);
        ::dup2(fd, 2);
        ::close(fd);
      }
      ::execl(exe.c_str(), exe.c_str(), "studio", "--workspace", workspace.c_str(), "--port", "0",
              "--open-browser", "no", static_cast<char*>(nullptr));
      ::_exit(127);
    }
    for (int i = 0; i < 600 && !port; ++i) {
      std::ifstream in(log);
      for (std::string line; std::getline(in, line);)
        if (auto at = line.find("open http://"); at != std::string::npos)
          port = std::atoi(line.c_str() + line.rfind(':') + 1);
      if (!port) std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    if (!port) fail("the studio printed no port; see " + log);
  }
  int stop() {  // SIGTERM, then the exit status
    if (pid <= 0) return 0;
    ::kill(pid, SIGTERM);
    int st = 0;
    ::waitpid(pid, &st, 0);
    pid = -1;
    return WIFEXITED(st) ? WEXITSTATUS(st) : 128 + WTERMSIG(st);
  }
};

int64_t train(int port, const json& request) {
  const load::Reply r = load::http_post_json(kHost, port, "/api/train", request);
  if (r.status != 202) fail("POST /api/train -> " + std::to_string(r.status) + ": " + r.body);
  return r.json()["job"]["id"];
}

int64_t trained_model(int port, int64_t job) {
  const json row = load::wait_for_job(kHost, port, job, 600);
  if (row.value("status", "") != "finished") fail("training job failed: " + row.dump());
  return row["model_id"];
}

// RSS every second in the background, tagged with the phase it was taken in.
struct RssSampler {
  int pid = 0;
  std::atomic<int> phase{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::vector<std::pair<int, std::pair<double, long>>> samples;  // phase, (t seconds, KiB)
  std::thread thread;
  Clock::time_point t0 = Clock::now();

  void start() {
    thread = std::thread([this] {
      while (!stop) {
        const long kib = load::rss_kib_of(pid);
        {
          std::lock_guard<std::mutex> lock(mutex);
          samples.push_back(
              {phase.load(), {std::chrono::duration<double>(Clock::now() - t0).count(), kib}});
        }
        for (int i = 0; i < 10 && !stop; ++i)
          std::this_thread::sleep_for(std::chrono::milliseconds(100));
      }
    });
  }
  void finish() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
  std::vector<std::pair<double, long>> of(int p) {
    std::lock_guard<std::mutex> lock(mutex);
    std::vector<std::pair<double, long>> out;
    for (const auto& [ph, s] : samples)
      if (ph == p) out.push_back(s);
    return out;
  }
};

// The training job's step every 2 s in the background, tagged with the phase: the slowest
// window shows a stall that an average over the phase would hide.
struct StepSampler {
  int port = 0;
  int64_t job = 0;
  std::atomic<int> phase{0};
  std::atomic<bool> stop{false};
  std::mutex mutex;
  std::vector<std::pair<int, std::pair<double, int64_t>>> samples;  // phase, (t seconds, step)
  std::thread thread;
  Clock::time_point t0 = Clock::now();

  void start() {
    thread = std::thread([this] {
      while (!stop) {
        const auto next = Clock::now() + std::chrono::seconds(2);
        const load::JobProgress p = load::read_job_progress(kHost, port, job);
        if (p.step >= 0) {
          std::lock_guard<std::mutex> lock(mutex);
          samples.push_back(
              {phase.load(), {std::chrono::duration<double>(Clock::now() - t0).count(), p.step}});
        }
        while (!stop && Clock::now() < next)
          std::this_thread::sleep_for(std::chrono::milliseconds(50));
      }
    });
  }
  void finish() {
    stop = true;
    if (thread.joinable()) thread.join();
  }
  // The lowest steps/s between consecutive samples of one phase; -1 with fewer than two.
  double slowest(int p) {
    std::lock_guard<std::mutex> lock(mutex);
    double lo = -1;
    for (size_t i = 1; i < samples.size(); ++i) {
      if (samples[i].first != p || samples[i - 1].first != p) continue;
      const double dt = samples[i].second.first - samples[i - 1].second.first;
      const double rate = double(samples[i].second.second - samples[i - 1].second.second) / dt;
      if (dt > 0 && (lo < 0 || rate < lo)) lo = rate;
    }
    return lo;
  }
};

// Least-squares slope of RSS over time, MiB per minute.
double slope_mib_per_min(const std::vector<std::pair<double, long>>& s) {
  if (s.size() < 3) return 0.0;
  double mt = 0, mr = 0;
  for (const auto& [t, r] : s) mt += t, mr += double(r);
  mt /= double(s.size());
  mr /= double(s.size());
  double num = 0, den = 0;
  for (const auto& [t, r] : s) num += (t - mt) * (double(r) - mr), den += (t - mt) * (t - mt);
  return den > 0 ? num / den * 60.0 / 1024.0 : 0.0;
}

std::string loadavg() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

struct Phase {
  const char* name;
  double seconds = 0;
  int64_t steps = 0;
  double steps_per_second() const { return seconds > 0 ? steps / seconds : 0.0; }
};

// Runs `body` while measuring how far job `job` stepped.
template <class F>
Phase measure(const char* name, int port, int64_t job, F body) {
  Phase p{name};
  const load::JobProgress a = load::read_job_progress(kHost, port, job);
  const auto t0 = Clock::now();
  body();
  const load::JobProgress b = load::read_job_progress(kHost, port, job);
  p.seconds = std::chrono::duration<double>(Clock::now() - t0).count();
  p.steps = b.step - a.step;
  if (a.step < 0 || b.step < 0 || b.done)
    fail(std::string("background job not stepping in ") + name);
  return p;
}

}  // namespace

int main(int argc, char** argv) {
  const Flags f = parse_flags(argc, argv);
  Studio studio;
  int port = f.port;
  int pid = f.pid;
  std::string workspace = f.workspace;
  if (!port) {
    if (workspace.empty()) {
      workspace = (fs::temp_directory_path() / ("choreo-studio-load-" + std::to_string(::getpid())))
                      .string();
      fs::remove_all(workspace);
    }
    studio.start(f.choreo, workspace);
    port = studio.port;
    pid = studio.pid;
  }
  std::printf("choreo-studio-load: studio on port %d (pid %d), workspace %s\n", port, pid,
              workspace.empty() ? "(attached)" : workspace.c_str());
  std::printf("load average at start: %s (%u CPUs)\n", loadavg().c_str(),
              std::thread::hardware_concurrency());

  int64_t take = f.take, vae = f.vae_model, rnn = f.rnn_model;
  const auto setup0 = Clock::now();
  if (!take) {
    const load::Reply r =
        load::http_post(kHost, port, "/api/import?name=mariel.json",
                        slurp(f.data + "/mariel/mariel_selected_15x2000.json"), "application/json");
    if (r.status != 201) fail("import -> " + std::to_string(r.status) + ": " + r.body);
    take = r.json()["take"]["id"];
  }
  if (!vae || !rnn) {
    // The tiny models of tests/studio/load_test.cpp: the figures are about the server, not the
    // models, so each request is cheap and the server's own overhead shows.
    const int64_t vj = train(port, load::tiny_seq_vae_request(take, 24, "load-vae"));
    const int64_t rj = train(port, load::tiny_rnn_request(take, 24, 12, "load-rnn"));
    vae = trained_model(port, vj);
    rnn = trained_model(port, rj);
  }
  std::printf("setup: take %lld, seq-vae model %lld, rnn model %lld (%.1f s)\n", (long long)take,
              (long long)vae, (long long)rnn,
              std::chrono::duration<double>(Clock::now() - setup0).count());

  const int64_t job = train(
      port, {{"take_ids", {take}},
             {"family", "pose-ae"},
             {"name", "background"},
             {"settings",
              {{"steps", 100000000}, {"hidden", 32}, {"latent", 8}, {"checkpoint-every", 200}}}});
  for (int i = 0; i < 300 && load::read_job_progress(kHost, port, job).step <= 0; ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(100));

  RssSampler rss;
  rss.pid = pid;
  if (pid) rss.start();
  StepSampler steps;
  steps.port = port;
  steps.job = job;
  steps.start();

  load::LoadOptions o;
  o.port = port;
  o.vae_model_id = vae;
  o.vary_take_id = take;
  o.rnn_model_id = rnn;
  const std::string import_file = f.import_file.empty()
                                      ? f.data + "/bandai-namco-1/dataset-1_dash_normal_001.bvh"
                                      : f.import_file;
  o.import_bytes = slurp(import_file);
  o.import_name = fs::path(import_file).filename().string();
  o.vary_count = f.vary_count;
  o.generate_frames = f.generate_frames;

  std::vector<Phase> phases;
  phases.push_back(measure("idle", port, job, [&] {
    std::this_thread::sleep_for(std::chrono::duration<double>(f.idle_seconds));
  }));
  load::LoadReport one, many;
  rss.phase = 1;
  steps.phase = 1;
  phases.push_back(measure("1 client", port, job, [&] {
    load::LoadOptions b = o;
    b.clients = 1;
    b.seconds = f.baseline_seconds;
    one = load::run_load(b);
  }));
  rss.phase = 2;
  steps.phase = 2;
  char label[32];
  std::snprintf(label, sizeof label, "%d clients", f.clients);
  phases.push_back(measure(label, port, job, [&] {
    load::LoadOptions b = o;
    b.clients = f.clients;
    b.seconds = f.seconds;
    many = load::run_load(b);
  }));
  rss.phase = 3;
  steps.phase = 3;
  rss.finish();
  steps.finish();
  const std::string load_end = loadavg();

  std::printf("\n1 client, %.0f s:\n%s", f.baseline_seconds, load::format_report(one).c_str());
  std::printf("\n%d clients, %.0f s:\n%s", f.clients, f.seconds, load::format_report(many).c_str());
  std::printf(
      "\nthroughput %d clients : 1 client = %.2f (%.1f vs %.1f req/s)\n", f.clients,
      one.requests_per_second() > 0 ? many.requests_per_second() / one.requests_per_second() : 0.0,
      many.requests_per_second(), one.requests_per_second());

  std::printf("\nbackground training (pose-ae, hidden 32):\n%-10s %8s %8s %10s %8s %16s\n", "phase",
              "seconds", "steps", "steps/s", "ratio", "slowest 2 s");
  for (size_t i = 0; i < phases.size(); ++i) {
    const Phase& p = phases[i];
    const double slowest = steps.slowest(int(i));
    char low[32] = "-";
    if (slowest >= 0) std::snprintf(low, sizeof low, "%.1f steps/s", slowest);
    std::printf("%-10s %8.1f %8lld %10.1f %8.2f %16s\n", p.name, p.seconds, (long long)p.steps,
                p.steps_per_second(),
                phases[0].steps_per_second() > 0
                    ? p.steps_per_second() / phases[0].steps_per_second()
                    : 0.0,
                low);
  }

  if (pid) {
    const auto s = rss.of(2);
    if (!s.empty()) {
      long lo = s[0].second, hi = s[0].second;
      for (const auto& [t, r] : s) lo = std::min(lo, r), hi = std::max(hi, r);
      // The slope leaves out the first 10 s: allocator arenas and caches settle there.
      std::vector<std::pair<double, long>> settled;
      for (const auto& x : s)
        if (x.first - s[0].first >= 10.0) settled.push_back(x);
      std::printf(
          "\nserver RSS over the %d-client run (%zu samples, MiB): start %.1f, min %.1f, max "
          "%.1f, end %.1f; slope after the first 10 s %+.2f MiB/min\n",
          f.clients, s.size(), s.front().second / 1024.0, lo / 1024.0, hi / 1024.0,
          s.back().second / 1024.0, slope_mib_per_min(settled));
    }
  }
  std::printf("load average at end: %s\n", load_end.c_str());

  const load::Reply stopped =
      load::http_post_json(kHost, port, "/api/jobs/" + std::to_string(job) + "/stop", {});
  const json ended = load::wait_for_job(kHost, port, job, 120);
  std::printf("background job %lld: %s\n", (long long)job, ended.value("status", "?").c_str());
  if (studio.pid > 0) {
    const int rc = studio.stop();
    std::printf("studio exit status %d\n", rc);
    const std::string cmd = "'" + f.choreo + "' studio --check --workspace '" + workspace + "'";
    const int check = std::system(cmd.c_str());
    std::printf("choreo studio --check: %s\n", check == 0 ? "ok" : "FAILED");
    if (f.workspace.empty()) {
      std::error_code ec;
      fs::remove_all(workspace, ec);
      fs::remove(workspace + ".log", ec);
    }
  }
  const bool ok = one.errors() == 0 && many.errors() == 0 && one.all_finished() &&
                  many.all_finished() && stopped.status == 200;
  return ok ? 0 : 1;
}
