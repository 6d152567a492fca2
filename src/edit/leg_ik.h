// Two-bone IK on a leg for one frame: the foot put where it should stand, the knee on the side
// the take bends it to, bone lengths kept. Shared by clean_feet (a whole take, edit/clean_feet.h)
// and FootLock (a stream, edit/foot_lock.h). Torch-free.
#pragma once

#include <cmath>
#include <vector>

#include "motion/body_regions.h"
#include "motion/motion.h"

namespace choreo::ik {

struct V3 {
  double x = 0, y = 0, z = 0;
};
inline V3 operator+(V3 a, V3 b) { return {a.x + b.x, a.y + b.y, a.z + b.z}; }
inline V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
inline V3 operator*(double s, V3 a) { return {s * a.x, s * a.y, s * a.z}; }
inline double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
inline double norm(V3 a) { return std::sqrt(dot(a, a)); }
inline V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }

inline V3 get(const Motion& m, int f, int p) {
  const float* x = m.at(f, p);
  return {x[0], x[1], x[2]};
}

// A leg and the points IK moves on it.
struct LegIk {
  LegChain chain;
  std::vector<char> foot;       // the ankle and every point below it: they move rigidly
  std::vector<char> with_knee;  // the knee and what hangs from it alone: they move with the knee
};
// Throws nothing; `take` needs a skeleton (leg_chains found the chain on it).
LegIk leg_ik(const Motion& take, const LegChain& chain);

// How far frame f's leg may change its reach, 0 (held straight) to 1 (bent): the knee would
// jump 6 cm to take 1 cm off a straight 80 cm leg, so a leg whose knee is within a fifth of the
// shorter bone of its hip-foot line moves its foot about the hip instead (squared: 0.25 at half
// that). One frame's reading;
// bent_of smooths it over a take.
double leg_bent(const Motion& m, int f, const LegChain& c);
std::vector<double> bent_of(const Motion& m, const LegChain& c);

// Puts the leg's ankle at `ankle_to` and points the foot at `toe_to` (the toe's target; ignored
// without a toe or unless turn_foot) on frame f of `take` by two-bone IK, from `original`'s pose
// of that frame; false when the pose has no solution (a zero-length bone). `bend` is the knee's
// bend direction, carried from frame to frame for a straight leg (the normal of its plane);
// `out_of_reach` counts frames whose target lay beyond the leg.
bool place_foot(Motion& take, const Motion& original, int f, const LegIk& leg, V3 ankle_to, V3 toe_to,
                double bent, bool turn_foot, V3& bend, int& out_of_reach);

}  // namespace choreo::ik
