// eval/dtw: alignments checked against sequences whose best alignment is known by hand.
#include <gtest/gtest.h>

#include "eval/dtw.h"
#include "motion/error.h"

namespace choreo {
namespace {

TEST(DtwTest, AStretchedCopyAlignsAtZeroDistance) {
  // b is a with its second value held for three frames: the warp absorbs the hold.
  const std::vector<float> a = {0, 1, 2, 3}, b = {0, 1, 1, 1, 2, 3};
  const DtwAlignment al = align_dtw(a, 4, b, 6, 1);
  EXPECT_EQ(al.pairs, (std::vector<std::pair<int, int>>{{0, 0}, {1, 1}, {1, 2}, {1, 3}, {2, 4}, {3, 5}}));
  EXPECT_DOUBLE_EQ(al.total, 0.0);
}

TEST(DtwTest, TheDistanceCurvePeaksWhereTheDancersDiffer) {
  // Two-dimensional; b differs from a by 5 at frame 2 only.
  const std::vector<float> a = {0, 0, 1, 0, 2, 0, 3, 0, 4, 0};
  const std::vector<float> b = {0, 0, 1, 0, 2, 5, 3, 0, 4, 0};
  const DtwAlignment al = align_dtw(a, 5, b, 5, 2);
  ASSERT_EQ(al.pairs.size(), 5u);
  EXPECT_FLOAT_EQ(al.distance[2], 5.0f);
  EXPECT_FLOAT_EQ(al.distance[0], 0.0f);
  EXPECT_EQ(largest_differences(al, 1, 1), std::vector<int>{2});
  // Moments at least 2 pairs apart: the peak, then one of the ends (its neighbours are too near).
  const std::vector<int> two = largest_differences(al, 2, 2);
  ASSERT_EQ(two.size(), 2u);
  EXPECT_EQ(two[0], 2);
  EXPECT_TRUE(two[1] == 0 || two[1] == 4) << two[1];
  EXPECT_EQ(largest_differences(al, 3, 3).size(), 1u);  // nothing else is 3 pairs from the peak
}

TEST(DtwTest, RefusesEmptyAndHugeSequences) {
  try {
    align_dtw({}, 0, {1}, 1, 1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "time warping needs two non-empty sequences");
  }
  try {
    align_dtw(std::vector<float>(5000), 5000, std::vector<float>(4000), 4000, 1);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "time warping 5000 frames against 4000 needs more than 16000000 cells; compare "
              "shorter takes");
  }
}

}  // namespace
}  // namespace choreo
