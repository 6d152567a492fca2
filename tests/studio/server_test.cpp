// The studio's HTTP API against a real server on an ephemeral port, with real takes.
#include "studio/server.h"

#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <thread>

#include "motion/atomic_file.h"
#include "motion/bvh.h"
#include "motion/error.h"
#include "motion/io.h"
#include "motion/json_io.h"
#include "studio/http.h"
#include "studio/take_io.h"
#include "studio_fixture.h"
#include "test_support.h"

namespace choreo {
namespace {
namespace fs = std::filesystem;
using nlohmann::json;

class StudioApi : public test::StudioServerTest {
 protected:
  void start(StudioOptions options = {}) { start_server(options, "", /*read_timeout_s=*/60); }

  json import_file(const std::string& relative) {
    const std::string path = test::shared_file(relative);
    const std::string bytes = read_file(path);
    const std::string name = fs::path(path).filename().string();
    auto res =
        client_->Post(("/api/import?name=" + name).c_str(), bytes, "application/octet-stream");
    EXPECT_TRUE(res);
    if (!res) return {};
    EXPECT_EQ(res->status, 201) << res->body;
    return json::parse(res->body)["take"];
  }

  static json body(const httplib::Result& res) { return json::parse(res->body); }

};

TEST_F(StudioApi, HealthAndSetupPage) {
  start();
  auto res = client_->Get("/health");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(body(res)["status"], "ok");
  auto page = client_->Get("/");
  ASSERT_TRUE(page);
  EXPECT_EQ(page->status, 200);
  EXPECT_NE(page->body.find("npm ci --prefix web"), std::string::npos);
}

// The Train panel's family menu comes from the descriptors, in their order.
TEST_F(StudioApi, ListsTheModelFamiliesFromTheirDescriptors) {
  start();
  auto res = client_->Get("/api/families");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200);
  const json list = body(res);
  ASSERT_EQ(list.size(), 3u);
  EXPECT_EQ(list[0]["name"], "rnn");
  EXPECT_EQ(list[1]["name"], "pose-ae");
  EXPECT_EQ(list[1]["title"], "pose autoencoder");
  EXPECT_EQ(list[2]["name"], "seq-vae");
  for (const json& f : list) EXPECT_FALSE(f["summary"].get<std::string>().empty()) << f.dump();
}

// The studio runs on loopback: a compressed reply only costs time (cpp-httplib would use
// Brotli at its slowest quality, 160 ms for one variation's frames).
TEST_F(StudioApi, RepliesAreNotCompressedEvenWhenTheBrowserOffersBrotli) {
  start();
  auto res = client_->Get("/api/takes", {{"Accept-Encoding", "gzip, deflate, br"}});
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 200);
  EXPECT_EQ(res->get_header_value("Content-Encoding"), "");
  EXPECT_EQ(res->get_header_value("Content-Type"), "application/json; charset=utf-8");
  EXPECT_EQ(body(res)["takes"], json::array());
}

