// `choreo studio` killed with SIGKILL while it imports takes, saves variations and trains, again
// and again. After every kill the catalogue is consistent (`choreo studio --check` exits 0: at
// worst a file without its row is left, never a row without its file) and every take it lists
// loads; the next start tidies the leftovers and keeps the interrupted training's last
// checkpoint as a model. The kill moments are random; the seed is printed.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <csignal>
#include <thread>

#include "load_client.h"
#include "motion/json_io.h"
#include "studio/http.h"
#include "studio/workspace.h"
#include "test_support.h"

namespace choreo {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

// Four seconds of 15 points: big enough that a write takes a while.
std::string phrase_json() { return encode_json(test::swinging_phrase(240, 15, 60.0f)); }

// A tiny rnn that trains "for ever": the kills and the SIGTERM stop it.
json endless_rnn(int64_t take, int checkpoint_every) {
  return load::tiny_rnn_request(take, 1000000, checkpoint_every);
}

json post(httplib::Client& c, const std::string& path, const json& body, int expect) {
  auto res = c.Post(path.c_str(), body.dump(), "application/json");
  EXPECT_TRUE(res) << path;
  if (!res) return {};
  EXPECT_EQ(res->status, expect) << path << ": " << res->body;
  return json::parse(res->body, nullptr, false);
}

json get(httplib::Client& c, const std::string& path) {
  auto res = c.Get(path.c_str());
  EXPECT_TRUE(res && res->status == 200) << path;
  return res ? json::parse(res->body, nullptr, false) : json();
}

// Polls GET /api/jobs until job `id` is no longer running (or two minutes pass); returns it.
json wait_for_job(httplib::Client& c, int64_t id) {
  json last;
  for (int i = 0; i < 1200; ++i) {
    const json jobs = get(c, "/api/jobs");
    for (const auto& j : jobs["jobs"])
      if (j["id"] == id) last = j;
    if (last.is_object() && last["status"] != "running") break;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return last;
}

class StudioKill : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = test::scratch_dir("studio-kill") + "/ws";
    phrase_ = phrase_json();
  }

  std::unique_ptr<test::ChoreoProcess> start(int round) {
    auto studio = std::make_unique<test::ChoreoProcess>(
        std::vector<std::string>{"studio", "--workspace", dir_, "--port", "0", "--open-browser",
                                 "no"},
        dir_ + "-" + std::to_string(round) + ".log");
    port_ = studio->wait_for_studio_port(60);
    EXPECT_GT(port_, 0) << studio->log();
    return studio;
  }

  // `choreo studio --check`: must pass however the last studio ended.
  void expect_consistent(const std::string& when) {
    const auto check = test::run_choreo("studio --check --workspace '" + dir_ + "'");
    EXPECT_EQ(check.exit_code, 0) << when << "\n" << check.output;
    EXPECT_EQ(check.output.find("problem:"), std::string::npos) << when << "\n" << check.output;
    auto ws = Workspace::open(dir_, /*create=*/false);
    for (const TakeRecord& t : ws->list_takes())
      EXPECT_EQ(ws->load_take(t.id)->frames, t.frames) << when << ": take " << t.name;
  }

  std::string dir_, phrase_;
  int port_ = 0;
};

