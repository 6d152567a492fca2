// Feet that stay planted: every foot contact (edit/foot_contacts.h) of a take is locked in place
// and each leg follows by analytic two-bone IK, so that a generated dancer's feet no longer slide
// while they stand. What `--clean-feet` does on export, generate, vary, sample and fill.
// Torch-free; works on any take with legs (leg_chains), in its own room.
//
//   CleanFeetReport r = clean_feet(take);        // throws naming "take" when it has no legs
//   CleanFeetReport r = clean_feet(take, {}, "gen/take_000.npy");
//
// Each foot point (ankle, toe) is locked over each of its own contacts at its median position
// there (where a real foot rests, whatever it does as it lands and lifts; the middle of a
// slide). A point that is not locked goes along with the one that is, and the foot keeps the
// turn the take gives it. The foot is carried onto its lock over a ramp of frames
// before the contact and off it over one after (in the air, where the foot moves anyway), by a
// cubic Hermite from where the take has it, its position and velocity continuous, so nothing
// pops; each ramp is long enough that its peak acceleration stays within blend_acceleration of
// the take's 95th-percentile acceleration (from min_blend_seconds up to max_blend_seconds), and
// where two ramps do not fit between contacts, the contacts give up frames at that edge. The
// knee is solved in the plane of the hip, the foot and the take's own knee (its bend direction
// kept), from the frame's own thigh and shin lengths (edit/leg_ik.h); a foot beyond the leg's
// reach is eased toward full extension, and a leg the take holds straight keeps its reach (its
// knee would jump). Only the knee and the foot's points (the ankle and every joint below it)
// change, and only on the frames of a contact and its ramps; every other joint is left exactly
// as it was. A stream, which cannot look ahead, has FootLock (edit/foot_lock.h).
#pragma once

#include <optional>
#include <string>
#include <vector>

#include "edit/foot_contacts.h"
#include "motion/motion.h"

namespace choreo {

struct CleanFeetOptions {
  FootContactOptions contacts;
  double min_blend_seconds = 0.1;
  double max_blend_seconds = 0.5;
  double blend_acceleration = 0.5;  // of the take's 95th-percentile acceleration
  // Only these frames may change (empty: every frame), e.g. a fill's gaps: contacts are cut to
  // them, ramps stay inside them, and a contact that reaches a span's edge is locked where the
  // frame beyond the edge has the foot, so the frames outside stay exactly as they were.
  std::vector<FootContact> spans;
};

struct CleanFeetReport {
  std::vector<LegContacts> legs;  // the contacts that were locked
  int contacts = 0;               // ankle and toe contacts locked, over the legs
  int frames_changed = 0;         // frames on which some point moved
  int out_of_reach = 0;           // leg-frames whose lock lay beyond the leg's reach
  // Foot skating (eval/motion_metrics.h, foot_skating) before and after: mean horizontal speed
  // of the feet while they are down, units per second; null when the take has no named feet.
  std::optional<double> skating_before, skating_after;
  // Accelerations in units/s², of the knee's and the foot's points over the frames around each
  // contact's edges (its ramps and two frames either side): the largest after cleaning, the
  // largest before (a real foot's strike is often several times the take's 95th percentile by
  // itself), and the pop check: the most cleaning raised any of them on any of those frames
  // (after - before, 0 when it raised none; a lock that takes out a capture glitch lowers it).
  // The take's 95th percentile over every point and frame, as it came, to read them against.
  double acceleration_p95 = 0.0;
  double edge_acceleration_added = 0.0;
  double edge_acceleration = 0.0;
  double edge_acceleration_before = 0.0;
};

// Throws choreo::Error naming `what` when the take has no legs (legs_of), or for bad options.
CleanFeetReport clean_feet(Motion& take, const CleanFeetOptions& options = {},
                           const std::string& what = "take");

}  // namespace choreo
