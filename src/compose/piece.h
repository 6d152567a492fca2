// A piece: trimmed clips of takes played one after another, each pair joined by a seam where
// the first clip fades into the second over a length the choreographer sets. This is what the
// studio's timeline stitches together (the paper: phrases sampled from the VAE "stitched
// together in the studio to create a cohesive piece"). Torch-free.
//
//   PieceLayout layout = lay_out_piece({{/*take_frames=*/300, 0, 120}, {200, 20, 200}}, {15});
//   // layout.starts = {0, 105}, layout.frames = 285
//   Motion piece = compose_piece({{&a, 0, 120}, {&b, 20, 200}}, {15});
//
// A seam of n frames overlaps the last n frames of clip k with the first n of clip k + 1 and
// cross-fades them (smoothstep weights), after moving clip k + 1 across the floor so that its
// first frame stands where clip k's first seam frame stands (the dancer does not jump), and
// turning it about the vertical so that it faces the way clip k faces there (preprocess/facing.h;
// a body without left/right point names keeps its own yaw). With a 1-frame seam that is clip k's
// last frame.
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

// One clip before its take is loaded: the take's length and the frames [begin, end) used.
struct ClipSpan {
  int take_frames = 0;
  int begin = 0;
  int end = 0;
};

struct PieceLayout {
  std::vector<int> starts;  // the piece frame where each clip begins
  int frames = 0;           // the piece's length
};

// Checks the clips and seams and places the clips. seams[k] joins clip k and clip k + 1, so
// there is one seam fewer than clips. Throws choreo::Error (BadArgument), naming clips and
// seams from 1: no clips; a trim outside its take or empty ("clip 2: frames [40, 30) ..."); a
// seam count that does not match; a seam shorter than 1 frame ("seam 1 must be at least 1
// frame, got 0"); a seam longer than a clip it joins; and two seams of one clip that overlap,
// which would lay its neighbours over each other ("clips 1 and 3 overlap: ...").
PieceLayout lay_out_piece(const std::vector<ClipSpan>& clips, const std::vector<int>& seams);

struct PieceClip {
  const Motion* take = nullptr;
  int begin = 0;
  int end = 0;
};

// The piece as one take: names, edges, skeleton, axes and fps of the first clip. Throws like
// lay_out_piece, and (BadArgument) when a clip's take has other points, another fps or another
// up axis than the first clip's.
Motion compose_piece(const std::vector<PieceClip>& clips, const std::vector<int>& seams);

}  // namespace choreo
