// /api/pieces, the timeline's routes: pieces built from synthetic takes, their versions (undo
// and redo survive a restart of the server), the composed frames and exports, and every bad
// body refused with a 400 that says what was expected.
#include <cstring>
#include <nlohmann/json.hpp>

#include "motion/formats.h"
#include "motion/json_io.h"
#include "motion/npy.h"
#include "studio/http.h"
#include "studio_fixture.h"

namespace choreo {
namespace {
using nlohmann::json;

// Two points (a stick) walking along +x, `frames` long.
Motion walk(int frames) {
  Motion m(frames, 2, 30.0f);
  m.names = {"a", "b"};
  m.edges = {{{0}, {1}}};
  for (int f = 0; f < frames; ++f) {
    m.at(f, 0)[0] = m.at(f, 1)[0] = 0.01f * f;
    m.at(f, 0)[1] = 1.0f;
    m.at(f, 1)[1] = 1.5f;
  }
  return m;
}

class StudioPieces : public test::StudioServerTest {
 protected:
  void SetUp() override { start_server(StudioOptions{}, "pieces-", /*read_timeout_s=*/60); }

  int64_t add_take(int frames, const std::string& name) {
    auto res = client_->Post(("/api/import?name=" + name + ".json").c_str(),
                             encode_json(walk(frames)), "application/json");
    EXPECT_TRUE(res && res->status == 201) << (res ? res->body : "no reply");
    return json::parse(res->body)["take"]["id"];
  }

  json send(const char* method, const std::string& path, const json& body, int expect_status) {
    httplib::Result res = std::string(method) == "PUT"
                              ? client_->Put(path.c_str(), body.dump(), "application/json")
                              : client_->Post(path.c_str(), body.dump(), "application/json");
    EXPECT_TRUE(res) << path;
    if (!res) return {};
    EXPECT_EQ(res->status, expect_status) << method << " " << path << ": " << res->body;
    return json::parse(res->body);
  }
  json get(const std::string& path, int expect_status = 200) {
    auto res = client_->Get(path.c_str());
    EXPECT_TRUE(res) << path;
    if (!res) return {};
    EXPECT_EQ(res->status, expect_status) << path << ": " << res->body;
    return json::parse(res->body);
  }