TEST_F(StudioApi, ImportsABvhListsItAndServesItsFrames) {
  CHOREO_REQUIRE_SHARED_DATA();
  start();
  const json take = import_file("cmu/60_10_scaled.bvh");
  EXPECT_EQ(take["name"], "60_10_scaled");
  EXPECT_EQ(take["format"], "bvh");
  EXPECT_EQ(take["frames"], 1197);
  EXPECT_EQ(take["points"], 43);
  const int64_t id = take["id"];

  auto list = client_->Get("/api/takes");
  ASSERT_TRUE(list);
  ASSERT_EQ(body(list)["takes"].size(), 1u);
  EXPECT_EQ(body(list)["takes"][0]["id"], id);

  auto meta = client_->Get(("/api/takes/" + std::to_string(id)).c_str());
  ASSERT_TRUE(meta);
  ASSERT_EQ(meta->status, 200);
  const json m = body(meta);
  EXPECT_EQ(m["names"].size(), 43u);
  EXPECT_FALSE(m["edges"].empty());
  EXPECT_FLOAT_EQ(m["fps"].get<float>(), 120.0f);
  EXPECT_EQ(m["up"], "y");
  EXPECT_EQ(m["parents"].size(), 43u);

  auto frames = client_->Get(("/api/takes/" + std::to_string(id) + "/frames").c_str());
  ASSERT_TRUE(frames);
  EXPECT_EQ(frames->status, 200);
  EXPECT_EQ(frames->get_header_value("Content-Type"), "application/octet-stream");
  EXPECT_EQ(frames->get_header_value("X-Frames"), "1197");
  EXPECT_EQ(frames->get_header_value("X-Points"), "43");
  ASSERT_EQ(frames->body.size(), size_t(1197) * 43 * 3 * 4);
  // The bytes are the reader's positions: compare one sample with reading the file directly.
  const Motion direct = read_motion(test::shared_file("cmu/60_10_scaled.bvh"));
  float sample[3];
  std::memcpy(sample, frames->body.data() + (size_t(600) * 43 + 7) * 12, 12);
  EXPECT_FLOAT_EQ(sample[0], direct.at(600, 7)[0]);
  EXPECT_FLOAT_EQ(sample[1], direct.at(600, 7)[1]);
  EXPECT_FLOAT_EQ(sample[2], direct.at(600, 7)[2]);

  // A take with its own skeleton exports as BVH that reads back with the same frames.
  auto bvh = client_->Get(("/api/takes/" + std::to_string(id) + "/export?format=bvh").c_str());
  ASSERT_TRUE(bvh);
  ASSERT_EQ(bvh->status, 200) << bvh->body;
  const Motion back = parse_bvh(bvh->body, "exported.bvh");
  EXPECT_EQ(back.frames, 1197);
  EXPECT_EQ(back.points, 43);
  EXPECT_TRUE(fs::is_empty(dir_ + "/tmp")) << "the export left a file behind";
}

TEST_F(StudioApi, ImportsAC3dByMultipartWithGapsAsNaN) {
  CHOREO_REQUIRE_SHARED_DATA();
  start();
  httplib::MultipartFormDataItems items = {{"file",
                                            read_file(test::shared_file("c3d-org/pc_real.c3d")),
                                            "pc_real.c3d", "application/octet-stream"}};
  auto res = client_->Post("/api/import", items);
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 201) << res->body;
  const json take = body(res)["take"];
  EXPECT_EQ(take["frames"], 89);
  EXPECT_EQ(take["points"], 36);
  EXPECT_EQ(take["format"], "c3d");
  auto frames =
      client_->Get(("/api/takes/" + std::to_string(take["id"].get<int64_t>()) + "/frames").c_str());
  ASSERT_TRUE(frames);
  ASSERT_EQ(frames->body.size(), size_t(89) * 36 * 12);
  size_t nans = 0;
  for (size_t i = 0; i < frames->body.size() / 4; ++i) {
    float v;
    std::memcpy(&v, frames->body.data() + i * 4, 4);
    if (std::isnan(v)) ++nans;
  }
  EXPECT_EQ(nans, size_t(228) * 3);  // the 228 invalid samples the data README lists
}

TEST_F(StudioApi, ExportsABvhTakeAsGlbOnItsOwnSkeletonOrARig) {
  CHOREO_REQUIRE_SHARED_DATA();
  start();
  const json take = import_file("cmu/60_10_scaled.bvh");
  const std::string base = "/api/takes/" + std::to_string(take["id"].get<int64_t>()) + "/export?format=glb";
  for (const std::string rig : {"", "&rig=mixamo"}) {
    auto res = client_->Get((base + rig).c_str());
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << rig << ": " << res->body;
    EXPECT_EQ(res->get_header_value("Content-Type"), "model/gltf-binary");
    ASSERT_GE(res->body.size(), 20u);
    EXPECT_EQ(res->body.substr(0, 4), "glTF");
    // The JSON chunk names the rig's bones with a rig, the capture's without.
    const bool mixamo = res->body.find("mixamorig:Hips") != std::string::npos;
    EXPECT_EQ(mixamo, !rig.empty()) << rig;
  }
  auto bad = client_->Get((base + "&rig=robot").c_str());
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400) << bad->body;
  EXPECT_EQ(body(bad)["error"], "unknown rig 'robot'; expected source, mixamo, vrm or ue5");
}

