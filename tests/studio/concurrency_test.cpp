// Several clients at once against one in-process studio: the requests the load test sends from
// outside, here inside the test binary so that ThreadSanitizer (the `tsan` preset) sees both the
// handlers and the background training threads. Under a normal build they check that
// concurrent requests all succeed and leave a consistent catalogue.
#include <atomic>
#include <mutex>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

#include "load_client.h"
#include "motion/atomic_file.h"
#include "studio/http.h"
#include "studio/server.h"
#include "studio_fixture.h"
#include "test_support.h"

namespace choreo {
namespace {
using nlohmann::json;

constexpr int kClients = 4;

class StudioConcurrency : public test::StudioServerTest {
 protected:
  void SetUp() override { start_server(StudioOptions{}, "concurrency-", /*read_timeout_s=*/300); }

  // The first failure of each kind, "METHOD PATH -> STATUS: body", collected from all threads.
  void expect_status(const httplib::Result& res, const std::string& what, int expected) {
    if (res && res->status == expected) return;
    std::lock_guard<std::mutex> lock(failures_mutex_);
    failures_.push_back(what + " -> " + (res ? std::to_string(res->status) + ": " + res->body
                                             : std::string("no reply")));
  }

  std::string mariel_bytes() {
    return read_file(test::shared_file("mariel/mariel_selected_15x2000.json"));
  }

  std::mutex failures_mutex_;
  std::vector<std::string> failures_;
};

TEST_F(StudioConcurrency, FourClientsImportReadExportAndEditAtOnce) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string bytes = mariel_bytes();
  constexpr int kRounds = 3;
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      httplib::Client http("127.0.0.1", port_);
      http.set_read_timeout(300);
      for (int r = 0; r < kRounds; ++r) {
        const std::string name = "c" + std::to_string(c) + "-r" + std::to_string(r) + ".json";
        auto imported = http.Post(("/api/import?name=" + name).c_str(), bytes, "application/json");
        expect_status(imported, "POST /api/import " + name, 201);
        if (!imported || imported->status != 201) continue;
        const int64_t id = json::parse(imported->body)["take"]["id"];
        const std::string take = "/api/takes/" + std::to_string(id);
        expect_status(http.Get("/api/takes"), "GET /api/takes", 200);
        expect_status(http.Get((take + "/frames").c_str()), "GET " + take + "/frames", 200);
        expect_status(http.Get((take + "/export?format=csv").c_str()), "GET " + take + "/export",
                      200);
        expect_status(http.Patch(take.c_str(), json{{"notes", "client " + std::to_string(c)}}.dump(),
                                 "application/json"),
                      "PATCH " + take, 200);
      }
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_TRUE(failures_.empty()) << failures_.size() << " failed requests, first: " << failures_[0];
  const auto takes = ws_->list_takes();
  EXPECT_EQ(takes.size(), size_t(kClients * kRounds));
  EXPECT_TRUE(ws_->check().ok());
}

TEST_F(StudioConcurrency, FourClientsSampleOneModelAndKeepTheirVariations) {
  CHOREO_REQUIRE_SHARED_DATA();
  auto imported = client_->Post("/api/import?name=mariel.json", mariel_bytes(), "application/json");
  ASSERT_TRUE(imported && imported->status == 201) << (imported ? imported->body : "no reply");
  const int64_t take = json::parse(imported->body)["take"]["id"];
  const json request = load::tiny_seq_vae_request(take, 8);
  auto started = client_->Post("/api/train", request.dump(), "application/json");
  ASSERT_TRUE(started && started->status == 202) << (started ? started->body : "no reply");
  const int64_t job = json::parse(started->body)["job"]["id"];
  // Follow the event stream to its end (the server closes it when the job is done).
  httplib::Client events("127.0.0.1", port_);
  events.set_read_timeout(600);
  std::string stream;
  auto res = events.Get(("/api/jobs/" + std::to_string(job) + "/events").c_str(),
                        [&](const char* data, size_t n) {
                          stream.append(data, n);
                          return true;
                        });
  ASSERT_TRUE(res);
  const auto record = ws_->find_job(job);
  ASSERT_TRUE(record && record->status == "finished") << stream;
  ASSERT_TRUE(record->model_id);
  const int64_t model = *record->model_id;

  constexpr int kRounds = 2;
  std::vector<std::thread> clients;
  for (int c = 0; c < kClients; ++c) {
    clients.emplace_back([&, c] {
      httplib::Client http("127.0.0.1", port_);
      http.set_read_timeout(300);
      for (int r = 0; r < kRounds; ++r) {
        auto sampled = http.Post(
            "/api/sample", json{{"model_id", model}, {"count", 2}, {"seed", c * 10 + r}}.dump(),
            "application/json");
        expect_status(sampled, "POST /api/sample", 200);
        if (!sampled || sampled->status != 200) continue;
        const std::string vid = json::parse(sampled->body)["variations"][0]["vid"];
        expect_status(http.Post("/api/vary/keep", json{{"vid", vid}}.dump(), "application/json"),
                      "POST /api/vary/keep " + vid, 201);
      }
    });
  }
  for (auto& t : clients) t.join();
  EXPECT_TRUE(failures_.empty()) << failures_.size() << " failed requests, first: " << failures_[0];
  EXPECT_EQ(ws_->list_takes().size(), size_t(1 + kClients * kRounds));
}

// stop() while a training request is being handled: the job is either refused (503) or started
// and then joined and marked stopped; no thread is left running and no job row says "running".
// (The thread used to be assigned after the job was published, racing stop_ml_jobs' join.)
TEST_F(StudioConcurrency, TrainingRequestedDuringShutdownIsJoinedOrRefused) {
  CHOREO_REQUIRE_SHARED_DATA();
  auto imported = client_->Post("/api/import?name=mariel.json", mariel_bytes(), "application/json");
  ASSERT_TRUE(imported && imported->status == 201) << (imported ? imported->body : "no reply");
  const int64_t take = json::parse(imported->body)["take"]["id"];
  const json request = {{"take_ids", {take}},
                        {"family", "pose-ae"},
                        {"preset", "quick"},
                        {"settings", {{"steps", 100000}, {"hidden", 16}, {"latent", 4}}}};
  std::atomic<int> status{0};
  std::thread trainer([&] {
    httplib::Client http("127.0.0.1", port_);
    http.set_read_timeout(300);
    auto res = http.Post("/api/train", request.dump(), "application/json");
    status = res ? res->status : -1;
  });
  // Stop once the request has reached the server (a job row exists) or after a moment.
  for (int i = 0; i < 200 && ws_->list_jobs().empty(); ++i)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  server_->stop();
  trainer.join();
  thread_.join();  // listen() returns once every handler has finished
  const int s = status;
  EXPECT_TRUE(s == 202 || s == 503 || s == -1) << "POST /api/train answered " << s;
  for (const auto& job : ws_->list_jobs())
    EXPECT_NE(job.status, "running") << "job " << job.id << " was left running";
}

}  // namespace
}  // namespace choreo
