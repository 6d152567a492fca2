// How two dancers dance together, frame by frame and as a few numbers a choreographer reads:
// where the partner stands in the other's frame (distance and bearing), which way she faces
// relative to him, how often their hands are within reach, how often their torsos clash, and how
// closely her travel follows his (the best-lag correlation of their travel speeds). Each measure
// is in the take's unit and seconds, so generated couples are read beside the real couple's
// values (`choreo eval-motion --duet`, bench/duet). Torch-free.
//
//   DuetFrames real = duet_frames(lead, follow);
//   DuetMeasures m = duet_measures(real);
//   PlacementError e = placement_error(duet_frames(lead, generated), real);
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "motion/motion.h"
#include "preprocess/facing.h"

namespace choreo {

// One dancer's place on the floor per frame: the centre of the facing groups (the hips, where a
// take has them; preprocess/facing.h) horizontally, and the facing yaw, unwrapped. The groups are
// found once by the caller (a live stream places every frame with the same ones).
struct DancerPlace {
  std::vector<float> ca, cb;        // horizontal centre in the rotation plane (axes.h: rotation_plane)
  std::vector<float> yaw;           // radians about +up
};
DancerPlace dancer_place(const Motion& take, const FacingGroups& groups);

// The median over frames of a take's vertical extent (its valid points'): the body's height.
float body_height(const Motion& take);

// The place, with what a couple's measures also read: the torso's centre in 3-D, the hands and
// the height. Throws choreo::Error naming `what` when the take has no left/right hips or
// shoulders to face by.
struct DancerTrack : DancerPlace {
  std::vector<Vec3> torso;          // mean of the torso's points (all points without one)
  std::vector<int> hands;           // points named *hand* or *wrist*; may be empty
  float height = 0.0f;              // body_height
};
DancerTrack dancer_track(const Motion& take, const std::string& what);

// Per frame of a couple (both takes the same frame count and fps; throws otherwise).
struct DuetFrames {
  float fps = 30.0f;
  float height = 0.0f;                 // the mean of the two bodies' heights
  std::vector<float> forward, side;    // the follower's centre in the lead's frame (+forward: in
                                       // front of him, +side: his left)
  std::vector<float> facing;           // her yaw minus his, wrapped to (-π, π]
  std::vector<float> torso_distance;   // between the torso centres, 3-D
  std::vector<float> hand_distance;    // the nearest pair of hands (his, hers); empty: no hands
  std::vector<float> lead_speed, follow_speed;  // horizontal travel speed, units/s, smoothed
  int frames() const { return int(forward.size()); }
};
DuetFrames duet_frames(const Motion& lead, const Motion& follow);

// Hands are "within reach" when the nearest pair of hand joints (his, hers) is closer than this
// fraction of the bodies' height: a hand is about 11 % of a body's height, and the joints of two
// clasped hands sit at the wrists, about a hand apart. Torsos "clash" closer than kClashFraction
// of it (8 %).
inline constexpr double kReachFraction = 0.15;
inline constexpr double kClashFraction = 0.08;
// Lags tried for the coupling, either way.
inline constexpr double kCouplingMaxLagSeconds = 1.0;

struct DuetMeasures {
  int frames = 0;
  double distance = 0.0;        // mean horizontal distance between the two centres
  double bearing_deg = 0.0;     // circular mean of where she stands seen from him (0: in front)
  double facing_deg = 0.0;      // mean |her yaw − his| (180: face to face)
  std::optional<double> hand_hold;  // fraction of frames with hands within reach
  double clash = 0.0;           // fraction of frames with torsos closer than kClashFraction·height
  double coupling = 0.0;        // best Pearson correlation of the travel speeds over the lags
  double coupling_lag_s = 0.0;  // at that lag; > 0: she follows him
};
DuetMeasures duet_measures(const DuetFrames& frames);

// Frame by frame over the frames both have: the mean horizontal distance between where the
// follower stands in the lead's frame in `a` and in `b`, and the mean |difference| of her
// relative facing in degrees. Two followers of the same lead, or a follower laid beside another
// lead (the uncoordinated baseline: the real follower of another take).
struct PlacementError {
  double position = 0.0;
  double facing_deg = 0.0;
};
PlacementError placement_error(const DuetFrames& a, const DuetFrames& b);

nlohmann::json to_json(const DuetMeasures& m);
nlohmann::json to_json(const PlacementError& e);

}  // namespace choreo
