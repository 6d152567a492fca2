// compose/piece: the layout of clips and seams, its exact refusals, and the cross-fade.
#include <gtest/gtest.h>

#include <cmath>

#include "compose/piece.h"
#include "motion/error.h"
#include "preprocess/axes.h"
#include "preprocess/facing.h"

namespace choreo {
namespace {

std::string layout_error(const std::vector<ClipSpan>& clips, const std::vector<int>& seams) {
  try {
    lay_out_piece(clips, seams);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::BadArgument);
    return e.what();
  }
  return "(no error)";
}

// One point walking along +x at `speed` per frame from x = x0, at height 1 (Y up).
Motion walker(int frames, float x0, float speed) {
  Motion m(frames, 1, 30.0f);
  for (int f = 0; f < frames; ++f) {
    m.at(f, 0)[0] = x0 + speed * f;
    m.at(f, 0)[1] = 1.0f;
  }
  return m;
}

// Hips (CMU names) and a head, standing at (x, z) = (cx, cz) and facing `yaw0 + turn * f`
// radians about +y in frame f (yaw 0 faces +z: the left hip is then at +x).
Motion turner(int frames, float cx, float cz, float yaw0, float turn) {
  Motion m(frames, 3, 30.0f);
  m.names = {"lThigh", "rThigh", "head"};
  for (int f = 0; f < frames; ++f) {
    const float yaw = yaw0 + turn * f;
    const float side[2][3] = {{0.1f, 0.9f, 0.0f}, {-0.1f, 0.9f, 0.0f}};
    for (int p = 0; p < 2; ++p) {
      float q[3] = {side[p][0], side[p][1], side[p][2]};
      rotate_point_about_up(q, UpAxis::Y, std::cos(yaw), std::sin(yaw));
      m.at(f, p)[0] = cx + q[0];
      m.at(f, p)[1] = q[1];
      m.at(f, p)[2] = cz + q[2];
    }
    m.at(f, 2)[0] = cx;
    m.at(f, 2)[1] = 1.7f;
    m.at(f, 2)[2] = cz;
  }
  return m;
}

std::vector<float> yaws_of(const Motion& m) {
  const FacingGroups g = find_facing_groups(m);
  EXPECT_TRUE(g.found());
  return facing_yaws(m, g.left, g.right);
}

TEST(ComposePieceTest, ClipsStartWhereThePreviousSeamBegins) {
  const PieceLayout l = lay_out_piece({{300, 0, 120}, {200, 20, 200}, {50, 0, 50}}, {15, 10});
  EXPECT_EQ(l.starts, (std::vector<int>{0, 105, 275}));
  EXPECT_EQ(l.frames, 325);  // 120 + 180 + 50 - 15 - 10
}

TEST(ComposePieceTest, RefusesBadLayoutsNamingClipsAndSeams) {
  EXPECT_EQ(layout_error({}, {}), "a piece needs at least one clip");
  EXPECT_EQ(layout_error({{100, 0, 50}, {100, 0, 50}}, {}),
            "a piece of 2 clips needs 1 seams (one between each pair), got 0");
  EXPECT_EQ(layout_error({{100, 40, 30}}, {}),
            "clip 1: frames [40, 30) must be a non-empty range inside its take's 100 frames");
  EXPECT_EQ(layout_error({{100, 0, 50}, {100, 0, 101}}, {5}),
            "clip 2: frames [0, 101) must be a non-empty range inside its take's 100 frames");
  EXPECT_EQ(layout_error({{100, 0, 50}, {100, 0, 50}}, {0}),
            "seam 1 must be at least 1 frame, got 0");
  EXPECT_EQ(layout_error({{100, 0, 50}, {100, 0, 20}}, {30}),
            "seam 1 is 30 frames, longer than clip 2 (20 frames)");
  EXPECT_EQ(layout_error({{100, 0, 50}, {100, 0, 30}, {100, 0, 50}}, {20, 20}),
            "clips 1 and 3 overlap: clip 2 (30 frames) is shorter than its two seams (20 + 20 "
            "frames)");
}

TEST(ComposePieceTest, TheSeamCrossFadesAlignedClips) {
  // Clip 1 walks from x = 0, clip 2 from x = 100 (far away): it is moved so that its first
  // seam frame stands where clip 1's does, then the two are blended over 4 frames.
  const Motion a = walker(10, 0.0f, 1.0f), b = walker(10, 100.0f, 1.0f);
  const Motion piece = compose_piece({{&a, 0, 10}, {&b, 0, 10}}, {4});
  ASSERT_EQ(piece.frames, 16);
  EXPECT_FLOAT_EQ(piece.at(0, 0)[0], 0.0f);
  EXPECT_FLOAT_EQ(piece.at(5, 0)[0], 5.0f);
  // Both clips walk the same line through the seam (b's frame 0 placed at a's frame 6), so the
  // blend of two equal positions is that position, and the walk goes on without a jump.
  for (int f = 0; f < piece.frames; ++f) EXPECT_NEAR(piece.at(f, 0)[0], float(f), 1e-4f) << f;
  EXPECT_FLOAT_EQ(piece.at(9, 0)[1], 1.0f);  // height is never moved
}

TEST(ComposePieceTest, TheSeamWeightsRiseSmoothlyFromTheFirstClipToTheSecond) {
  // Two standing (not walking) points: one at height 1, the other at height 3.
  Motion a = walker(8, 0.0f, 0.0f), b = walker(8, 0.0f, 0.0f);
  for (int f = 0; f < 8; ++f) b.at(f, 0)[1] = 3.0f;
  const Motion piece = compose_piece({{&a, 0, 8}, {&b, 0, 8}}, {4});
  // Seam frames 4..7, weight smoothstep((j + 0.5) / 4) on the second clip.
  std::vector<float> heights;
  for (int f = 4; f < 8; ++f) heights.push_back(piece.at(f, 0)[1]);
  for (size_t j = 0; j < heights.size(); ++j) {
    const float t = (j + 0.5f) / 4.0f, w = t * t * (3 - 2 * t);
    EXPECT_NEAR(heights[j], 1.0f + 2.0f * w, 1e-5f) << j;
  }
  EXPECT_FLOAT_EQ(piece.at(3, 0)[1], 1.0f);
  EXPECT_FLOAT_EQ(piece.at(8, 0)[1], 3.0f);
}

TEST(ComposePieceTest, TheNextClipFacesTheWayThePreviousOneEnds) {
  // Clip 1 turns 0.05 rad a frame from 0.3; clip 2 stands elsewhere facing 2.0 rad (a
  // quarter-turn and more away). With a 1-frame seam, clip 2's first frame must face the way
  // clip 1's last frame faces and stand where it stands.
  const Motion a = turner(20, 0.0f, 0.0f, 0.3f, 0.05f), b = turner(10, 5.0f, -3.0f, 2.0f, 0.0f);
  const Motion piece = compose_piece({{&a, 0, 20}, {&b, 0, 10}}, {1});
  const std::vector<float> yaws = yaws_of(piece);
  const float last_of_a = 0.3f + 0.05f * 19;
  // Piece frame 19 is the seam (a's last frame blended with b's first); from 20 on b is alone.
  EXPECT_NEAR(yaws[19], last_of_a, 1e-4f);
  for (int f = 20; f < piece.frames; ++f) EXPECT_NEAR(yaws[f], last_of_a, 1e-4f) << f;
  for (int f = 19; f < piece.frames; ++f) {
    EXPECT_NEAR(piece.at(f, 2)[0], 0.0f, 1e-4f) << f;  // the head stays over a's last place
    EXPECT_NEAR(piece.at(f, 2)[2], 0.0f, 1e-4f) << f;
  }
}

TEST(ComposePieceTest, ALongerSeamTurnsTheNextClipToFaceWhereTheSeamBegins) {
  // Over a 4-frame seam the next clip is turned to the previous clip's facing at the seam's
  // first frame (the two play together from there), and keeps its own turning after it.
  const Motion a = turner(12, 1.0f, 2.0f, -0.4f, 0.1f), b = turner(10, 0.0f, 0.0f, 1.0f, 0.02f);
  const Motion piece = compose_piece({{&a, 0, 12}, {&b, 2, 10}}, {4});
  const std::vector<float> yaws = yaws_of(piece);
  const float a_at_seam = -0.4f + 0.1f * 8;  // a's frame 12 - 4
  EXPECT_NEAR(yaws[8], a_at_seam, 1e-4f);    // both clips face the same way there
  for (int f = 12; f < piece.frames; ++f) EXPECT_NEAR(yaws[f], a_at_seam + 0.02f * (f - 8), 1e-4f) << f;
}

TEST(ComposePieceTest, TurnsAddUpOverSeveralSeams) {
  const Motion a = turner(10, 0.0f, 0.0f, 0.0f, 0.1f);
  const Motion piece = compose_piece({{&a, 0, 10}, {&a, 0, 10}, {&a, 0, 10}}, {1, 1});
  const std::vector<float> yaws = yaws_of(piece);
  // Each clip turns 0.9 rad over its 10 frames and starts where the last one ended.
  for (int f = 0; f < piece.frames; ++f) EXPECT_NEAR(yaws[f], 0.1f * f, 1e-4f) << f;
}

TEST(ComposePieceTest, RefusesTakesOfAnotherBody) {
  const Motion a = walker(10, 0, 1);
  Motion b(10, 2, 30.0f);
  try {
    compose_piece({{&a, 0, 10}, {&b, 0, 10}}, {2});
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "clip 2 has 2 points; clip 1 has 1 (a piece joins takes of one body)");
  }
}

}  // namespace
}  // namespace choreo
