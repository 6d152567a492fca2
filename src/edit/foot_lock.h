// Feet that stay planted in a stream (`choreo live --clean-feet`): FootLock cleans each frame as
// it is made, from the frames before it alone. clean_feet (edit/clean_feet.h) locks a contact at
// its median and ramps onto it before the foot lands, which needs the whole contact; a stream
// sends a frame as soon as it is made, so here a foot is held where it is shown the moment it
// plants and let go with a ramp after it lifts. Torch-free.
//
//   FootLock lock(model.like(), {}, "model.choreo");  // throws choreo::Error without legs
//   lock.apply(chunk);                                // every new chunk, in order
//   lock.reset();                                     // after a cut: the next frame jumps
//
// A foot point (ankle, toe) is planted while it is low and slow by foot_contacts' thresholds
// (edit/foot_contacts.h), its ground the 5th percentile of the heights of the stream's last
// history_seconds and the glide their median low speed, with the same hysteresis. Planting, the
// point is held where the last correction shows it (so it does not jump) and the leg follows by
// two-bone IK (edit/leg_ik.h); the hold never strays more than hold_fraction of a leg from where
// the model puts the foot (a foot the model slides farther is dragged along, not left behind).
// Lifting, the correction it had fades over a smoothstep ramp, as long as it takes at
// release_speed legs per second (min_blend_seconds to max_blend_seconds): velocity continuous
// where the ramp starts and ends. Only the knee and the foot's points change.
#pragma once

#include <deque>
#include <string>
#include <vector>

#include "edit/foot_contacts.h"
#include "edit/leg_ik.h"
#include "motion/motion.h"

namespace choreo {

struct FootLockOptions {
  FootContactOptions contacts;  // the thresholds; the minimum lengths do not apply to a stream
  double history_seconds = 10.0;
  double hold_fraction = 0.25;  // of the leg's length
  double release_speed = 0.5;   // legs per second
  double min_blend_seconds = 0.1;
  double max_blend_seconds = 0.5;
};

class FootLock {
 public:
  // `like`: a take of the stream's points with their skeleton (frames optional). Throws
  // choreo::Error naming `what` when it has no legs (legs_of), and for bad options.
  FootLock(const Motion& like, const FootLockOptions& options = {}, const std::string& what = "take");

  // Cleans `frames`, the stream's next frames (the points of `like`), in place.
  void apply(Motion& frames);
  // Forgets the frames before: the next frame need not follow them (a cut, a new prompt).
  void reset();

  int contacts() const { return contacts_; }          // foot points planted so far
  int out_of_reach() const { return out_of_reach_; }  // frames a hold lay beyond the leg

 private:
  struct Point {
    int index = -1;
    int kind = 0;  // 0 ankle, 1 toe: each kind has its own ground
    bool locked = false;
    ik::V3 lock, offset, released_offset, last_raw;
    bool has_last = false;
    int since_release = 0, ramp = 0;
  };
  struct Leg {
    ik::LegIk ik;
    std::vector<Point> points;  // ankle, then toe when it has one
    ik::V3 bend;
    std::deque<double> bent;  // the last frames' leg_bent
  };

  void clean_frame(Motion& frames, const Motion& raw, int f);
  double weight(const Point& p) const;

  FootLockOptions options_;
  std::vector<Leg> legs_;
  int up_ = 1;
  double leg_length_ = 0;       // from the first frame that has both legs
  std::deque<double> heights_[2];  // per kind, the last history_seconds
  std::deque<double> low_speeds_;
  double ground_[2] = {0, 0};
  double speed_limit_ = 0;
  int contacts_ = 0;
  int out_of_reach_ = 0;
};

}  // namespace choreo
