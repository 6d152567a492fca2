// Directed generation's request (gaps, keys, paths: parsing and the exact error texts) and the
// geometry that makes a proposal meet what is known (edges without a pop, bone lengths, regions,
// keys), on a small skeleton built here.
#include <gtest/gtest.h>

#include <cmath>

#include "edit/fill_request.h"
#include "edit/stitch.h"
#include "test_support.h"

namespace choreo {
namespace {

// A chain root -> a -> b -> c (unit bones) and a second arm root -> d, swinging and travelling.
Motion chain_take(int frames) {
  Motion m(frames, 5, 30);
  m.names = {"Hips", "LeftArm", "LeftForeArm", "LeftHand", "RightArm"};
  Skeleton s;
  s.parents = {-1, 0, 1, 2, 0};
  s.offsets = {{0, 0, 0}, {1, 0, 0}, {1, 0, 0}, {1, 0, 0}, {-1, 0, 0}};
  m.skeleton = s;
  for (int t = 0; t < frames; ++t) {
    const float a = 0.05f * t, b = 0.5f * std::sin(0.1f * t);
    float* root = m.at(t, 0);
    root[0] = 0.01f * t, root[1] = 1, root[2] = 0;
    float* p1 = m.at(t, 1);
    for (int c = 0; c < 3; ++c) p1[c] = root[c];
    p1[0] += std::cos(a), p1[1] += std::sin(a);
    float* p2 = m.at(t, 2);
    p2[0] = p1[0] + std::cos(a + b), p2[1] = p1[1] + std::sin(a + b), p2[2] = p1[2];
    float* p3 = m.at(t, 3);
    p3[0] = p2[0] + std::cos(a + 2 * b), p3[1] = p2[1] + std::sin(a + 2 * b), p3[2] = p2[2];
    float* p4 = m.at(t, 4);
    p4[0] = root[0] - 1, p4[1] = root[1], p4[2] = root[2] + 0.1f * std::sin(0.2f * t);
  }
  return m;
}

double dist(const float* a, const float* b) {
  return std::sqrt(double(a[0] - b[0]) * (a[0] - b[0]) + double(a[1] - b[1]) * (a[1] - b[1]) +
                   double(a[2] - b[2]) * (a[2] - b[2]));
}

TEST(FillRequest, GapsInFramesOrSeconds) {
  const Gap g = parse_gap("120:180", 30);
  EXPECT_EQ(g.start, 120);
  EXPECT_EQ(g.end, 180);
  const Gap s = parse_gap("4s:6.5s", 30);
  EXPECT_EQ(s.start, 120);
  EXPECT_EQ(s.end, 195);
  EXPECT_EQ(test::error_of([] { parse_gap("80", 30); }),
            "--gap '80': expected S:E, the first frame made anew and the first kept after it "
            "(frames, e.g. 120:180, or seconds, e.g. 4s:6s)");
  EXPECT_NE(test::error_of([] { parse_gap("-3:10", 30); }), "(no error)");
  EXPECT_NE(test::error_of([] { parse_gap("1.5:10", 30); }), "(no error)");
}

TEST(FillRequest, KeysFileAndItsErrors) {
  const Motion m = chain_take(100);
  const std::vector<FillKey> keys = parse_keys(
      "# frame or time, joint, where\n50, *\n\n1.0s, LeftHand, 0.5, 1.5, -0.25  # the hand\n2s,LeftHand\n",
      "keys.csv", m);
  ASSERT_EQ(keys.size(), 3u);
  EXPECT_EQ(keys[0].frame, 50);
  EXPECT_EQ(keys[0].point, -1);
  EXPECT_EQ(keys[1].frame, 30);
  EXPECT_EQ(keys[1].point, 3);
  ASSERT_TRUE(keys[1].at);
  EXPECT_FLOAT_EQ((*keys[1].at)[2], -0.25f);
  EXPECT_EQ(keys[1].line, 4);
  EXPECT_FALSE(keys[2].at);
  EXPECT_EQ(test::error_of([&] { parse_keys("10, Tail\n", "k.csv", m); }),
            "k.csv:1: unknown joint 'Tail': the take's 5 points are named e.g. 'Hips', 'LeftArm', "
            "'LeftForeArm', 'LeftHand' ('*' is the whole body)");
  EXPECT_EQ(test::error_of([&] { parse_keys("\n10, *, 1, 2, 3\n", "k.csv", m); }),
            "k.csv:2: a whole-body key ('*') holds the take's own pose and takes no coordinates");
  EXPECT_EQ(test::error_of([&] { parse_keys("500, *\n", "k.csv", m); }),
            "k.csv:1: frame 500 is outside the take (100 frames, 3.33 s)");
  EXPECT_EQ(test::error_of([&] { parse_keys("10, LeftHand, 1, x, 3\n", "k.csv", m); }),
            "k.csv:1: expected a number for Y, got 'x'");
  EXPECT_EQ(test::error_of([&] { parse_keys("10\n", "k.csv", m); }),
            "k.csv:1: expected FRAME_OR_TIME, JOINT [, X, Y, Z] (2 or 5 cells), got 1 cells");
}

TEST(FillRequest, PathFileAndItsErrors) {
  const std::vector<PathPoint> p = parse_path("time,x,z\n0.5, 1, 2\n1.0;3;4\n", "p.csv");
  ASSERT_EQ(p.size(), 2u);
  EXPECT_DOUBLE_EQ(p[1].seconds, 1.0);
  EXPECT_FLOAT_EQ(p[1].h1, 4.0f);
  EXPECT_EQ(test::error_of([] { parse_path("0.5, 1, 2\n0.7, 1\n", "p.csv"); }),
            "p.csv:2: expected TIME, X, Z (seconds and the two horizontal coordinates), got '0.7, 1'");
  EXPECT_EQ(test::error_of([] { parse_path("1, 1, 2\n0.5, 1, 2\n", "p.csv"); }),
            "p.csv:2: times must ascend: 0.5 s after 1 s");
  EXPECT_EQ(test::error_of([] { parse_path("# nothing\n", "p.csv"); }),
            "p.csv: no path rows: expected lines of TIME, X, Z");
}

TEST(FillRequest, ValidationNamesWhatIsWrong) {
  const Motion m = chain_take(100);
  const auto check = [&](FillRequest r) { return test::error_of([&] { validate_fill_request(r, m); }); };
  FillRequest r;
  EXPECT_EQ(check(r), "nothing to fill: give at least one gap S:E");
  r.gaps = {{40, 40}};
  EXPECT_EQ(check(r), "gap 40:40 is empty: the end must come after the start");
  r.gaps = {{90, 120}};
  EXPECT_EQ(check(r), "gap 90:120 is outside the take, which has 100 frames");
  r.gaps = {{50, 70}, {10, 55}};
  EXPECT_EQ(check(r), "gaps 10:55 and 50:70 overlap or touch: ask for one gap 10:70");
  r.gaps = {{10, 20}, {40, 60}};
  r.keys = {FillKey{30, 3, Vec3{0, 0, 0}, 2}};
  r.keys_file = "keys.csv";
  EXPECT_EQ(check(r), "keys.csv:2: the key at frame 30 is outside every gap (10:20, 40:60): a key "
                      "steers frames that are made anew");
  r.keys = {FillKey{45, 4, std::nullopt, 3}};
  r.joints = {1, 2, 3};
  EXPECT_EQ(check(r), "keys.csv:3: the key's joint 'RightArm' is outside the body region being "
                      "made anew, where the input's own motion is kept");
  r.keys = {FillKey{45, 3, std::nullopt, 3}};
  EXPECT_EQ(check(r), "(no error)");
  r.path = {{0.1, 0, 0}};
  r.path_file = "path.csv";
  EXPECT_EQ(check(r), "path.csv: a floor path moves the whole body; it cannot go with a body "
                      "region (--joints), whose rest stays the input's");
  r.joints.clear();
  r.keys.clear();
  EXPECT_EQ(check(r), "path.csv: no path row falls inside a gap (0.10-0.10 s): the path steers frames made anew");
}

TEST(Stitch, ProposalOffByAConstantMeetsTheEdgesExactly) {
  const Motion source = chain_take(60);
  const Gap gap{20, 40};
  Motion proposal = source.slice(gap.start - 2, gap.end + 2);
  for (float& v : proposal.positions) v += 0.3f;
  Motion out = source;
  stitch_edges(out, proposal, source, gap);
  for (int t = 0; t < source.frames; ++t)
    for (int p = 0; p < source.points; ++p) EXPECT_LT(dist(out.at(t, p), source.at(t, p)), 1e-5) << t;
}

TEST(Stitch, EdgesMeetInPositionAndVelocity) {
  const Motion source = chain_take(80);
  const Gap gap{30, 50};
  // A proposal that moves differently.
  Motion proposal = source.slice(gap.start - 2, gap.end + 2);
  for (int i = 0; i < proposal.frames; ++i)
    for (int p = 0; p < proposal.points; ++p) {
      // The source played a quarter faster (linearly between its frames) and moved aside.
      const double f = std::min(source.frames - 1.0, gap.start - 2 + 1.25 * i);
      const int f0 = int(f), f1 = std::min(source.frames - 1, f0 + 1);
      for (int c = 0; c < 3; ++c)
        proposal.at(i, p)[c] = float(source.at(f0, p)[c] + (f - f0) * (source.at(f1, p)[c] - source.at(f0, p)[c]) + 0.2);
    }
  Motion out = source;
  stitch_edges(out, proposal, source, gap);
  // Proposal frame i stands for take frame S - 2 + i.
  const auto prop = [&](int frame, int p, int c) { return double(proposal.at(frame - (gap.start - 2), p)[c]); };
  for (int p = 0; p < source.points; ++p)
    for (int c = 0; c < 3; ++c) {
      // Into the gap, the velocity changes by what the proposal's own does there (its
      // acceleration is kept), not by the jump of laying a faster, displaced take in.
      const int S = gap.start, E = gap.end;
      const double jump_in = (out.at(S, p)[c] - source.at(S - 1, p)[c]) - (source.at(S - 1, p)[c] - source.at(S - 2, p)[c]);
      const double own_in = (prop(S, p, c) - prop(S - 1, p, c)) - (prop(S - 1, p, c) - prop(S - 2, p, c));
      EXPECT_NEAR(jump_in, own_in, 0.03) << p;  // the raw proposal's jump: about 0.2
      const double jump_out = (source.at(E + 1, p)[c] - source.at(E, p)[c]) - (source.at(E, p)[c] - out.at(E - 1, p)[c]);
      const double own_out = (prop(E + 1, p, c) - prop(E, p, c)) - (prop(E, p, c) - prop(E - 1, p, c));
      EXPECT_NEAR(jump_out, own_out, 0.03) << p;
      // Position: the first and last made frames are one step from the kept ones.
      EXPECT_LT(std::abs(out.at(S, p)[c] - source.at(S - 1, p)[c]), 0.2);
    }
  // Far from the edges the proposal's own motion shows: it is not the source.
  EXPECT_GT(dist(out.at(40, 3), source.at(40, 3)), 0.1);
}

TEST(Stitch, LengthsRegionsKeysAndStraightLines) {
  const Motion source = chain_take(60);
  const std::vector<int> parents = bone_parents(source);
  EXPECT_EQ(parents, source.skeleton->parents);
  const Gap gap{20, 40};

  // keep_lengths: stretched bones come back to the source's lengths.
  Motion stretched = source;
  for (int t = gap.start; t < gap.end; ++t)
    for (int c = 0; c < 3; ++c) stretched.at(t, 3)[c] += 0.5f, stretched.at(t, 2)[c] += 0.2f;
  keep_lengths(stretched, gap, parents, edge_lengths(source, parents, gap));
  for (int t = gap.start; t < gap.end; ++t) {
    EXPECT_NEAR(dist(stretched.at(t, 3), stretched.at(t, 2)), 1.0, 1e-4);
    EXPECT_NEAR(dist(stretched.at(t, 2), stretched.at(t, 1)), 1.0, 1e-4);
  }

  // attach_region: a made body turned and moved elsewhere; only the left arm is taken, hung
  // from the source's body with the source's bone lengths; every other point is the source's.
  Motion made = source.slice(gap.start, gap.end);
  for (int t = 0; t < made.frames; ++t)
    for (int p = 0; p < made.points; ++p) made.at(t, p)[2] += 3.0f, made.at(t, p)[0] *= 1.3f;
  const std::vector<int> region = {1, 2, 3};
  const Motion attached = attach_region(made, source, gap.start, region);
  for (int t = 0; t < made.frames; ++t) {
    for (int p : {0, 4})
      for (int c = 0; c < 3; ++c) EXPECT_EQ(attached.at(t, p)[c], source.at(gap.start + t, p)[c]);
    for (int p : region) EXPECT_NEAR(dist(attached.at(t, p), attached.at(t, parents[size_t(p)])), 1.0, 1e-4);
  }

  // reach_key: the hand at a target at frame 30, bones kept, the gap's edges untouched.
  Motion keyed = source;
  const Vec3 target{source.at(30, 3)[0] + 0.3f, source.at(30, 3)[1] - 0.4f, 0.2f};
  const FillKey key{30, 3, target, 0};
  reach_key(keyed, gap, key, parents, {key});
  EXPECT_LT(dist(keyed.at(30, 3), target.data()), 1e-3);
  for (int t = gap.start; t < gap.end; ++t)
    for (int p = 1; p < 4; ++p) EXPECT_NEAR(dist(keyed.at(t, p), keyed.at(t, parents[size_t(p)])), 1.0, 1e-4) << t;
  for (int p = 0; p < source.points; ++p) {
    EXPECT_EQ(dist(keyed.at(gap.start - 1, p), source.at(gap.start - 1, p)), 0.0);
    EXPECT_EQ(dist(keyed.at(gap.end, p), source.at(gap.end, p)), 0.0);
    EXPECT_EQ(dist(keyed.at(30, 0), source.at(30, 0)), 0.0);  // the chain's fixed end stays
  }

  // interpolate_gap: straight lines between the frames around the gap.
  Motion straight = source;
  interpolate_gap(straight, gap, Interpolation::Linear);
  const double u = double(30 - (gap.start - 1)) / double(gap.end - (gap.start - 1));
  for (int c = 0; c < 3; ++c)
    EXPECT_NEAR(straight.at(30, 3)[c],
                source.at(gap.start - 1, 3)[c] + u * (source.at(gap.end, 3)[c] - source.at(gap.start - 1, 3)[c]), 1e-5);
}

// A marker figure's tree, walked through its edges, can give a point a parent with a higher
// index (here 0 -> 2 -> 1): lengths are still kept root first, the subtree moving along.
TEST(Stitch, LengthsKeptOnATreeOutOfIndexOrder) {
  Motion m(3, 3, 30);
  m.edges = {Edge{{0}, {2}}, Edge{{2}, {1}}};
  const std::vector<int> parents = bone_parents(m);
  ASSERT_EQ(parents, (std::vector<int>{-1, 2, 0}));
  for (int t = 0; t < 3; ++t) {
    m.at(t, 2)[0] = t == 1 ? 2.0f : 1.0f;  // frame 1: the bone 0 -> 2 stretched to 2
    m.at(t, 1)[0] = m.at(t, 2)[0];
    m.at(t, 1)[1] = 1.0f;                  // 2 -> 1 of length 1, straight up
  }
  keep_lengths(m, Gap{1, 2}, parents, edge_lengths(m, parents, Gap{1, 2}));
  EXPECT_FLOAT_EQ(m.at(1, 2)[0], 1.0f);
  EXPECT_FLOAT_EQ(m.at(1, 1)[0], 1.0f);  // moved with its parent
  EXPECT_FLOAT_EQ(m.at(1, 1)[1], 1.0f);
}

TEST(Stitch, FollowPathMovesTheCentre) {
  const Motion source = chain_take(60);
  const Gap gap{20, 40};
  Motion out = source;
  follow_path(out, source, gap, {{1.0, 5.0f, -2.0f}});  // frame 30
  double cx = 0, cz = 0;
  for (int p = 0; p < out.points; ++p) cx += out.at(30, p)[0], cz += out.at(30, p)[2];
  EXPECT_NEAR(cx / out.points, 5.0, 1e-4);
  EXPECT_NEAR(cz / out.points, -2.0, 1e-4);
  // The pose itself is untouched: the hand stays where it is relative to the hips.
  EXPECT_NEAR(out.at(30, 3)[1] - out.at(30, 0)[1], source.at(30, 3)[1] - source.at(30, 0)[1], 1e-5);
}

}  // namespace
}  // namespace choreo