TEST_F(StudioKill, KilledDuringImportsVariationsAndTrainingLeavesTheCatalogueConsistent) {
  const unsigned seed = std::random_device{}();
  std::mt19937 rng(seed);
  SCOPED_TRACE("random kill moments from seed " + std::to_string(seed));

  // A take and a tiny sequence VAE to vary it with.
  int64_t take = 0, vae = 0;
  {
    auto studio = start(0);
    httplib::Client c("127.0.0.1", port_);
    c.set_read_timeout(120);
    auto res = c.Post("/api/import?name=phrase.json", phrase_, "application/json");
    ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "no reply");
    take = json::parse(res->body)["take"]["id"];
    const json started = post(c, "/api/train", load::tiny_seq_vae_request(take, 6), 202);
    const json job = wait_for_job(c, started["job"]["id"]);
    ASSERT_TRUE(job.is_object()) << started.dump() << "\n" << studio->log();
    ASSERT_EQ(job["status"], "finished") << job.dump() << "\n" << studio->log();
    vae = job["model_id"];
    studio->kill_hard();
  }
  expect_consistent("after setting up");

  int64_t training_job = 0;
  int total_imported = 0, total_kept = 0;
  for (int round = 1; round <= 5; ++round) {
    auto studio = start(round);
    std::atomic<bool> dead{false};
    std::atomic<int> imported{0}, kept{0};
    if (round == 1) {
      // A long training run that the kills interrupt; its checkpoints are files without rows.
      httplib::Client c("127.0.0.1", port_);
      const json started = post(c, "/api/train", endless_rnn(take, 2), 202);
      training_job = started["job"]["id"];
      // Kill it only once it has a checkpoint to lose.
      const std::string checkpoint =
          dir_ + "/" + started["job"]["settings"]["model_file"].get<std::string>();
      for (int i = 0; i < 600 && !fs::exists(checkpoint); ++i)
        std::this_thread::sleep_for(std::chrono::milliseconds(100));
      ASSERT_TRUE(fs::exists(checkpoint)) << studio->log();
    }
    std::vector<std::thread> clients;
    clients.emplace_back([&] {  // imports
      httplib::Client c("127.0.0.1", port_);
      c.set_read_timeout(10);
      while (!dead) {
        auto res = c.Post("/api/import?name=phrase.json", phrase_, "application/json");
        if (res && res->status == 201) ++imported;
      }
    });
    clients.emplace_back([&] {  // variations, kept as takes
      httplib::Client c("127.0.0.1", port_);
      c.set_read_timeout(10);
      while (!dead) {
        auto res = c.Post("/api/vary",
                          json{{"model_id", vae}, {"take_id", take}, {"sigma", 0.5}, {"count", 2}}
                              .dump(),
                          "application/json");
        if (!res || res->status != 200) continue;
        const json v = json::parse(res->body);
        auto keep = c.Post("/api/vary/keep", json{{"vid", v["variations"][0]["vid"]}}.dump(),
                           "application/json");
        if (keep && keep->status == 201) ++kept;
      }
    });
    const int delay_ms = std::uniform_int_distribution<int>(300, 2500)(rng);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    studio->kill_hard();
    dead = true;
    for (auto& t : clients) t.join();
    const std::string when = "round " + std::to_string(round) + ", killed after " +
                             std::to_string(delay_ms) + " ms (" + std::to_string(imported) +
                             " imports, " + std::to_string(kept) + " variations kept)";
    std::printf("%s\n", when.c_str());
    expect_consistent(when);
    total_imported += imported;
    total_kept += kept;
  }
  // The kills must have landed among the writes this test is about.
  EXPECT_GT(total_imported, 0);
  EXPECT_GT(total_kept, 0);

  // The next start tidies up: --check then finds nothing left over, the interrupted job says
  // so, and its last checkpoint is a catalogued model.
  auto studio = start(6);
  httplib::Client c("127.0.0.1", port_);
  json job;
  const json jobs = get(c, "/api/jobs"), models = get(c, "/api/models");
  for (const auto& j : jobs["jobs"])
    if (j["id"] == training_job) job = j;
  EXPECT_EQ(job["status"], "interrupted") << job.dump();
  bool checkpoint_kept = false;
  for (const auto& m : models["models"])
    if (job.contains("model_id") && m["id"] == job["model_id"]) {
      checkpoint_kept = true;
      EXPECT_EQ(m["family"], "rnn");
      EXPECT_EQ(m["metrics"]["status"], "interrupted");
      EXPECT_GT(m["metrics"]["steps"].get<long long>(), 0);
    }
  EXPECT_TRUE(checkpoint_kept) << job.dump() << "\n" << studio->log();
  studio->kill_hard();
  const auto check = test::run_choreo("studio --check --repair --workspace '" + dir_ + "'");
  EXPECT_EQ(check.exit_code, 0) << check.output;
  EXPECT_EQ(check.output.find("leftover:"), std::string::npos) << check.output;
  EXPECT_NE(check.output.find("\nok\n"), std::string::npos) << check.output;
}

TEST_F(StudioKill, SigtermStopsTrainingAtACheckpointAndExitsCleanly) {
  auto studio = start(0);
  httplib::Client c("127.0.0.1", port_);
  c.set_read_timeout(60);
  auto res = c.Post("/api/import?name=phrase.json", phrase_, "application/json");
  ASSERT_TRUE(res && res->status == 201) << (res ? res->body : "no reply");
  const int64_t take = json::parse(res->body)["take"]["id"];
  const json started = post(c, "/api/train", endless_rnn(take, 1000), 202);
  const std::string checkpoint =
      dir_ + "/" + started["job"]["settings"]["model_file"].get<std::string>();
  std::this_thread::sleep_for(std::chrono::seconds(2));  // training, between checkpoints
  // What `kill`, systemd and docker stop send: the studio stops the job with a checkpoint,
  // catalogues the model and exits 0.
  studio->signal(SIGTERM);
  EXPECT_EQ(studio->wait(), 0) << studio->log();
  EXPECT_NE(studio->log().find("choreo studio: stopped"), std::string::npos) << studio->log();
  EXPECT_TRUE(fs::exists(checkpoint));
  auto ws = Workspace::open(dir_, /*create=*/false);
  const auto job = ws->find_job(started["job"]["id"]);
  ASSERT_TRUE(job.has_value());
  EXPECT_EQ(job->status, "stopped") << job->message;
  ASSERT_TRUE(job->model_id.has_value()) << job->message;
  EXPECT_EQ(ws->find_model(*job->model_id)->file,
            started["job"]["settings"]["model_file"].get<std::string>());
  EXPECT_TRUE(ws->check().leftovers.empty());
}

}  // namespace
}  // namespace choreo