  // Three clips: 100 frames, frames [20, 80) of a 90-frame take, 50 frames.
  json three_clips(int64_t a, int64_t b, int seam1 = 10, int seam2 = 5) {
    return {{"name", "duet"},
            {"clips",
             {{{"take_id", a}}, {{"take_id", b}, {"in", 20}, {"out", 80}}, {{"take_id", a}, {"out", 50}}}},
            {"seams", {{{"frames", seam1}}, {{"frames", seam2}}}}};
  }
};

TEST_F(StudioPieces, APieceIsLaidOutComposedAndExported) {
  const int64_t a = add_take(100, "a"), b = add_take(90, "b");
  const json piece = send("POST", "/api/pieces", three_clips(a, b), 201)["piece"];
  EXPECT_EQ(piece["name"], "duet");
  EXPECT_EQ(piece["version"], 1);
  EXPECT_EQ(piece["layout"]["starts"], json({0, 90, 145}));
  EXPECT_EQ(piece["layout"]["frames"], 195);  // 100 + 60 + 50 - 10 - 5
  EXPECT_EQ(piece["body"]["clips"][0]["out"], 100);  // a whole take when out is not given

  const std::string id = std::to_string(piece["id"].get<int64_t>());
  auto frames = client_->Get(("/api/pieces/" + id + "/frames").c_str());
  ASSERT_TRUE(frames);
  ASSERT_EQ(frames->status, 200) << frames->body;
  EXPECT_EQ(frames->get_header_value("X-Frames"), "195");
  EXPECT_EQ(frames->body.size(), size_t(195) * 2 * 3 * 4);
  const json meta = get("/api/pieces/" + id + "/meta");
  EXPECT_EQ(meta["frames"], 195);
  EXPECT_EQ(meta["names"], json({"a", "b"}));

  auto npy = client_->Get(("/api/pieces/" + id + "/export?format=npy").c_str());
  ASSERT_TRUE(npy);
  ASSERT_EQ(npy->status, 200);
  EXPECT_EQ(npy->body.substr(0, 6), "\x93NUMPY");
  EXPECT_EQ(parse_npy(npy->body, "piece.npy").frames, 195);
  auto bad = client_->Get(("/api/pieces/" + id + "/export?format=gif").c_str());
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_NE(bad->body.find("expected " + format_names(FormatUse::Write) + " (or html for a piece)"),
            std::string::npos)
      << bad->body;

  const json take = send("POST", "/api/pieces/" + id + "/take", json::object(), 201)["take"];
  EXPECT_EQ(take["frames"], 195);
  EXPECT_EQ(take["settings"]["kind"], "piece");
}

TEST_F(StudioPieces, EveryEditIsAVersionAndUndoSurvivesARestart) {
  const int64_t a = add_take(100, "a"), b = add_take(90, "b");
  const json created = send("POST", "/api/pieces", three_clips(a, b), 201)["piece"];
  const std::string path = "/api/pieces/" + std::to_string(created["id"].get<int64_t>());
  json edited = three_clips(a, b, /*seam1=*/20);
  EXPECT_EQ(send("PUT", path, edited, 200)["piece"]["version"], 2);
  edited["clips"].erase(2);
  edited["seams"].erase(1);
  const json v3 = send("PUT", path, edited, 200)["piece"];
  EXPECT_EQ(v3["version"], 3);
  EXPECT_EQ(v3["layout"]["frames"], 140);  // 100 + 60 - 20
  EXPECT_EQ(send("POST", path + "/undo", json::object(), 200)["piece"]["version"], 2);

  // A new server on the same workspace (a reload, a restart) shows version 2, redo still there.
  restart_server(StudioOptions{}, /*read_timeout_s=*/60);
  const json again = get(path)["piece"];
  EXPECT_EQ(again["version"], 2);
  EXPECT_EQ(again["latest"], 3);
  EXPECT_EQ(again["can_redo"], true);
  EXPECT_EQ(again["body"]["seams"][0]["frames"], 20);
  EXPECT_EQ(send("POST", path + "/redo", json::object(), 200)["piece"]["version"], 3);
  EXPECT_EQ(send("POST", path + "/redo", json::object(), 409)["error"],
            "piece " + std::to_string(created["id"].get<int64_t>()) + " has nothing to redo");
  // An edit after an undo drops the undone versions.
  send("POST", path + "/undo", json::object(), 200);
  const json branched = send("PUT", path, three_clips(a, b, 7), 200)["piece"];
  EXPECT_EQ(branched["version"], 3);
  EXPECT_EQ(branched["latest"], 3);
  EXPECT_EQ(branched["body"]["seams"][0]["frames"], 7);
}

TEST_F(StudioPieces, BadPiecesGet400NamingWhatWasExpected) {
  const int64_t a = add_take(100, "a"), b = add_take(90, "b");
  json body = three_clips(a, b);
  body["clips"][1]["take_id"] = 999;
  EXPECT_EQ(send("POST", "/api/pieces", body, 400)["error"], "clip 2: no take with id 999");

  EXPECT_EQ(send("POST", "/api/pieces", three_clips(a, b, /*seam1=*/0), 400)["error"],
            "seam 1 must be at least 1 frame, got 0");
  // Clip 2 is 60 frames: seams of 40 and 30 on it would play clips 1 and 3 over each other.
  EXPECT_EQ(send("POST", "/api/pieces", three_clips(a, b, 40, 30), 400)["error"],
            "clips 1 and 3 overlap: clip 2 (60 frames) is shorter than its two seams (40 + 30 "
            "frames)");
  body = three_clips(a, b);
  body["clips"][1]["out"] = 95;
  EXPECT_EQ(send("POST", "/api/pieces", body, 400)["error"],
            "clip 2: frames [20, 95) must be a non-empty range inside its take's 90 frames");
  body = three_clips(a, b);
  body["seams"].erase(1);
  EXPECT_EQ(send("POST", "/api/pieces", body, 400)["error"],
            "a piece of 3 clips needs 2 seams (one between each pair), got 1");
  body = three_clips(a, b);
  body["clips"][0] = "a";
  EXPECT_EQ(send("POST", "/api/pieces", body, 400)["error"],
            "clip 1: expected {\"take_id\": ID, \"in\": FRAME, \"out\": FRAME}");
  EXPECT_EQ(send("POST", "/api/pieces", {{"clips", 3}}, 400)["error"],
            "'clips' must be an array of {take_id, in, out} objects");

  // Nothing was stored by the refused requests; an empty piece is fine but cannot play.
  EXPECT_EQ(get("/api/pieces")["pieces"].size(), 0u);
  const json empty = send("POST", "/api/pieces", {{"name", "sketch"}}, 201)["piece"];
  const std::string path = "/api/pieces/" + std::to_string(empty["id"].get<int64_t>());
  EXPECT_EQ(get(path + "/meta", 409)["error"],
            "piece " + std::to_string(empty["id"].get<int64_t>()) +
                " (sketch) has no clips yet: place a take on the timeline first");
  EXPECT_EQ(send("POST", path + "/undo", json::object(), 409)["error"],
            "piece " + std::to_string(empty["id"].get<int64_t>()) + " has nothing to undo");
  // A refused edit leaves the version as it was.
  send("PUT", path, three_clips(a, b, 0), 400);
  EXPECT_EQ(get(path)["piece"]["version"], 1);
  EXPECT_EQ(get("/api/pieces/abc", 400)["error"], "/api/pieces/abc: 'abc' is not an id");
  EXPECT_EQ(get("/api/pieces/77", 404)["error"], "no piece with id 77");
}

TEST_F(StudioPieces, APieceWhoseTakeWasDeletedSaysSo) {
  const int64_t a = add_take(100, "a"), b = add_take(90, "b");
  const json piece = send("POST", "/api/pieces", three_clips(a, b), 201)["piece"];
  auto del = client_->Delete(("/api/takes/" + std::to_string(b)).c_str());
  ASSERT_TRUE(del && del->status == 200);
  const json listed = get("/api/pieces")["pieces"][0];
  EXPECT_EQ(listed["problem"], "clip 2: no take with id " + std::to_string(b));
  EXPECT_EQ(get("/api/pieces/" + std::to_string(piece["id"].get<int64_t>()) + "/meta", 400)["error"],
            "clip 2: no take with id " + std::to_string(b));
}

}  // namespace
}  // namespace choreo