TEST_F(StudioApi, ExportsEveryFormatThatReadsBack) {
  CHOREO_REQUIRE_SHARED_DATA();
  start();
  const json take = import_file("c3d-org/pc_real.c3d");
  const std::string base = "/api/takes/" + std::to_string(take["id"].get<int64_t>()) + "/export";
  for (const std::string format : {"npy", "json", "c3d", "csv"}) {
    auto res = client_->Get((base + "?format=" + format).c_str());
    ASSERT_TRUE(res);
    ASSERT_EQ(res->status, 200) << format << ": " << res->body;
    EXPECT_EQ(res->get_header_value("Content-Disposition"),
              "attachment; filename=\"pc_real." + format + "\"");
    const Motion back = studio::decode_motion(res->body, "pc_real." + format, {});
    EXPECT_EQ(back.frames, 89) << format;
    EXPECT_EQ(back.points, 36) << format;
  }
  // C3D markers of a gait trial: BVH needs a skeleton fitted to known markers, or says why not.
  auto bvh = client_->Get((base + "?format=bvh").c_str());
  ASSERT_TRUE(bvh);
  EXPECT_TRUE(bvh->status == 200 || bvh->status == 422) << bvh->status << " " << bvh->body;
  if (bvh->status == 422) {
    EXPECT_NE(body(bvh)["error"].get<std::string>().find("pc_real"), std::string::npos)
        << bvh->body;
  }
  auto bad = client_->Get((base + "?format=gif").c_str());
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(body(bad)["error"], "export format 'gif': expected " + format_names(FormatUse::Write));
}

// The page's import and export menus are built from this reply: the format table, row by row.
TEST_F(StudioApi, FormatsAreTheTable) {
  start();
  auto res = client_->Get("/api/formats");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 200) << res->body;
  const json list = body(res)["formats"];
  ASSERT_EQ(list.size(), formats().size());
  for (size_t i = 0; i < list.size(); ++i) {
    const FormatInfo& f = formats()[i];
    SCOPED_TRACE(f.name);
    EXPECT_EQ(list[i]["name"], f.name);
    EXPECT_EQ(list[i]["extension"], f.extension);
    EXPECT_EQ(list[i]["label"], f.label);
    EXPECT_EQ(list[i]["content_type"], f.content_type);
    EXPECT_EQ(list[i]["description"], f.description);
    EXPECT_EQ(list[i]["read"], f.readable());
    EXPECT_EQ(list[i]["write"], f.writable());
    EXPECT_EQ(list[i]["fitted"], f.fitted);
  }
  EXPECT_EQ(list[0]["name"], "bvh");
  EXPECT_EQ(list[1]["name"], "glb");
  EXPECT_EQ(list[1]["read"], false);
}

