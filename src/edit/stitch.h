// The geometry that makes a model's proposal for a gap meet what is known: the frames on either
// side (in position and velocity, so nothing pops), the body's own bone lengths, the rest of the
// body where only a region is made anew, a floor path, and keys. generate/fill.h runs these after
// each model's own method; they work in the room, on any take, and are torch-free.
//
//   Motion out = source;                                // the frames around the gap stay
//   stitch_edges(out, proposal, source, gap);           // the model's frames [S-2, E+1] -> [S, E),
//                                                       // meeting S-1 and E without a pop
//   keep_lengths(out, gap, parents, edge_lengths(source, parents, gap));  // the body's bones
//
// The edge stitch adds to the proposal an offset that is the residual at each edge, carried
// across the gap by a smoothstep, plus the velocity residual at each edge fading out over a few
// frames (t (1 - t/τ)², τ = half the gap): position and velocity are continuous at both
// edges, and far from them the proposal moves as the model made it.
#pragma once

#include <vector>

#include "edit/fill_request.h"
#include "motion/motion.h"

namespace choreo {

// Each point's parent for keeping lengths: the skeleton's, else a tree walked through the
// stick figure's one-point edges (from point 0 of each connected part), else -1 everywhere.
std::vector<int> bone_parents(const Motion& take);

// Each bone's length (the point to its parent, 0 for roots) as `take` has it at `frame`.
std::vector<float> bone_lengths(const Motion& take, const std::vector<int>& parents, int frame);
// ... as the mean of the frames just outside the gap (S - 1 and E, those that exist), for the
// bones that are rigid around the gap (within 5 % over 30 frames either side); 0 for the others
// (a static point's "bone" to a travelling one, markers across a bending joint), which
// keep_lengths leaves alone.
std::vector<float> edge_lengths(const Motion& take, const std::vector<int>& parents, const Gap& gap);

// A proposal for a gap [S, E) covers frames S - 2 .. E + 1 (E - S + 4 frames; frames outside the
// take repeat its first or last). stitch_edges writes it, plus the edge offset (above), into
// out's frames [S, E) for `points` (empty: every point), from the residuals between `source` and
// the proposal at S - 1 and E (positions) and over S - 2..S - 1 and E..E + 1 (velocities). An
// edge outside the take (S = 0, E = frames) has no residual: the other edge's is carried in.
void stitch_edges(Motion& out, const Motion& proposal, const Motion& source, const Gap& gap,
                  const std::vector<int>& points = {});

// Walks root first through frames [S, E): each bone leaving a point in `points` (empty: every
// point) keeps its direction and gets lengths[child]; its subtree moves with it.
void keep_lengths(Motion& out, const Gap& gap, const std::vector<int>& parents,
                  const std::vector<float>& lengths, const std::vector<int>& points = {});

// Only `region` of `made` kept: its frames stand for source frames first, first + 1, ...; every
// other point is the source's, and each part of the region hangs from the source's body where it
// meets it: turned about the vertical by the difference of the two bodies' facing (when the take
// names its left and right) and moved so that its parent point is the source's, with the
// source's bone lengths of that frame. What a region fill and `choreo vary --joints` do.
Motion attach_region(const Motion& made, const Motion& source, int first, const std::vector<int>& region);

// The centre (mean horizontal position of every point) of frames [S, E) follows `path`, joined
// by straight lines to where the source's centre is at S - 1 and E.
void follow_path(Motion& out, const Motion& source, const Gap& gap,
                 const std::vector<PathPoint>& path);

// Moves key.point to key.at at key.frame by FABRIK on the chain of its three nearest ancestors
// (bone lengths kept within the chain's reach, the shortfall shared along it beyond; the joints
// below it move with it), and the frames around it toward it by a
// smooth bump that is 0 at the gap's edges (or at the next key of the same point, or a whole-body
// key). With a
// `region` (empty: the whole body) only its points move and the chain ends where it meets the
// body. A whole-body key is not handled here (the fill makes its frame a known one).
void reach_key(Motion& out, const Gap& gap, const FillKey& key, const std::vector<int>& parents,
               const std::vector<FillKey>& others, const std::vector<int>& region = {});

// The baselines a fill is measured against: each point's straight line from frame S - 1 to E
// (linear), or the same with smoothstep weights (a cross-fade of the two held poses); a gap at
// either end of the take holds the edge frame it has. Only `points` (empty: every point).
enum class Interpolation { Linear, Smooth };
void interpolate_gap(Motion& out, const Gap& gap, Interpolation kind, const std::vector<int>& points = {});

}  // namespace choreo
