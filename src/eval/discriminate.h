// A classifier two-sample test: can a small classifier tell generated windows of dance from real
// ones? Its held-out accuracy is a realism measure that needs no human eye: 0.5 is chance (the
// two sides are alike), 1.0 gives every fake away. Torch-free; `choreo eval-motion
// --discriminate` and the quality benchmark call it.
//
//   Discrimination d = discriminate(generated_takes, real_takes);
//   d.accuracy;        // held out by take: 0.5 chance, 1 every window told apart
//   d.real_vs_real;    // the same test between two halves of the real takes: the floor
//   d.importance;      // which kinds of feature give the fakes away, by permutation
//
// Windows: 1 s every 0.5 s, at 30 fps (each take resampled), centred on the window's mean hip
// centre and turned so the dancer faces forward at its middle frame (preprocess/facing.h), so
// that where and which way in the room is no clue. Features per point: the mean position and its
// spread over the window (pose), the mean speed and the mean acceleration (dynamics).
// Classifier: one hidden layer of 32 tanh units on standardised features, trained by Adam with
// each class weighed alike. Split by take, never by frame: the takes of each side are dealt
// alternately into two folds (sorted as given), the classifier trained on one fold of both sides
// and tested on the other, and the other way round; the accuracy is the mean of the two.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

struct DiscriminateOptions {
  double window_seconds = 1.0;
  double stride_seconds = 0.5;
  float fps = 30.0f;
  int hidden = 32;
  int epochs = 60;
  uint64_t seed = 1;
};

struct FeatureImportance {
  std::string name;   // "pose", "pose spread", "speed", "acceleration", or a point's name
  double drop = 0.0;  // accuracy lost when this feature group is shuffled across test windows
};

struct Discrimination {
  double accuracy = 0.0;      // mean over the two folds
  int generated_windows = 0, real_windows = 0;  // takes shorter than a window are left out
  std::optional<double> real_vs_real;  // the floor: two halves of the real takes (null: < 4 of 1 s)
  std::vector<FeatureImportance> kinds;   // the four feature kinds, largest drop first
  std::vector<FeatureImportance> points;  // the 5 points whose features give most away
};

// Throws choreo::Error (BadArgument) unless both sides have at least 2 takes with a window each,
// all on the same points (require_same_points), and a way to face (hips or shoulders).
Discrimination discriminate(const std::vector<const Motion*>& generated,
                            const std::vector<const Motion*>& real, const DiscriminateOptions& options = {});

}  // namespace choreo
