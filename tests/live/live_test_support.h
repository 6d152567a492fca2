// For the live tests: an OSC receiver on 127.0.0.1 (a free port) that keeps every bundle it
// gets, and tiny models trained once per binary with the real `choreo train`.
#pragma once

#include <gtest/gtest.h>

#include <chrono>
#include <condition_variable>
#include <map>
#include <mutex>
#include <thread>
#include <vector>

#include "live/osc_socket.h"
#include "test_support.h"

namespace choreo::test {

class OscCollector {
 public:
  OscCollector()
      : receiver_(parse_osc_endpoint("127.0.0.1:0", "test", "", /*allow_any_port=*/true), "test",
                  [this](const std::vector<OscMessage>& packet) {
                    std::lock_guard<std::mutex> lock(mutex_);
                    packets_.push_back(packet);
                    arrived_.notify_all();
                  },
                  [this](const std::string& error) {
                    std::lock_guard<std::mutex> lock(mutex_);
                    errors_.push_back(error);
                  }) {}

  int port() const { return receiver_.port(); }
  std::string address() const { return "127.0.0.1:" + std::to_string(port()); }

  // Waits (at most `timeout_s`, a guard against a hang, not a measurement) until `count`
  // packets have arrived in all; returns them all.
  std::vector<std::vector<OscMessage>> wait_for(size_t count, double timeout_s = 60) {
    std::unique_lock<std::mutex> lock(mutex_);
    arrived_.wait_for(lock, std::chrono::duration<double>(timeout_s),
                      [&] { return packets_.size() >= count; });
    return packets_;
  }
  size_t count() {
    std::lock_guard<std::mutex> lock(mutex_);
    return packets_.size();
  }
  std::vector<std::string> errors() {
    std::lock_guard<std::mutex> lock(mutex_);
    return errors_;
  }

 private:
  std::mutex mutex_;
  std::condition_variable arrived_;
  std::vector<std::vector<OscMessage>> packets_;
  std::vector<std::string> errors_;
  OscReceiver receiver_;  // last: its thread starts once the rest is built
};

inline std::string live_mariel() { return shared_file("mariel/mariel_selected_15x2000.json"); }
inline std::string live_bvh() {
  return shared_file("bandai-namco-1/dataset-1_bow_active_001.bvh");
}

// A tiny model of `family` ("rnn", "seq-vae") trained on `data` for a few steps: the live tests
// need a model that generates, not one that dances well.
inline std::string live_tiny_model(const std::string& family, const std::string& data) {
  static std::map<std::string, std::string> cache;
  const std::string key = family + "|" + data;
  if (cache.count(key)) return cache[key];
  const std::string dir = scratch_dir("live-model-" + family + "-" + std::to_string(cache.size()));
  const std::string out = dir + "/m.choreo";
  const std::string sizes =
      family == "rnn" ? "--layers 1 --hidden 16" : "--layers 1 --hidden 16 --latent 8 --seq-len 16";
  auto r = run_choreo("train " + family + " --data '" + data + "' --out '" + out +
                      "' --preset quick " + sizes + " --steps 8 --threads 1 --device cpu");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  cache[key] = out;
  return out;
}

}  // namespace choreo::test
