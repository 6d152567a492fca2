// Duet takes (duet/duet_take.h), the couple's measures (duet/duet_measures.h) and the partner
// model's features (duet/partner_features.h): torch-free, on a synthetic couple whose geometry
// is known and on a real salsa couple.
#include <gtest/gtest.h>

#include <cmath>

#include "duet/duet_measures.h"
#include "duet/duet_take.h"
#include "duet/partner_features.h"
#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {

using test::error_of;

TEST(DuetTake, JoinThenSplitGivesBothDancersBackExactly) {
  const test::SyntheticCouple c = test::synthetic_couple(90, 30, 1.0f);
  const Motion duet = join_duet(c.lead, c.follow, "lead.json", "follow.json");
  EXPECT_TRUE(is_duet(duet));
  EXPECT_FALSE(is_duet(c.lead));
  ASSERT_EQ(duet.points, 18);
  EXPECT_EQ(duet.names[0], "lead:Hips");
  EXPECT_EQ(duet.names[9], "follow:Hips");
  ASSERT_TRUE(duet.skeleton);
  EXPECT_EQ(duet.skeleton->parents[9], -1);  // her root is a root of its own
  EXPECT_EQ(duet.skeleton->parents[10], 9);
  const DuetPair back = split_duet(duet, "duet.json");
  for (DuetRole role : {DuetRole::Lead, DuetRole::Follow}) {
    const Motion& a = back.dancer(role);
    const Motion& b = role == DuetRole::Lead ? c.lead : c.follow;
    EXPECT_EQ(a.names, b.names);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.skeleton->parents, b.skeleton->parents);
    EXPECT_EQ(a.edges.size(), b.edges.size());
    EXPECT_EQ(a.fps, b.fps);
  }
}

TEST(DuetTake, RealSalsaCoupleRoundTripsThroughJson) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::string lead = test::shared_file("cmu-salsa/60_02_scaled.bvh");
  const Motion l = read_motion(lead), f = read_motion(test::shared_file("cmu-salsa/61_02_scaled.bvh"));
  const std::string path = test::scratch_dir("duet_json") + "/couple.json";
  write_motion(path, join_duet(l, f, "60_02", "61_02"));
  const DuetPair back = split_duet(read_motion(path), path);
  EXPECT_EQ(back.lead.positions, l.positions);
  EXPECT_EQ(back.follow.positions, f.positions);
  EXPECT_EQ(back.follow.names, f.names);
}

TEST(DuetTake, RefusesTakesThatAreNotSynchronisedNamingBoth) {
  test::SyntheticCouple c = test::synthetic_couple(90, 30, 1.0f);
  const Motion shorter = c.follow.slice(0, 80);
  EXPECT_EQ(error_of([&] { join_duet(c.lead, shorter, "60_02.bvh", "61_03.bvh"); }),
            "60_02.bvh has 90 frames at 30 fps, 61_03.bvh 80 frames at 30 fps: a duet's dancers must "
            "be frame-synchronised");
  Motion faster = c.follow;
  faster.fps = 60;
  EXPECT_NE(error_of([&] { join_duet(c.lead, faster, "a", "b"); }).find("(--fps F resamples both"),
            std::string::npos);
  const Motion duet = join_duet(c.lead, c.follow, "a", "b");
  EXPECT_EQ(error_of([&] { join_duet(duet, c.follow, "d.json", "b"); }),
            "d.json is already a duet take (its points are lead:… and follow:…)");
}

TEST(DuetTake, SplitRefusesASoloTakeNamingIt) {
  const Motion solo = test::synthetic_couple(10, 30, 1.0f).lead;
  EXPECT_EQ(error_of([&] { split_duet(solo, "solo.json"); }),
            "solo.json: not a duet take: point 0 'Hips' is neither lead:… nor follow:… (choreo duet join "
            "makes one)");
}

TEST(DuetTake, RolesAndPaths) {
  EXPECT_EQ(parse_duet_role("follow"), DuetRole::Follow);
  EXPECT_EQ(error_of([] { parse_duet_role("partner"); }), "--role must be lead or follow, not 'partner'");
  EXPECT_EQ(duet_dancer_path("out/dance.bvh", DuetRole::Lead), "out/dance_lead.bvh");
  EXPECT_EQ(duet_dancer_path("a.b/dance", DuetRole::Follow), "a.b/dance_follow");
}

