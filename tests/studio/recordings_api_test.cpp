// /api/recordings: WebM videos of the stage kept under recordings/ in the workspace; a body
// that is not WebM is refused, names are made unique and never leave the folder.
#include <filesystem>
#include <nlohmann/json.hpp>

#include "studio/http.h"
#include "studio_fixture.h"

namespace choreo {
namespace {
using nlohmann::json;

// The EBML magic and a few bytes: enough for the server, which checks only the header.
const std::string kWebm = std::string("\x1a\x45\xdf\xa3", 4) + "not really a video";

class StudioRecordings : public test::StudioServerTest {
 protected:
  void SetUp() override { start_server(StudioOptions{}, "rec-", /*read_timeout_s=*/30); }
};

TEST_F(StudioRecordings, KeepsListsAndServesWebm) {
  auto first = client_->Post("/api/recordings?name=salsa%20take", kWebm, "video/webm");
  ASSERT_TRUE(first);
  ASSERT_EQ(first->status, 201) << first->body;
  EXPECT_EQ(json::parse(first->body)["recording"]["name"], "salsa_take.webm");
  auto second = client_->Post("/api/recordings?name=salsa%20take", kWebm, "video/webm");
  ASSERT_TRUE(second && second->status == 201);
  EXPECT_EQ(json::parse(second->body)["recording"]["name"], "salsa_take-2.webm");
  EXPECT_TRUE(std::filesystem::is_regular_file(dir_ + "/recordings/salsa_take-2.webm"));

  auto list = client_->Get("/api/recordings");
  ASSERT_TRUE(list && list->status == 200);
  const json rows = json::parse(list->body)["recordings"];
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0]["bytes"], int64_t(kWebm.size()));

  auto video = client_->Get("/api/recordings/salsa_take.webm");
  ASSERT_TRUE(video && video->status == 200);
  EXPECT_EQ(video->body, kWebm);
  EXPECT_EQ(video->get_header_value("Content-Type"), "video/webm");

  // Deleting one removes its file; the other stays; a second delete is a 404.
  auto gone = client_->Delete("/api/recordings/salsa_take.webm");
  ASSERT_TRUE(gone);
  EXPECT_EQ(gone->status, 200) << gone->body;
  EXPECT_FALSE(std::filesystem::exists(dir_ + "/recordings/salsa_take.webm"));
  EXPECT_TRUE(std::filesystem::exists(dir_ + "/recordings/salsa_take-2.webm"));
  auto again = client_->Delete("/api/recordings/salsa_take.webm");
  ASSERT_TRUE(again);
  EXPECT_EQ(again->status, 404);
  EXPECT_EQ(json::parse(again->body)["error"], "no recording named 'salsa_take.webm'");
  auto outside = client_->Delete("/api/recordings/catalogue.sqlite");
  ASSERT_TRUE(outside);
  EXPECT_EQ(outside->status, 404);
}

TEST_F(StudioRecordings, RefusesWhatIsNotAWebmAndNamesOutsideTheFolder) {
  auto bad = client_->Post("/api/recordings?name=x", "GIF89a...", "video/webm");
  ASSERT_TRUE(bad);
  EXPECT_EQ(bad->status, 400);
  EXPECT_EQ(json::parse(bad->body)["error"],
            "a recording must be a WebM video (the body does not start with the EBML header); "
            "send the MediaRecorder's blob as the raw body");
  auto missing = client_->Get("/api/recordings/none.webm");
  ASSERT_TRUE(missing);
  EXPECT_EQ(missing->status, 404);
  auto escape = client_->Get("/api/recordings/..%2Fcatalogue.sqlite");
  ASSERT_TRUE(escape);
  EXPECT_NE(escape->status, 200);
  auto list = client_->Get("/api/recordings");
  ASSERT_TRUE(list);
  EXPECT_EQ(json::parse(list->body)["recordings"].size(), 0u);
}

}  // namespace
}  // namespace choreo
