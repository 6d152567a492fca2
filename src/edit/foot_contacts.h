// Foot contacts: on which frames each foot of a take stands on the ground, from the height and the
// speed of its ankle and toe, for clean_feet (edit/clean_feet.h) and anyone who wants the steps.
// Works in the take's own room, unit, up axis and frame rate (thresholds are fractions of the
// leg's length and seconds); torch-free.
//
//   std::vector<LegContacts> legs = detect_foot_contacts(take);   // throws without legs
//   for (const FootContact& c : legs[0].contacts) ...             // frames [c.begin, c.end)
//
// A foot point (ankle or toe) is planted on a frame when it is low, within height_fraction of a
// leg above its ground (the 5th percentile of the heights that kind of point takes, both legs
// pooled), and still, slower than speed_fraction legs per second (or glide_factor times the
// median speed of the take's low foot points, if more). Its contact begins on a frame
// where it is planted and lasts while it stays within release_factor times both thresholds
// (hysteresis: a foot wobbling at a threshold is one contact, not a flicker), up to its last
// planted frame (a lifting foot is let go while it is still slow); gaps shorter than
// min_gap_seconds are closed, then contacts shorter than min_contact_seconds dropped. Each point
// has its own contacts (a heel strikes before the toe comes down and lifts before it), and the
// foot is on the ground while either is.
#pragma once

#include <string>
#include <vector>

#include "motion/body_regions.h"
#include "motion/motion.h"

namespace choreo {

struct FootContactOptions {
  double height_fraction = 0.1;  // of the leg's length (hip to knee to ankle)
  // Legs per second: 0.8 m/s for a 0.8 m leg. A real planted foot moves under 1 cm/s and a real
  // swing that skims the floor at 2-4 m/s; a generated foot that is down glides at 0.4-1 m/s
  // (Bandai-Namco RNN takes: median 0.65 m/s), and it is such feet that this is for.
  double speed_fraction = 1.0;
  // ... or this times the median speed of the take's foot points while they are low, if that is
  // more: real feet that are down stand still (median under 1 cm/s), a generator's glide (CMU
  // salsa RNN takes: 1.9 legs/s), and a glide is what cleaning is for.
  double glide_factor = 1.0;
  double release_factor = 1.5;
  double min_contact_seconds = 0.1;
  double min_gap_seconds = 0.1;
};

struct FootContact {
  int begin = 0;  // first frame on the ground
  int end = 0;    // one past the last
};

struct LegContacts {
  LegChain leg;
  std::vector<int> foot;  // the points that touch the ground: ankle, then toe
  // Per point of `foot`, its contacts in order, none overlapping.
  std::vector<std::vector<FootContact>> planted;
  std::vector<FootContact> contacts;  // the foot's: frames where some point of it is planted
  double leg_length = 0.0;            // mean hip-knee plus knee-ankle, in the take's unit
};

// The q-quantile of `values` (nearest rank; 0 for none): the feet's grounds here, the take's
// acceleration scale in clean_feet.
double quantile(std::vector<double> values, double q);

// The take's legs (motion/body_regions.h, leg_chains), at least one. Throws choreo::Error
// (BadInput) naming `what` when it has none: "gen/take_000.npy: no feet found: ..." with what the
// take has and what it needs (a skeleton with a hip-knee-ankle chain per leg).
std::vector<LegChain> legs_of(const Motion& take, const std::string& what);

// One entry per leg of legs_of (same order). Throws as legs_of does, and for bad options.
std::vector<LegContacts> detect_foot_contacts(const Motion& take, const FootContactOptions& options = {},
                                              const std::string& what = "take");

}  // namespace choreo
