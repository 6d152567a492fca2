// The classifier two-sample test (eval/discriminate.h): given the same takes on both sides it
// cannot do better than chance, given takes whose joints are shuffled it tells every window.
#include <gtest/gtest.h>

#include <algorithm>

#include "eval/discriminate.h"
#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {

std::vector<Motion> bandai_takes() {
  std::vector<Motion> takes;
  for (const char* content : {"walk", "run", "dance-short", "kick", "bow", "punch", "slash", "walk-back"})
    for (const char* style : {"normal"})
      takes.push_back(read_motion(test::shared_file(std::string("bandai-namco-1/dataset-1_") + content + "_" + style + "_001.bvh")));
  return takes;
}

std::vector<const Motion*> pointers(const std::vector<Motion>& takes) {
  std::vector<const Motion*> out;
  for (const Motion& t : takes) out.push_back(&t);
  return out;
}

TEST(Discriminate, TheSameTakesOnBothSidesScoreChance) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::vector<Motion> takes = bandai_takes();
  const Discrimination d = discriminate(pointers(takes), pointers(takes));
  EXPECT_NEAR(d.accuracy, 0.5, 0.1);
  EXPECT_EQ(d.generated_windows, d.real_windows);
  ASSERT_TRUE(d.real_vs_real);
  EXPECT_LT(*d.real_vs_real, 0.8);  // two halves of 8 everyday takes: about chance
}

TEST(Discriminate, ShuffledJointsAreToldApartAndThePoseGivesThemAway) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::vector<Motion> real = bandai_takes();
  std::vector<Motion> fakes;
  for (const Motion& t : real) {
    Motion f = t;
    // The points in reverse order, every frame (the hips' points keep theirs, so the facing is
    // found as before): the same motion on a scrambled body.
    const int hips[2] = {t.point_index("UpperLeg_L"), t.point_index("UpperLeg_R")};
    for (int frame = 0; frame < f.frames; ++frame)
      for (int p = 0; p < f.points; ++p) {
        const int q = f.points - 1 - p;
        if (p == hips[0] || p == hips[1] || q == hips[0] || q == hips[1]) continue;
        std::copy_n(t.at(frame, q), 3, f.at(frame, p));
      }
    fakes.push_back(std::move(f));
  }
  const Discrimination d = discriminate(pointers(fakes), pointers(real));
  EXPECT_GT(d.accuracy, 0.95);
  ASSERT_EQ(d.kinds.size(), 4u);
  EXPECT_TRUE(d.kinds.front().name == "pose" || d.kinds.front().name == "pose spread") << d.kinds.front().name;
  EXPECT_EQ(d.points.size(), 5u);
}

TEST(Discriminate, NeedsTwoTakesASideOnTheSamePoints) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::vector<Motion> takes = bandai_takes();
  EXPECT_EQ(test::error_of([&] { discriminate({&takes[0]}, pointers(takes)); }),
            "the classifier test needs at least 2 generated takes of 1 s or more (it holds out whole takes); got 1");
  const Motion other = test::swinging_phrase(60, 5, 30);
  EXPECT_EQ(test::error_of([&] { discriminate({&other, &other}, pointers(takes)); }),
            "a generated take has 5 points, the reference has 22");
}

}  // namespace
}  // namespace choreo