TEST_F(StudioApi, PatchChangesNameNotesAndFavouriteAndRejectsTheRest) {
  CHOREO_REQUIRE_SHARED_DATA();
  start();
  const int64_t a = import_file("c3d-org/pc_real.c3d")["id"];
  const int64_t b = import_file("c3d-org/sgi_real.c3d")["id"];
  const std::string path = "/api/takes/" + std::to_string(b);
  auto ok =
      client_->Patch(path.c_str(), R"({"name": "gait", "notes": "heel strike", "favourite": true})",
                     "application/json");
  ASSERT_TRUE(ok);
  ASSERT_EQ(ok->status, 200) << ok->body;
  EXPECT_EQ(body(ok)["take"]["name"], "gait");
  EXPECT_EQ(body(ok)["take"]["notes"], "heel strike");
  EXPECT_EQ(body(ok)["take"]["favourite"], true);

  auto clash = client_->Patch(path.c_str(), R"({"name": "pc_real"})", "application/json");
  ASSERT_TRUE(clash);
  EXPECT_EQ(clash->status, 409);
  EXPECT_EQ(body(clash)["error"],
            "a take named 'pc_real' already exists (id " + std::to_string(a) + ")");

  auto unknown = client_->Patch(path.c_str(), R"({"frames": 3})", "application/json");
  ASSERT_TRUE(unknown);
  EXPECT_EQ(unknown->status, 400);
  EXPECT_EQ(body(unknown)["error"],
            "unknown field 'frames'; a take's name, notes and favourite can change");

  auto wrong_type = client_->Patch(path.c_str(), R"({"favourite": "yes"})", "application/json");
  ASSERT_TRUE(wrong_type);
  EXPECT_EQ(wrong_type->status, 400);
  EXPECT_EQ(body(wrong_type)["error"], "'favourite' must be true or false");

  auto malformed = client_->Patch(path.c_str(), R"({"name": )", "application/json");
  ASSERT_TRUE(malformed);
  EXPECT_EQ(malformed->status, 400);
  EXPECT_EQ(body(malformed)["error"], path + ": body is not valid JSON");

  // The server keeps serving after the errors.
  auto health = client_->Get("/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

TEST_F(StudioApi, DeleteIsExplicitAndThenTheTakeIsGone) {
  CHOREO_REQUIRE_SHARED_DATA();
  start();
  const json take = import_file("c3d-org/dec_int.c3d");
  const std::string path = "/api/takes/" + std::to_string(take["id"].get<int64_t>());
  ASSERT_TRUE(fs::exists(dir_ + "/" + take["file"].get<std::string>()));
  auto del = client_->Delete(path.c_str());
  ASSERT_TRUE(del);
  EXPECT_EQ(del->status, 200);
  EXPECT_FALSE(fs::exists(dir_ + "/" + take["file"].get<std::string>()));
  auto get = client_->Get(path.c_str());
  ASSERT_TRUE(get);
  EXPECT_EQ(get->status, 404);
  EXPECT_EQ(body(get)["error"], "no take with id " + std::to_string(take["id"].get<int64_t>()));
  auto again = client_->Delete(path.c_str());
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 404);
}

TEST_F(StudioApi, ABadFileGets400WithTheReadersMessage) {
  start();
  const std::string bytes = "HIERARCHY\nROOT Hips\n{\n  OFFSET 0 0\n";
  std::string expected;
  try {
    parse_bvh(bytes, "broken.bvh");
  } catch (const Error& e) {
    expected = e.what();
  }
  ASSERT_FALSE(expected.empty());
  auto res = client_->Post("/api/import?name=broken.bvh", bytes, "application/octet-stream");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 400);
  EXPECT_EQ(body(res)["error"], expected);
  EXPECT_EQ(expected.rfind("broken.bvh:", 0), 0u) << expected;

  auto ext = client_->Post("/api/import?name=notes.txt", "hello", "text/plain");
  ASSERT_TRUE(ext);
  EXPECT_EQ(ext->status, 400);
  EXPECT_EQ(body(ext)["error"],
            "notes.txt: unknown file type '.txt', expected .bvh, .c3d, .npy, .json or .csv");

  auto no_name = client_->Post("/api/import", "hello", "application/octet-stream");
  ASSERT_TRUE(no_name);
  EXPECT_EQ(no_name->status, 400);
  EXPECT_EQ(body(no_name)["error"],
            "raw upload needs ?name=FILE.ext (the extension picks the reader)");
  EXPECT_TRUE(ws_->list_takes().empty());
}

TEST_F(StudioApi, UploadNamesCannotEscapeTheWorkspace) {
  start();
  Motion m(4, 2, 30.0f);
  const std::string bytes = encode_json(m);
  auto res = client_->Post("/api/import?name=../../escape.json", bytes, "application/json");
  ASSERT_TRUE(res);
  ASSERT_EQ(res->status, 201) << res->body;
  const json take = body(res)["take"];
  EXPECT_EQ(take["source"], "escape.json");
  EXPECT_EQ(take["file"].get<std::string>().rfind("takes/", 0), 0u);
  EXPECT_FALSE(fs::exists(fs::path(dir_).parent_path() / "escape.json"));
  EXPECT_FALSE(fs::exists(fs::path(dir_).parent_path().parent_path() / "escape.json"));
}

TEST_F(StudioApi, UnknownRoutesAndIdsGetJsonErrors) {
  start();
  auto route = client_->Get("/api/nothing-here");
  ASSERT_TRUE(route);
  EXPECT_EQ(route->status, 404);
  EXPECT_EQ(body(route)["error"], "no such route: GET /api/nothing-here");
  auto id = client_->Get("/api/takes/abc");
  ASSERT_TRUE(id);
  EXPECT_EQ(id->status, 400);
  EXPECT_EQ(body(id)["error"], "/api/takes/abc: 'abc' is not an id");
  auto missing = client_->Get("/api/takes/99/frames");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
}

TEST_F(StudioApi, UploadsOverTheLimitGet413) {
  StudioOptions options;
  options.max_upload_bytes = 1000;
  start(options);
  auto res = client_->Post("/api/import?name=big.json", std::string(5000, ' '), "application/json");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  auto health = client_->Get("/health");
  ASSERT_TRUE(health);
  EXPECT_EQ(health->status, 200);
}

