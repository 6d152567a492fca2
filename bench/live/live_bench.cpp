// choreo-live-bench: how steadily `choreo live` streams, on loopback (not a test; figures vary
// with machine load). A receiver thread in this process timestamps every bundle on arrival;
// the stream runs for --seconds at --fps. Reports bundles sent and received, frames the clock
// dropped, frames that repeated because generation lagged, the inter-bundle interval at the
// receiver (p1, p50, p99, max), and the CPU time of the whole process (stream threads and the
// receiver) as a share of one core (getrusage). Results: docs/benchmarks.md, "Live".
// Usage: choreo-live-bench --model M [--seconds 60] [--fps 60] [--layout aitoolbox]
#include <fmt/format.h>
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cstring>
#include <mutex>
#include <string>
#include <thread>
#include <vector>

#include "live/generation_threads.h"
#include "live/live_stream.h"
#include "motion/error.h"

using namespace choreo;
using Clock = std::chrono::steady_clock;

namespace {

double cpu_seconds() {
  rusage u{};
  getrusage(RUSAGE_SELF, &u);
  return double(u.ru_utime.tv_sec + u.ru_stime.tv_sec) +
         1e-6 * double(u.ru_utime.tv_usec + u.ru_stime.tv_usec);
}

double percentile(std::vector<double> v, double p) {
  if (v.empty()) return 0;
  std::sort(v.begin(), v.end());
  return v[std::min(v.size() - 1, size_t(p / 100.0 * double(v.size() - 1) + 0.5))];
}

}  // namespace

int main(int argc, char** argv) {
  std::string model_path, layout = "aitoolbox";
  double seconds = 60, fps = 60;
  for (int i = 1; i + 1 < argc; i += 2) {
    if (!std::strcmp(argv[i], "--model")) model_path = argv[i + 1];
    else if (!std::strcmp(argv[i], "--seconds")) seconds = std::stod(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--fps")) fps = std::stod(argv[i + 1]);
    else if (!std::strcmp(argv[i], "--layout")) layout = argv[i + 1];
    else {
      fmt::print(stderr, "choreo-live-bench: unknown flag {}\n", argv[i]);
      return 3;
    }
  }
  if (model_path.empty()) {
    fmt::print(stderr, "usage: choreo-live-bench --model M [--seconds 60] [--fps 60] [--layout L]\n");
    return 3;
  }
  try {
    std::mutex mutex;
    std::vector<Clock::time_point> arrivals;
    arrivals.reserve(size_t(seconds * fps * 1.1) + 16);
    OscReceiver receiver(
        parse_osc_endpoint("127.0.0.1:0", "receiver", "", /*allow_any_port=*/true), "receiver",
        [&](const std::vector<OscMessage>&) {
          const auto now = Clock::now();
          std::lock_guard<std::mutex> lock(mutex);
          arrivals.push_back(now);
        },
        nullptr);
    set_generation_threads(1);  // as `choreo live` does
    auto model = std::make_shared<const Model>(Model::load(model_path, "cpu"));
    LiveStreamOptions o;
    o.layout = parse_osc_layout(layout);
    o.convention = default_convention(o.layout);
    o.fps = fps;
    o.log = [](const std::string& line) { fmt::print(stderr, "stream: {}\n", line); };
    LiveStream stream(model, std::nullopt, 0,
                      parse_osc_endpoint(fmt::format("127.0.0.1:{}", receiver.port()), "--osc-out"), o);
    const double cpu0 = cpu_seconds();
    const auto t0 = Clock::now();
    stream.start();
    // σ moves every 2 s (between two values the RNN and the VAE both accept), and each time
    // the delay until the first bundle made with it is noted.
    std::vector<double> latencies_ms, shown_ms;
    auto note = [&] {
      const LiveStats s = stream.stats();
      latencies_ms.push_back(s.control_latency_ms);
      shown_ms.push_back(s.control_shown_ms);
    };
    for (int change = 1; std::chrono::duration<double>(Clock::now() - t0).count() + 2 < seconds; ++change) {
      std::this_thread::sleep_for(std::chrono::seconds(2));
      if (change > 1) note();
      stream.set_sigma(change % 2 ? 1.0f : 0.5f);
    }
    std::this_thread::sleep_until(t0 + std::chrono::duration_cast<Clock::duration>(
                                           std::chrono::duration<double>(seconds)));
    note();
    stream.stop();
    const double wall = std::chrono::duration<double>(Clock::now() - t0).count();
    const double cpu = cpu_seconds() - cpu0;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));  // the last bundles in flight
    const LiveStats s = stream.stats();
    std::vector<double> intervals_ms;
    {
      std::lock_guard<std::mutex> lock(mutex);
      for (size_t i = 1; i < arrivals.size(); ++i)
        intervals_ms.push_back(std::chrono::duration<double>(arrivals[i] - arrivals[i - 1]).count() * 1e3);
    }
    fmt::print("model {} ({}), layout {}, {} fps for {:.1f} s\n", model_path, s.model, layout, fps, wall);
    fmt::print("bundles sent {}, received {}, dropped by the clock {}, repeated (generation behind) {}, "
               "send errors {}, chunks generated {}\n",
               s.frames_sent, intervals_ms.size() + 1, s.dropped, s.starved, s.send_errors, s.chunks);
    fmt::print("inter-bundle interval at the receiver, ms (target {:.2f}): p1 {:.2f}  p50 {:.2f}  "
               "p99 {:.2f}  max {:.2f}\n",
               1e3 / fps, percentile(intervals_ms, 1), percentile(intervals_ms, 50),
               percentile(intervals_ms, 99), percentile(intervals_ms, 100));
    fmt::print("σ changes {}: first bundle made with the new σ after, ms: p50 {:.1f}  max {:.1f} "
               "({:.1f} frames at most)\n",
               latencies_ms.size(), percentile(latencies_ms, 50), percentile(latencies_ms, 100),
               percentile(latencies_ms, 100) * fps / 1e3);
    fmt::print("σ changes: first bundle showing frames made with it (playing, or interpolated "
               "towards), ms: p50 {:.1f}  max {:.1f} ({:.1f} frames at most)\n",
               percentile(shown_ms, 50), percentile(shown_ms, 100),
               percentile(shown_ms, 100) * fps / 1e3);
    fmt::print("CPU (getrusage, whole process): {:.2f} s in {:.1f} s = {:.1f}% of one core\n", cpu,
               wall, 100.0 * cpu / wall);
  } catch (const Error& e) {
    fmt::print(stderr, "choreo-live-bench: error: {}\n", e.what());
    return 2;
  }
  return 0;
}
