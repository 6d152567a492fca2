// The studio under load: a real `choreo studio` process, four clients varying phrases, continuing
// takes, importing files and keeping variations for a few seconds while a training job runs in
// the background. Nothing may fail, no client may hang, the job must keep stepping, memory must
// not run away, and the workspace must check clean afterwards. (choreo-studio-load runs the same
// for a minute and prints the figures in docs/reliability.md.)
#include <netinet/in.h>
#include <netinet/tcp.h>
#include <sys/socket.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "load_client.h"
#include "motion/atomic_file.h"
#include "studio_fixture.h"
#include "test_support.h"

namespace choreo {
namespace {
using nlohmann::json;

constexpr const char* kHost = "127.0.0.1";

// Trains through POST /api/train and returns the job id (202 expected).
int64_t start_training(int port, const json& request) {
  const load::Reply r = load::http_post_json(kHost, port, "/api/train", request);
  EXPECT_EQ(r.status, 202) << r.body;
  const json j = r.json();
  return j.is_object() && j.contains("job") ? j["job"].value("id", int64_t(0)) : 0;
}

// The tiny models: a few dozen steps, so that they are trained in seconds.
json tiny_vae(int64_t take) { return load::tiny_seq_vae_request(take, 24, "load-vae"); }
json tiny_rnn(int64_t take) { return load::tiny_rnn_request(take, 24, 12, "load-rnn"); }

// A pose autoencoder that would train for hours: it is stopped at the end of the test. Its
// checkpoints (every 200 steps) write model files while the load runs.
json long_pose_ae(int64_t take) {
  return {
      {"take_ids", {take}},
      {"family", "pose-ae"},
      {"preset", "quick"},
      {"name", "background"},
      {"settings", {{"steps", 1000000}, {"hidden", 32}, {"latent", 8}, {"checkpoint-every", 200}}}};
}

TEST(StudioLoad, FourClientsVaryGenerateAndImportWhileTrainingRuns) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string dir = test::scratch_dir("studio-load");
  const std::string ws = dir + "/ws";
  test::ChoreoProcess studio({"studio", "--workspace", ws, "--port", "0", "--open-browser", "no"},
                             dir + "/studio.log");
  const int port = studio.wait_for_studio_port(30);
  ASSERT_GT(port, 0) << studio.log();

  const load::Reply imported = load::http_post(
      kHost, port, "/api/import?name=mariel.json",
      read_file(test::shared_file("mariel/mariel_selected_15x2000.json")), "application/json");
  ASSERT_EQ(imported.status, 201) << imported.body;
  const int64_t take = imported.json()["take"]["id"];

  const int64_t vae_job = start_training(port, tiny_vae(take));
  const int64_t rnn_job = start_training(port, tiny_rnn(take));
  const json vae = load::wait_for_job(kHost, port, vae_job, 120);
  const json rnn = load::wait_for_job(kHost, port, rnn_job, 120);
  ASSERT_EQ(vae.value("status", ""), "finished") << vae.dump();
  ASSERT_EQ(rnn.value("status", ""), "finished") << rnn.dump();

