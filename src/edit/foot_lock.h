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
// A foot is down while its ankle or toe is low and slow by foot_contacts' thresholds
// (edit/foot_contacts.h), each kind's ground the 5th percentile of the heights of the stream's
// last history_seconds and the glide their median low speed, with the same hysteresis; the first
// half second only reads. The foot moves as one (it keeps the turn the model gives it).
// Planting, it is held where it is shown, the hold settling along the floor from the speed it was
// shown moving at (at most a quarter of the planted speed) over settle_seconds, not stopping in
// one frame; the leg follows by two-bone IK (edit/leg_ik.h), the knee's correction changing by
// at most max_knee_step of a leg per 1/30 s (a stream cannot see a leg about to swing through
// straight). A hold the model's foot leaves by more than hold_fraction of a leg is let go
// (dragged along, it kept the leg stretched and snapped the knee). Letting go follows a cubic
// Hermite from the hold's offset and speed to none, long enough that its peak acceleration stays
// within blend_acceleration of the stream's 95th-percentile foot acceleration (min_blend_seconds
// to max_blend_seconds): position and velocity continuous. Only the knee and the foot's points
// change.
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
  double hold_fraction = 0.25;       // of the leg's length
  double settle_seconds = 0.05;      // a hold's speed falls by 1/e over this
  double max_knee_step = 0.02;       // of the leg's length per 1/30 s
  double blend_acceleration = 0.5;   // of the stream's 95th-percentile foot acceleration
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

  int contacts() const { return contacts_; }          // holds begun so far
  int out_of_reach() const { return out_of_reach_; }  // frames a hold lay beyond the leg

 private:
  struct Point {  // a point of a foot that can stand on the ground
    int index = -1;
    int kind = 0;  // 0 ankle, 1 toe: each kind has its own ground
    ik::V3 last_raw, before_last_raw;
  };
  struct Leg {  // the foot moves as one (it keeps the turn the model gives it): one hold
    ik::LegIk ik;
    std::vector<Point> points;  // ankle, then toe when it has one
    bool locked = false;
    ik::V3 lock, glide;  // the ankle's hold and how fast it still moves (units/s)
    ik::V3 offset;       // the correction now: where the ankle is taken, less the model's
    ik::V3 released_offset, released_slope;  // the ramp off a hold starts from these
    int since_release = 0, ramp = 0;
    ik::V3 shown, shown_velocity, last_shown_at;  // the ankle as the last frame showed it
    ik::V3 bend;
    std::deque<double> bent;  // the last frames' leg_bent
    ik::V3 knee_correction;   // the last frame's: where the knee was shown, less the model's
    int frames_seen = 0;
  };

  void clean_frame(Motion& frames, const Motion& raw, int f);
  void limit_knee(Motion& frames, const Motion& raw, int f, Leg& leg, ik::V3 target, double fps);

  FootLockOptions options_;
  std::vector<Leg> legs_;
  int up_ = 1;
  double leg_length_ = 0;       // from the first frame that has both legs
  std::deque<double> heights_[2];  // per kind, the last history_seconds
  std::deque<double> low_speeds_;
  std::deque<double> accelerations_;  // the feet's, the last history_seconds
  double ground_[2] = {0, 0};
  double speed_limit_ = 0;
  int contacts_ = 0;
  int out_of_reach_ = 0;
};

}  // namespace choreo
