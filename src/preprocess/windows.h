// Windowing for training: sliding windows of m frames with the next n frames as targets, or
// non-overlapping phrases of l frames, and a split by time that never lets a window straddle the
// train/validation boundary. Windows are start offsets into the prepared data, never copies.
#pragma once

#include <cstdint>
#include <vector>

namespace choreo {

// One window: `take` indexes the list of prepared takes, `start` is the first frame.
struct Window {
  int take = 0;
  int start = 0;
};

struct WindowSplit {
  std::vector<Window> train;
  std::vector<Window> validation;
};

// Each take of `frames_per_take[i]` frames is split by time: its first (1 - val_fraction) is
// training, the rest validation; windows of `length` frames (lookback + predict for the RNN, l
// for phrases) start every `stride` frames and lie wholly on one side.
// The first validation frame is split_frame(frames, val_fraction); a take shorter than `length`
// on a side gives that side no window. Throws choreo::Error (BadArgument) unless length >= 1,
// stride >= 1 and 0 <= val_fraction < 1. Use stride = 1 for the RNN's sliding windows and
// stride = length for non-overlapping phrases.
WindowSplit split_windows(const std::vector<int>& frames_per_take, int length, int stride = 1,
                          double val_fraction = 0.2);

// The first frame of a take's validation part: round(frames * (1 - val_fraction)).
int split_frame(int frames, double val_fraction);

}  // namespace choreo
