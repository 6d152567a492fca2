// Where a generated frame may stand: its lowest moving point within the training floor range,
// and a centred model's frames back on their centre; static points and the pose left alone.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <vector>

#include "motion/error.h"
#include "preprocess/placement.h"

namespace choreo {
namespace {

// 3 points (Y up): a static point 0 at the origin, a "foot" 1 and a "head" 2 one unit above it.
// Over 100 frames the foot rises from height 0 to 0.2 (a small jump) and sways in x.
std::vector<float> frames() {
  std::vector<float> f;
  for (int t = 0; t < 100; ++t) {
    const float foot = 0.2f * float(t) / 99.0f, x = 0.1f * float(t % 10);
    f.insert(f.end(), {0, 0, 0, x, foot, 0.5f, x, foot + 1.0f, 0.5f});
  }
  return f;
}

TEST(Placement, FitsTheFloorRangeOfTheLowestMovingPointAndTheCentre) {
  const std::vector<float> f = frames();
  const Placement where = fit_placement(f.data(), 100, 3, {0}, UpAxis::Y, /*centred=*/true);
  EXPECT_EQ(where.up, 1);
  EXPECT_NEAR(where.floor_low, 0.0f, 0.01f);  // the static point at height 0 does not count...
  EXPECT_NEAR(where.floor_high, 0.2f, 0.01f);
  ASSERT_TRUE(where.centre.has_value());
  EXPECT_NEAR(where.centre->first, 0.45f, 1e-4f);
  EXPECT_NEAR(where.centre->second, 0.5f, 1e-4f);
  // ... as it would: a floor fitted with point 0 moving starts at its height 0 and ends there.
  EXPECT_NEAR(fit_placement(f.data(), 100, 3, {}, UpAxis::Y, true).floor_high, 0.0f, 1e-6f);
  EXPECT_FALSE(fit_placement(f.data(), 100, 3, {0}, UpAxis::Y, /*centred=*/false).centre);
}

TEST(Placement, SinkingAndFloatingFramesGoBackOnTheFloorWithTheirPose) {
  const std::vector<float> f = frames();
  const Placement where = fit_placement(f.data(), 100, 3, {0}, UpAxis::Y, /*centred=*/false);
  std::vector<float> sunk = {0, 0, 0, 2.0f, -3.0f, 1.0f, 2.0f, -2.0f, 1.0f};
  keep_in_place(where, sunk.data());
  EXPECT_NEAR(sunk[4], where.floor_low, 1e-6f);
  EXPECT_NEAR(sunk[7] - sunk[4], 1.0f, 1e-6f);  // the pose is kept
  EXPECT_EQ(sunk[3], 2.0f);                      // not centred: the horizontal is kept
  EXPECT_EQ(sunk[1], 0.0f);                      // the static point stays
  std::vector<float> floating = {0, 0, 0, 0, 5.0f, 0, 0, 6.0f, 0};
  keep_in_place(where, floating.data());
  EXPECT_NEAR(floating[4], where.floor_high, 1e-6f);
  std::vector<float> jump = {0, 0, 0, 0, 0.1f, 0, 0, 1.1f, 0};  // inside the range: untouched
  keep_in_place(where, jump.data());
  EXPECT_EQ(jump[4], 0.1f);
}

TEST(Placement, ACentredModelsFramesGoBackOnTheCentre) {
  const std::vector<float> f = frames();
  const Placement where = fit_placement(f.data(), 100, 3, {0}, UpAxis::Y, /*centred=*/true);
  std::vector<float> away = {0, 0, 0, 3.0f, 0.1f, -2.0f, 4.0f, 1.1f, -2.0f};
  keep_in_place(where, away.data());
  EXPECT_NEAR((away[3] + away[6]) / 2, where.centre->first, 1e-5f);
  EXPECT_NEAR((away[5] + away[8]) / 2, where.centre->second, 1e-5f);
  EXPECT_NEAR(away[6] - away[3], 1.0f, 1e-6f);
}

TEST(Placement, RoundTripsThroughJsonAndRejectsBadObjects) {
  const std::vector<float> f = frames();
  const Placement where = fit_placement(f.data(), 100, 3, {0}, UpAxis::Y, true);
  const Placement back = Placement::from_json(where.to_json(), 3);
  EXPECT_EQ(back.floor_low, where.floor_low);
  EXPECT_EQ(back.floor_high, where.floor_high);
  EXPECT_EQ(back.fixed, where.fixed);
  EXPECT_EQ(back.centre, where.centre);
  EXPECT_TRUE(Placement::from_json(nlohmann::json(nullptr), 3).empty());  // a file without one
  for (const char* bad : {R"([1, 2])", R"({"up": 0, "floor": [0, 1], "fixed": []})",
                          R"({"up": 1, "floor": [1, 0], "fixed": []})",
                          R"({"up": 1, "floor": [0, 1], "fixed": [7]})", R"({"up": 1})"}) {
    try {
      Placement::from_json(nlohmann::json::parse(bad), 3);
      FAIL() << "accepted " << bad;
    } catch (const Error& e) {
      EXPECT_NE(std::string(e.what()).find("placement:"), std::string::npos) << e.what();
    }
  }
}

}  // namespace
}  // namespace choreo
