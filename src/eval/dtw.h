// Dynamic time warping: the alignment of two sequences of vectors (e.g. two dancers' pose-AE
// latent trajectories) that pairs each frame of one with a frame of the other, in order, at
// the least total distance. The studio's "compare two dancers" draws the distance along it:
// where it peaks, the two dance the same phrase most differently.
//
//   DtwAlignment al = align_dtw(a_codes, a_frames, b_codes, b_frames, /*dims=*/8);
//   for (size_t k = 0; k < al.pairs.size(); ++k) use(al.pairs[k], al.distance[k]);
#pragma once

#include <utility>
#include <vector>

namespace choreo {

struct DtwAlignment {
  std::vector<std::pair<int, int>> pairs;  // (frame of a, frame of b), from (0, 0) to the ends
  std::vector<float> distance;             // Euclidean distance of each pair
  double total = 0.0;                      // sum of `distance`
};

// a: (na, dims), b: (nb, dims), row-major. Steps are (1, 0), (0, 1) or (1, 1). Memory and time
// grow with na · nb. Throws choreo::Error (BadArgument) for an empty sequence, dims < 1 or
// na · nb above 16 million (naming both lengths).
DtwAlignment align_dtw(const std::vector<float>& a, int na, const std::vector<float>& b, int nb,
                       int dims);

// The k pairs of largest distance, at least `min_gap` pairs apart (so one long difference is
// one moment, not k neighbours), largest first; indices into DtwAlignment::pairs.
std::vector<int> largest_differences(const DtwAlignment& alignment, int k, int min_gap);

}  // namespace choreo