// curl --data-binary @take.bvh without -H sends application/x-www-form-urlencoded, which the
// HTTP library refuses past a few KiB: the answer says how to send the file, not that 0.8 MB is
// more than 256 MiB.
TEST_F(StudioApi, AFormEncodedUploadIsRefusedWithHowToSendIt) {
  CHOREO_REQUIRE_SHARED_DATA();
  start();
  const std::string bytes = read_file(test::shared_file("cmu/60_10_scaled.bvh"));
  auto res = client_->Post("/api/import?name=60_10_scaled.bvh", bytes, "application/x-www-form-urlencoded");
  ASSERT_TRUE(res);
  EXPECT_EQ(res->status, 413);
  EXPECT_NE(res->body.find("-H 'Content-Type: application/octet-stream'"), std::string::npos) << res->body;
  EXPECT_EQ(res->body.find("256 MiB"), std::string::npos) << res->body;
  auto raw = client_->Post("/api/import?name=60_10_scaled.bvh", bytes, "application/octet-stream");
  ASSERT_TRUE(raw);
  EXPECT_EQ(raw->status, 201) << raw->body;
}

TEST_F(StudioApi, ATokenIsRequiredWhenOneIsSet) {
  StudioOptions options;
  options.token = "s3cret";
  start(options);
  auto none = client_->Get("/api/takes");
  ASSERT_TRUE(none);
  EXPECT_EQ(none->status, 401);
  EXPECT_TRUE(body(none)["error"].get<std::string>().rfind("access token required", 0) == 0);
  auto wrong = client_->Get("/api/takes", {{"Authorization", "Bearer nope"}});
  ASSERT_TRUE(wrong);
  EXPECT_EQ(wrong->status, 401);
  auto header = client_->Get("/api/takes", {{"Authorization", "Bearer s3cret"}});
  ASSERT_TRUE(header);
  EXPECT_EQ(header->status, 200);
  auto query = client_->Get("/api/takes?token=s3cret");
  ASSERT_TRUE(query);
  EXPECT_EQ(query->status, 200);
  EXPECT_EQ(server_->url(), "http://127.0.0.1:" + std::to_string(port_) + "/?token=s3cret");
}

TEST(StudioAuth, NonLoopbackHostsNeedAToken) {
  EXPECT_TRUE(is_loopback_host("127.0.0.1"));
  EXPECT_TRUE(is_loopback_host("127.1.2.3"));
  EXPECT_TRUE(is_loopback_host("localhost"));
  EXPECT_TRUE(is_loopback_host("::1"));
  EXPECT_FALSE(is_loopback_host("0.0.0.0"));
  EXPECT_FALSE(is_loopback_host("192.168.1.4"));
  EXPECT_FALSE(is_loopback_host("127.0.0.1.evil.example"));

  EXPECT_TRUE(request_authorized("", "", ""));
  EXPECT_TRUE(request_authorized("t0k", "Bearer t0k", ""));
  EXPECT_TRUE(request_authorized("t0k", "", "t0k"));
  EXPECT_FALSE(request_authorized("t0k", "Bearer t0", ""));
  EXPECT_FALSE(request_authorized("t0k", "t0k", ""));
  EXPECT_FALSE(request_authorized("t0k", "", ""));
  EXPECT_EQ(random_token().size(), 32u);
  EXPECT_NE(random_token(), random_token());

  auto ws = Workspace::open(test::scratch_dir("auth"));
  StudioOptions options;
  options.host = "0.0.0.0";
  try {
    StudioServer server(*ws, options);
    ADD_FAILURE() << "a non-loopback host without a token was accepted";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(),
                 "host 0.0.0.0 is not loopback: an access token is required (the CLI makes one)");
  }
}

TEST(StudioCli, CheckReportsADanglingRow) {
  const std::string dir = test::scratch_dir("cli-check") + "/ws";
  {
    auto ws = Workspace::open(dir);
    NewTake info;
    info.name = "gone";
    const TakeRecord t = ws->add_take(Motion(3, 2, 30.0f), info);
    fs::remove(dir + "/" + t.file);
  }
  const auto result = test::run_choreo("studio --check --workspace '" + dir + "'");
  EXPECT_EQ(result.exit_code, 2) << result.output;
  EXPECT_NE(result.output.find("take 1 (gone): file takes/gone.json is missing"), std::string::npos)
      << result.output;
  EXPECT_NE(result.output.find("1 problem found"), std::string::npos) << result.output;
}

}  // namespace
}  // namespace choreo