  const int64_t background = start_training(port, long_pose_ae(take));
  ASSERT_GT(background, 0);
  load::JobProgress before;
  for (int i = 0; i < 300 && before.step <= 0; ++i) {
    before = load::read_job_progress(kHost, port, background);
    if (before.step <= 0) std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  ASSERT_GT(before.step, 0) << "the background job never reported a step\n" << studio.log();
  const long rss_before_kib = studio.rss_kib();

  load::LoadOptions o;
  o.port = port;
  o.clients = 4;
  o.seconds = 10;
  o.vae_model_id = vae["model_id"];
  o.vary_take_id = take;
  o.rnn_model_id = rnn["model_id"];
  o.import_bytes = read_file(test::shared_file("bandai-namco-1/dataset-1_dash_normal_001.bvh"));
  o.import_name = "dash.bvh";
  const load::LoadReport report = load::run_load(o);
  const std::string table = load::format_report(report);
  std::printf("%s", table.c_str());  // the figures, in the test log

  EXPECT_TRUE(report.all_finished()) << "a client hung (deadlock?)\n" << table;
  EXPECT_EQ(report.errors(), 0) << table;
  for (load::RequestKind k : {load::RequestKind::Vary, load::RequestKind::Generate,
                              load::RequestKind::Import, load::RequestKind::Keep})
    EXPECT_GE(report.of(k).count, 3) << load::to_string(k) << " ran too rarely\n" << table;

  const load::JobProgress after = load::read_job_progress(kHost, port, background);
  EXPECT_FALSE(after.done) << "the background job ended during the load";
  EXPECT_GT(after.step, before.step) << "the background job did not step during the load";

  ASSERT_TRUE(studio.running()) << studio.log();
  // Generous: the load adds takes (small files, a few cached), variations (64 remembered) and
  // allocator slack, not hundreds of megabytes. A leak per request would cross it in seconds.
  const long rss_after_kib = studio.rss_kib();
  EXPECT_LT(rss_after_kib - rss_before_kib, 300 * 1024)
      << "RSS grew from " << rss_before_kib << " KiB to " << rss_after_kib << " KiB";
  const load::Reply health = load::http_get(kHost, port, "/health");
  EXPECT_EQ(health.status, 200) << health.body;

  // The catalogue holds every take the load made: the imported one, one per import, generate
  // and keep.
  const json takes = load::http_get(kHost, port, "/api/takes").json();
  ASSERT_TRUE(takes.is_object()) << "GET /api/takes did not answer JSON";
  const int64_t made = report.of(load::RequestKind::Import).count +
                       report.of(load::RequestKind::Generate).count +
                       report.of(load::RequestKind::Keep).count;
  EXPECT_EQ(int64_t(takes["takes"].size()), 1 + made);

  const load::Reply stopped =
      load::http_post_json(kHost, port, "/api/jobs/" + std::to_string(background) + "/stop", {});
  EXPECT_EQ(stopped.status, 200) << stopped.body;
  const json ended = load::wait_for_job(kHost, port, background, 60);
  EXPECT_EQ(ended.value("status", ""), "stopped") << ended.dump();

  // Killed, not stopped: whatever the load left half-done must still check clean (the workspace
  // writes files before the rows that point at them).
  studio.kill_hard();
  const test::CommandResult check = test::run_choreo("studio --check --workspace '" + ws + "'");
  EXPECT_EQ(check.exit_code, 0) << check.output;
}

// Regression: cpp-httplib writes a reply's headers and its body in two writes, and with Nagle's
// algorithm on the body waited for the client's delayed ACK: every API reply took ~40 ms more
// than its work (one client managed 15 requests/s against 85 with the fix). Checked without a
// clock: the server's listening socket and the connection it accepted both have TCP_NODELAY.
class StudioSockets : public test::StudioServerTest {
 protected:
  void SetUp() override { start_server(StudioOptions{}, "sockets-", 30); }
};

TEST_F(StudioSockets, ServerSocketsHaveTcpNodelay) {
  client_->set_keep_alive(true);  // so that the server's end of the connection stays open
  auto res = client_->Get("/health");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  int checked = 0;
  for (const auto& entry : std::filesystem::directory_iterator("/proc/self/fd")) {
    const int fd = std::stoi(entry.path().filename().string());
    sockaddr_in local{};
    socklen_t len = sizeof local;
    if (::getsockname(fd, reinterpret_cast<sockaddr*>(&local), &len) != 0 ||
        local.sin_family != AF_INET || ntohs(local.sin_port) != port_)
      continue;  // not a socket, or the client's end (an ephemeral port)
    int on = 0;
    socklen_t size = sizeof on;
    ASSERT_EQ(::getsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &on, &size), 0);
    EXPECT_NE(on, 0) << "server socket fd " << fd << " has Nagle's algorithm on";
    ++checked;
  }
  EXPECT_GE(checked, 2) << "expected the listening socket and the accepted connection";
  client_->stop();  // hang up now rather than make the server wait out the keep-alive
}

}  // namespace
}  // namespace choreo
