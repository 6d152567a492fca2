// The studio's ML routes end to end: train tiny models through /api/train (a background job
// followed over server-sent events), then continue, vary, keep, sample and use the latent map.
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "motion/atomic_file.h"
#include "studio/http.h"
#include "studio/server.h"
#include "live/live_test_support.h"
#include "studio_fixture.h"
#include "test_support.h"

namespace choreo {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

class StudioMl : public test::StudioServerTest {
 protected:
  void SetUp() override { start_server(StudioOptions{}, "ml-", /*read_timeout_s=*/300); }

  int64_t import_mariel() {
    const std::string bytes = read_file(test::shared_file("mariel/mariel_selected_15x2000.json"));
    auto res = client_->Post("/api/import?name=mariel.json", bytes, "application/json");
    EXPECT_TRUE(res && res->status == 201) << (res ? res->body : "no reply");
    return json::parse(res->body)["take"]["id"];
  }

  // A tiny RNN trained on `take` for a few steps (0 when training failed, reported): the routes
  // that use one check plumbing, not dance.
  int64_t train_tiny_rnn(int64_t take) {
    std::vector<double> losses;
    const json job = train({{"take_ids", {take}},
                            {"family", "rnn"},
                            {"preset", "quick"},
                            {"settings",
                             {{"steps", 12},
                              {"lookback", 4},
                              {"layers", 1},
                              {"hidden", 16},
                              {"batch", 8},
                              {"checkpoint-every", 6}}}},
                           &losses);
    EXPECT_EQ(job["status"], "finished") << job.dump();
    return job.value("model_id", int64_t(0));
  }

