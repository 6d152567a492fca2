#include <gtest/gtest.h>

#include "motion/error.h"
#include "preprocess/windows.h"

namespace choreo {
namespace {

TEST(PreprocessWindowsTest, NoWindowStraddlesTheSplit) {
  const std::vector<int> takes = {1000, 333, 57};
  const int length = 20;
  const WindowSplit s = split_windows(takes, length, 1, 0.2);
  for (const Window& w : s.train)
    ASSERT_LE(w.start + length, split_frame(takes[w.take], 0.2)) << w.take << " " << w.start;
  for (const Window& w : s.validation) {
    ASSERT_GE(w.start, split_frame(takes[w.take], 0.2));
    ASSERT_LE(w.start + length, takes[w.take]);
  }
  // Take 0: train frames [0, 800) give 781 windows, validation [800, 1000) give 181.
  EXPECT_EQ(split_frame(1000, 0.2), 800);
  int train0 = 0, val0 = 0;
  for (const Window& w : s.train) train0 += w.take == 0;
  for (const Window& w : s.validation) val0 += w.take == 0;
  EXPECT_EQ(train0, 781);
  EXPECT_EQ(val0, 181);
  // Take 2 (57 frames): train [0, 46) has 27 windows, validation [46, 57) is too short.
  int val2 = 0;
  for (const Window& w : s.validation) val2 += w.take == 2;
  EXPECT_EQ(val2, 0);
}

TEST(PreprocessWindowsTest, PhrasesDoNotOverlap) {
  const WindowSplit s = split_windows({1000}, 128, 128, 0.2);
  ASSERT_EQ(s.train.size(), 6u);       // 800 / 128
  ASSERT_EQ(s.validation.size(), 1u);  // 200 / 128
  for (size_t i = 0; i < s.train.size(); ++i) EXPECT_EQ(s.train[i].start, int(i) * 128);
  EXPECT_EQ(s.validation[0].start, 800);
}

TEST(PreprocessWindowsTest, ShortTakesGiveNoWindows) {
  const WindowSplit s = split_windows({10, 5}, 11, 1, 0.0);
  EXPECT_TRUE(s.train.empty());
  EXPECT_TRUE(s.validation.empty());
  const WindowSplit all = split_windows({12}, 11, 1, 0.0);
  EXPECT_EQ(all.train.size(), 2u);
  EXPECT_TRUE(all.validation.empty());
}

TEST(PreprocessWindowsTest, RejectsBadArguments) {
  try {
    split_windows({100}, 0, 1, 0.2);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "window length must be at least 1, got 0");
  }
  try {
    split_windows({100}, 10, 1, 1.0);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "validation fraction must be in [0, 1), got 1");
  }
  EXPECT_THROW(split_windows({100}, 10, 0, 0.2), Error);
}

}  // namespace
}  // namespace choreo