TEST(DuetMeasures, ReadTheSyntheticCouplesGeometry) {
  const test::SyntheticCouple c = test::synthetic_couple(300, 30, 1.2f);
  const DuetFrames d = duet_frames(c.lead, c.follow);
  ASSERT_EQ(d.frames(), 300);
  const DuetMeasures m = duet_measures(d);
  EXPECT_NEAR(m.distance, 1.2, 1e-3);
  EXPECT_NEAR(m.bearing_deg, 0.0, 0.1);   // in front of him
  EXPECT_NEAR(m.facing_deg, 180.0, 0.1);  // facing him
  EXPECT_EQ(m.clash, 0.0);
  ASSERT_TRUE(m.hand_hold);
  EXPECT_EQ(*m.hand_hold, 0.0);  // 1.2 m apart: no hands meet
  // She keeps her place in front of him, so her pace rises and falls with his, at no lag.
  EXPECT_GT(m.coupling, 0.7);
  EXPECT_NEAR(m.coupling_lag_s, 0.0, 0.1);

  const DuetFrames closer = duet_frames(c.lead, test::synthetic_couple(300, 30, 0.7f).follow);
  const PlacementError e = placement_error(closer, d);
  EXPECT_NEAR(e.position, 0.5, 1e-3);
  EXPECT_NEAR(e.facing_deg, 0.0, 0.1);
  EXPECT_NEAR(placement_error(d, d).position, 0.0, 1e-9);
  // Torsos 5 cm apart clash.
  EXPECT_GT(duet_measures(duet_frames(c.lead, test::synthetic_couple(300, 30, 0.05f).follow)).clash, 0.99);
}

TEST(PartnerFeatures, PlacingTheTargetsGivesThePartnerBack) {
  const test::SyntheticCouple c = test::synthetic_couple(120, 30, 1.0f);
  const DancerFrames l = dancer_frames(c.lead, "lead"), f = dancer_frames(c.follow, "follow");
  const std::vector<float> targets = partner_targets(l, f);
  ASSERT_EQ(targets.size(), size_t(120) * partner_dims(9));
  PlacementOptions exact;
  exact.settle_seconds = 0;  // placed by the anchor alone: the targets' inverse, exactly
  const Motion placed = place_partner(l, targets.data(), c.follow.slice(0, 0), BodyModel{}, exact);
  ASSERT_EQ(placed.frames, 120);
  double worst = 0;
  for (size_t i = 0; i < placed.positions.size(); ++i)
    worst = std::max(worst, double(std::abs(placed.positions[i] - c.follow.positions[i])));
  EXPECT_LT(worst, 1e-4);
  // Going by her own steps and turns, drawn towards the anchor, she ends up where she was.
  const Motion settled = place_partner(l, targets.data(), c.follow.slice(0, 0), BodyModel{});
  double drift = 0;
  for (size_t i = 0; i < settled.positions.size(); ++i)
    drift = std::max(drift, double(std::abs(settled.positions[i] - c.follow.positions[i])));
  EXPECT_LT(drift, 0.02);
  // The lead's features: his turning rate adds up to the heading he turned through (see
  // synthetic_couple), and the role is there.
  const std::vector<float> cond = condition_features(l, 1.0f);
  const int dims = condition_dims(9);
  double turned = 0;
  for (int t = 1; t < 120; ++t) turned += cond[size_t(t) * dims + 27 + 2] / 30.0;
  const auto heading = [](double t) { return 0.3 * t + 0.5 * std::sin(0.5 * t) + 0.3 * std::sin(1.1 * t); };
  EXPECT_NEAR(turned, heading(119 / 30.0) - heading(0), 1e-3);
  EXPECT_EQ(cond[size_t(5) * dims + 27 + 3], 1.0f);
}

TEST(PartnerFeatures, MirroringTwiceIsTheIdentityAndSwapsSides) {
  const Motion m = test::synthetic_couple(20, 30, 1.0f).lead;
  const Motion once = mirror_take(m);
  EXPECT_FLOAT_EQ(once.at(3, 5)[0], -m.at(3, 6)[0]);  // LeftHand takes RightHand's place, reflected
  EXPECT_EQ(mirror_take(once).positions, m.positions);
}

}  // namespace
}  // namespace choreo