  // A piece's composed frames as the stage fetches them: float32, frames × points × 3.
  std::vector<float> piece_frames(const json& piece) {
    auto r = client_->Get(("/api/pieces/" + std::to_string(piece["id"].get<int64_t>()) + "/frames").c_str());
    EXPECT_TRUE(r && r->status == 200) << (r ? r->body : "no reply");
    if (!r || r->status != 200) return {};
    std::vector<float> v(r->body.size() / 4);
    std::memcpy(v.data(), r->body.data(), r->body.size());
    return v;
  }

};

TEST_F(StudioMl, PoseAutoencoderTrainsThenDrawsAndPerturbsTheLatentMap) {
  CHOREO_REQUIRE_SHARED_DATA();
  const int64_t take = import_mariel();
  std::vector<double> losses;
  const json job = train(
      {{"take_ids", {take}},
       {"family", "pose-ae"},
       {"preset", "quick"},
       {"name", "poses"},
       {"settings",
        {{"steps", 60}, {"lr", 3e-3}, {"hidden", 32}, {"latent", 8}, {"checkpoint-every", 30}}}},
      &losses);
  ASSERT_EQ(job["status"], "finished") << job.dump();
  ASSERT_GE(losses.size(), 2u);
  EXPECT_LT(losses.back(), losses.front()) << "the loss did not fall";
  const int64_t model = job["model_id"];

  auto models = client_->Get("/api/models");
  ASSERT_TRUE(models);
  const json list = json::parse(models->body)["models"];
  ASSERT_EQ(list.size(), 1u);
  EXPECT_EQ(list[0]["family"], "pose-ae");
  EXPECT_EQ(list[0]["trained_from"], json::array({take}));
  EXPECT_TRUE(fs::exists(dir_ + "/" + list[0]["file"].get<std::string>()));

  auto map = client_->Get(
      ("/api/models/" + std::to_string(model) + "/latent?take_id=" + std::to_string(take)).c_str());
  ASSERT_TRUE(map);
  ASSERT_EQ(map->status, 200) << map->body;
  const json m = json::parse(map->body);
  EXPECT_EQ(m["poses"], 2000);
  EXPECT_EQ(m["points"].size(), m["t"].size());
  EXPECT_EQ(m["take_path"].size(), 2000u);
  for (const auto& p : m["points"]) {
    ASSERT_LE(std::abs(p[0].get<double>()), 1.0);
    ASSERT_LE(std::abs(p[1].get<double>()), 1.0);
  }
  // ?points= asks for more or fewer poses (the browser's UMAP takes 20,000), spread evenly.
  auto few = client_->Get(("/api/models/" + std::to_string(model) + "/latent?points=50&codes=1").c_str());
  ASSERT_TRUE(few);
  ASSERT_EQ(few->status, 200) << few->body;
  const json f = json::parse(few->body);
  EXPECT_EQ(f["points"].size(), 50u);
  ASSERT_EQ(f["codes"].size(), 50u);
  EXPECT_EQ(f["codes"][0].size(), 8u);
  EXPECT_DOUBLE_EQ(f["t"][25].get<double>(), m["t"][1000].get<double>());  // pose 25 * 2000 / 50
  for (const char* bad : {"1", "50001", "many"}) {
    auto r = client_->Get(("/api/models/" + std::to_string(model) + "/latent?points=" + bad).c_str());
    ASSERT_TRUE(r);
    EXPECT_EQ(r->status, 400);
    EXPECT_EQ(json::parse(r->body)["error"],
              std::string("?points=") + bad + ": expected a number of poses from 2 to 50000");
  }
  // A take id that is not a number is the caller's mistake, not the server's.
  auto bad_id = client_->Get(("/api/models/" + std::to_string(model) + "/latent?take_id=abc").c_str());
  ASSERT_TRUE(bad_id);
  EXPECT_EQ(bad_id->status, 400);
  EXPECT_EQ(json::parse(bad_id->body)["error"], "?take_id=abc: expected a numeric id");

  const json drawn =
      post("/api/latent/decode",
           {{"model_id", model}, {"path", {{-0.5, -0.5}, {0.0, 0.3}, {0.5, -0.2}}}, {"frames", 40}},
           200);
  ASSERT_EQ(drawn["variations"].size(), 1u);
  EXPECT_EQ(drawn["variations"][0]["frames"], 40);
  EXPECT_EQ(drawn["variations"][0]["data"].size(), 40u * 15 * 3);

  // The codes behind the map (for t-SNE / UMAP in the browser), and a path given as codes.
  auto with_codes = client_->Get(
      ("/api/models/" + std::to_string(model) + "/latent?codes=1&take_id=" + std::to_string(take)).c_str());
  ASSERT_TRUE(with_codes && with_codes->status == 200);
  const json mc = json::parse(with_codes->body);
  ASSERT_EQ(mc["codes"].size(), mc["points"].size());
  EXPECT_EQ(mc["codes"][0].size(), 8u);
  EXPECT_EQ(mc["take_codes"].size(), 2000u);
  EXPECT_FALSE(m.contains("codes"));  // not sent unless asked for
  const json lifted = post("/api/latent/decode",
                           {{"model_id", model}, {"codes", {mc["codes"][0], mc["codes"][50], mc["codes"][99]}},
                            {"frames", 30}, {"projection", "umap"}},
                           200);
  EXPECT_EQ(lifted["variations"][0]["frames"], 30);
  EXPECT_EQ(post("/api/latent/decode", {{"model_id", model}, {"codes", {{1, 2}, {3, 4}}}}, 400)["error"],
            "'codes' must be an array of at least two arrays of 8 numbers (the model's latent size)");

  // A piece whose seam walks the AE's latent space: same length as a cross-fade, other poses
  // inside the seam, the same poses outside it.
  const json clips = {{{"take_id", take}, {"out", 100}}, {{"take_id", take}, {"in", 500}, {"out", 600}}};
  const json faded = post("/api/pieces", {{"clips", clips}, {"seams", {{{"frames", 10}}}}}, 201)["piece"];
  const json walked = post("/api/pieces", {{"name", "walked"}, {"clips", clips},
                                           {"seams", {{{"frames", 10}, {"model_id", model}}}}}, 201)["piece"];
  EXPECT_EQ(walked["body"]["seams"][0]["model_id"], model);
  const std::vector<float> f_fade = piece_frames(faded), f_walk = piece_frames(walked);
  ASSERT_EQ(f_fade.size(), size_t(190) * 15 * 3);
  const size_t frame = 15 * 3;
  EXPECT_EQ(std::vector<float>(f_fade.begin(), f_fade.begin() + 90 * frame),
            std::vector<float>(f_walk.begin(), f_walk.begin() + 90 * frame));
  EXPECT_NE(std::vector<float>(f_fade.begin() + 92 * frame, f_fade.begin() + 98 * frame),
            std::vector<float>(f_walk.begin() + 92 * frame, f_walk.begin() + 98 * frame));
  EXPECT_EQ(std::vector<float>(f_fade.begin() + 100 * frame, f_fade.end()),
            std::vector<float>(f_walk.begin() + 100 * frame, f_walk.end()));
  EXPECT_EQ(post("/api/pieces", {{"clips", clips}, {"seams", {{{"frames", 10}, {"model_id", 99}}}}}, 400)["error"],
            "seam 1: model 99 does not exist; a seam is generated by an rnn or seq-vae model or "
            "walks a pose autoencoder's latent space");

  // Two dancers compared: a take with itself aligns on the diagonal at distance 0.
  auto same = client_->Get(("/api/models/" + std::to_string(model) + "/compare?a=" +
                            std::to_string(take) + "&b=" + std::to_string(take)).c_str());
  ASSERT_TRUE(same);
  ASSERT_EQ(same->status, 200) << same->body;
  const json cmp = json::parse(same->body);
  EXPECT_EQ(cmp["pairs"].size(), 2000u);
  EXPECT_EQ(cmp["pairs"][7], json({7, 7}));
  EXPECT_DOUBLE_EQ(cmp["mean_distance"].get<double>(), 0.0);
  EXPECT_EQ(cmp["moments"].size(), 3u);
  EXPECT_EQ(cmp["a"]["path"].size(), 2000u);
  auto half = client_->Get(("/api/models/" + std::to_string(model) + "/compare?a=" + std::to_string(take)).c_str());
  ASSERT_TRUE(half);
  EXPECT_EQ(half->status, 400);
  EXPECT_EQ(json::parse(half->body)["error"], "comparing two dancers needs ?a=TAKE_ID&b=TAKE_ID");

  const json wavy = post(
      "/api/latent/perturb",
      {{"model_id", model}, {"take_id", take}, {"amplitude", 0.5}, {"frequency", 1.0}, {"seed", 3}},
      200);
  EXPECT_EQ(wavy["variations"][0]["frames"], 2000);
  const json kept = post("/api/vary/keep", {{"vid", wavy["variations"][0]["vid"]}}, 201);
  EXPECT_EQ(kept["take"]["kind"], "generated");
  EXPECT_EQ(kept["take"]["parent_id"], take);
  EXPECT_EQ(kept["take"]["model_id"], model);
  EXPECT_EQ(kept["take"]["seed"], 3);

  // The wrong family for the route is a 400 naming both.
  const json wrong = post("/api/vary", {{"model_id", model}, {"take_id", take}}, 400);
  EXPECT_EQ(wrong["error"], "/api/vary needs a seq-vae model; model " + std::to_string(model) +
                                " (poses) is pose-ae");
}

TEST_F(StudioMl, SequenceVaeVariesAPhraseAndSamples) {
  CHOREO_REQUIRE_SHARED_DATA();
  const int64_t take = import_mariel();
  std::vector<double> losses;
  const json job = train({{"take_ids", {take}},
                          {"family", "seq-vae"},
                          {"preset", "quick"},
                          {"settings",
                           {{"steps", 12},
                            {"seq-len", 16},
                            {"layers", 1},
                            {"hidden", 16},
                            {"dense", 16},
                            {"latent", 8},
                            {"batch", 8},
                            {"stride", 32},
                            {"checkpoint-every", 6}}}},
                         &losses);
  ASSERT_EQ(job["status"], "finished") << job.dump();
  const int64_t model = job["model_id"];
  const json v = post(
      "/api/vary",
      {{"model_id", model}, {"take_id", take}, {"sigma", 2.0}, {"count", 3}, {"start", 100}}, 200);
  ASSERT_EQ(v["variations"].size(), 3u);
  EXPECT_EQ(v["start"], 100);
  for (const auto& x : v["variations"]) {
    EXPECT_EQ(x["frames"], 16);
    EXPECT_EQ(x["data"].size(), 16u * 15 * 3);
  }
  EXPECT_NE(v["variations"][0]["data"], v["variations"][1]["data"])
      << "variations with different seeds are equal";
  const json s = post("/api/sample", {{"model_id", model}, {"count", 2}, {"seed", 5}}, 200);
  EXPECT_EQ(s["variations"].size(), 2u);
  EXPECT_EQ(s["variations"][0]["frames"], 140);  // 4 s at the paper's 35 fps: chained phrases
  const json longer = post("/api/sample", {{"model_id", model}, {"count", 1}, {"seed", 5}, {"seconds", 2}}, 200);
  EXPECT_EQ(longer["variations"][0]["frames"], 70);
  const json none = post("/api/sample", {{"model_id", model}, {"seconds", 0}}, 400);
  EXPECT_NE(none["error"].get<std::string>().find("'seconds' gives 0 frames"), std::string::npos) << none.dump();
  // σ's one range (generate/sampling_controls.h), in the words the CLI and OSC use too.
  const json bad = post("/api/vary", {{"model_id", model}, {"take_id", take}, {"sigma", -1}}, 400);
  EXPECT_EQ(bad["error"], "sigma must be in [0, 100], got -1");
  EXPECT_EQ(post("/api/sample", {{"model_id", model}, {"sigma", 101}}, 400)["error"],
            "sigma must be in [0, 100], got 101");
  // The settings stored with a made take say what made it in the one vocabulary.
  const json kept =
      post("/api/vary", {{"model_id", model}, {"take_id", take}, {"sigma", 0.5}}, 200);
  ASSERT_FALSE(kept["variations"].empty()) << kept.dump();
  EXPECT_EQ(kept["variations"][0]["settings"]["kind"], "vary");
  EXPECT_EQ(kept["variations"][0]["settings"]["sigma"], 0.5);

  // A seam generated by the VAE (fill_motion): the same length as a cross-fade and exactly the
  // same frames outside the seam; inside it, frames the model made.
  const json clips = {{{"take_id", take}, {"out", 100}}, {{"take_id", take}, {"in", 500}, {"out", 600}}};
  const json faded = post("/api/pieces", {{"clips", clips}, {"seams", {{{"frames", 10}}}}}, 201)["piece"];
  const json made = post("/api/pieces", {{"name", "made"}, {"clips", clips},
                                         {"seams", {{{"frames", 10}, {"model_id", model}}}}}, 201)["piece"];
  EXPECT_EQ(made["body"]["seams"][0]["model_id"], model);
  const std::vector<float> f_fade = piece_frames(faded), f_made = piece_frames(made);
  const size_t frame = 15 * 3;
  ASSERT_EQ(f_fade.size(), size_t(190) * frame);
  ASSERT_EQ(f_made.size(), f_fade.size());
  EXPECT_EQ(std::vector<float>(f_fade.begin(), f_fade.begin() + 90 * frame),
            std::vector<float>(f_made.begin(), f_made.begin() + 90 * frame));
  EXPECT_NE(std::vector<float>(f_fade.begin() + 93 * frame, f_fade.begin() + 97 * frame),
            std::vector<float>(f_made.begin() + 93 * frame, f_made.begin() + 97 * frame));
  EXPECT_EQ(std::vector<float>(f_fade.begin() + 100 * frame, f_fade.end()),
            std::vector<float>(f_made.begin() + 100 * frame, f_made.end()));
  for (float v : f_made) ASSERT_TRUE(std::isfinite(v));
  // Composed twice, the same frames: the seam's seed (0 when absent) fixes them.
  EXPECT_EQ(piece_frames(made), f_made);
  // A piece shorter than the VAE's phrase is still generated (the VAE pads what it reads).
  const json tiny = post("/api/pieces", {{"clips", {{{"take_id", take}, {"out", 8}}, {{"take_id", take}, {"out", 6}}}},
                                         {"seams", {{{"frames", 2}, {"model_id", model}}}}}, 201)["piece"];
  EXPECT_EQ(piece_frames(tiny).size(), size_t(12) * frame);
}

TEST_F(StudioMl, RnnContinuesATakeIntoANewCataloguedTake) {
  CHOREO_REQUIRE_SHARED_DATA();
  const int64_t take = import_mariel();
  const int64_t model = train_tiny_rnn(take);
  ASSERT_GT(model, 0);
  const json g = post("/api/generate",
                      {{"model_id", model},
                       {"take_id", take},
                       {"seed_frames", 50},
                       {"frames", 30},
                       {"temperature", 0.5},
                       {"seed", 1}},
                      201);
  EXPECT_EQ(g["take"]["frames"], 30);
  EXPECT_EQ(g["take"]["kind"], "generated");
  EXPECT_EQ(g["take"]["parent_id"], take);
  EXPECT_EQ(g["take"]["name"], "mariel-continued");
  EXPECT_EQ(g["take"]["settings"]["kind"], "continue");
  EXPECT_EQ(g["take"]["settings"]["temperature"], 0.5);
  EXPECT_EQ(post("/api/generate", {{"model_id", model}, {"frames", 5}, {"temperature", 101}},
                 400)["error"],
            "temperature must be in [0, 100], got 101");
  EXPECT_EQ(ws_->list_takes().size(), 2u);
  // From scratch (no take): the model dances from its own seed frames.
  const json scratch = post("/api/generate", {{"model_id", model}, {"frames", 20}, {"seed", 2}}, 201);
  EXPECT_EQ(scratch["take"]["frames"], 20);
  EXPECT_TRUE(scratch["take"]["parent_id"].is_null());
  EXPECT_EQ(scratch["take"]["model_id"], model);
  EXPECT_TRUE(ws_->check().ok());
}

TEST_F(StudioMl, BadTrainRequestsGet400AndUnknownJobs404) {
  const json none = post("/api/train", {{"take_ids", json::array()}}, 400);
  EXPECT_EQ(none["error"], "'take_ids' must be a non-empty array of take ids");
  const json unknown = post("/api/train", {{"take_ids", {42}}, {"family", "pose-ae"}}, 404);
  EXPECT_EQ(unknown["error"], "no take with id 42");
  auto events = client_->Get("/api/jobs/7/events");
  ASSERT_TRUE(events);
  EXPECT_EQ(events->status, 404);
  const json no_model = post("/api/generate", {{"model_id", 9}}, 404);
  EXPECT_EQ(no_model["error"], "no model with id 9");
}

// /api/live/start checks its address and layout before a model loads: a 400 naming it.
TEST_F(StudioMl, LiveStartNamesABadAddressOrLayoutBeforeAModelLoads) {
  EXPECT_EQ(post("/api/live/start", {{"model_id", 1}}, 400)["error"],
            "'to' is required: where to send, HOST:PORT");
  EXPECT_EQ(post("/api/live/start", {{"model_id", 1}, {"to", "nocolon"}}, 400)["error"],
            "to 'nocolon': expected HOST:PORT, e.g. 127.0.0.1:9000");
  EXPECT_EQ(post("/api/live/start", {{"model_id", 1}, {"to", "127.0.0.1:70000"}}, 400)["error"],
            "to '127.0.0.1:70000': expected HOST:PORT, e.g. 127.0.0.1:9000 with a port in 1..65535");
  EXPECT_EQ(post("/api/live/start", {{"model_id", 1}, {"to", "127.0.0.1:9000"}, {"layout", "bvh"}},
                 400)["error"],
            "layout 'bvh': expected aitoolbox, vmc or ram");
  EXPECT_EQ(post("/api/live/start", {{"model_id", 1}, {"to", "127.0.0.1:9000"}, {"sigma", -1}},
                 400)["error"],
            "sigma must be in [0, 100], got -1");
  post("/api/live/start", {{"model_id", 99}, {"to", "127.0.0.1:9000"}}, 404);
  EXPECT_EQ(post("/api/live/controls", {{"sigma", 1.0}}, 409)["error"],
            "no live stream is running: start one first");
  auto res = client_->Get("/api/live");
  ASSERT_TRUE(res && res->status == 200);
  EXPECT_EQ(json::parse(res->body)["running"], false);
}

// The Live panel's stream (/api/live) with a model trained here, to a receiver in the test.
TEST_F(StudioMl, ALiveStreamRunsTakesSigmaAndTemperatureAndStops) {
  CHOREO_REQUIRE_SHARED_DATA();
  const int64_t model = train_tiny_rnn(import_mariel());
  ASSERT_GT(model, 0);

  test::OscCollector receiver;
  const json started =
      post("/api/live/start", {{"model_id", model}, {"to", receiver.address()}, {"fps", 60}}, 201);
  EXPECT_EQ(started["running"], true);
  EXPECT_EQ(started["layout"], "aitoolbox");
  EXPECT_EQ(started["to"], receiver.address());
  ASSERT_GE(receiver.wait_for(5).size(), 5u);

  const json moved = post("/api/live/controls", {{"sigma", 2.0}, {"temperature", 0.5}}, 200);
  EXPECT_FLOAT_EQ(moved["sigma"].get<float>(), 2.0f);
  EXPECT_FLOAT_EQ(moved["temperature"].get<float>(), 0.5f);
  EXPECT_EQ(post("/api/live/controls", {{"temperature", 101}}, 400)["error"],
            "temperature must be in [0, 100], got 101");
  const size_t before = receiver.count();
  EXPECT_GT(receiver.wait_for(before + 5).size(), before);
  auto res = client_->Get("/api/live");
  ASSERT_TRUE(res && res->status == 200);
  const json s = json::parse(res->body);
  EXPECT_GT(s["frames_sent"].get<int64_t>(), 5);
  EXPECT_TRUE(s["dropped"].is_number());
  EXPECT_EQ(s["last_error"], "");

  EXPECT_EQ(post("/api/live/stop", json::object(), 200)["stopped"], true);
  res = client_->Get("/api/live");
  ASSERT_TRUE(res);
  EXPECT_EQ(json::parse(res->body)["running"], false);
}

}  // namespace
}  // namespace choreo
