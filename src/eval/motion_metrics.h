// How good is generated motion: body integrity, dynamics, stagnation, distance to the source
// phrase, diversity of K samples, FID_k and foot skating, each measured against real reference
// motion. Torch-free; `choreo eval-motion` and the studio call these.
//
//   ReferenceStats ref = reference_stats(real_takes);               // once
//   MotionEvaluation e = evaluate_motion(generated, ref);            // per generated take
//   e.distance_to_source = distance_to_source(generated, source, /*start=*/200);
//   double d = diversity({&a, &b, &c});                              // K >= 2 samples
//   nlohmann::json j = to_json(e);
//
// Every measure is in the take's own unit (positions) and seconds (rates), so generated motion
// must be put back into the room (invert_pipeline) before it is compared with real takes.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <optional>
#include <string>
#include <vector>

#include "eval/kinetic_fid.h"
#include "motion/motion.h"

namespace choreo {

struct MotionEvalOptions {
  // A frame transition is "stagnant" when its mean point speed is below this fraction of the
  // reference's median per-frame mean speed (real dance rarely drops under a tenth of its
  // typical speed for long; a frozen or collapsed generator sits there all the time).
  double stagnation_fraction = 0.1;
  // A bone's spread (std/mean of its length over time) below this is treated as this: real
  // skeletons from BVH have perfectly rigid bones (spread 0), and capture noise alone gives about
  // 0.1 %, so ratios are taken of spreads floored at 0.1 %.
  double spread_floor = 1e-3;
  // A foot is in ground contact when it is within this fraction of the body height above the
  // ground (the take's 5th percentile of foot heights).
  double contact_fraction = 0.05;
  // A joint is the angle at a point between two body edges that meet there, both at least
  // this fraction of the longest edge (fingers and other tiny bones a viewer cannot see are
  // left out). A frame is "off" when some joint lies more than joint_margin_deg outside the
  // reference's range, taken between its joint_quantile and 1 - joint_quantile quantiles.
  double joint_min_bone = 0.1;
  double joint_margin_deg = 10.0;
  double joint_quantile = 0.001;
  KineticOptions kinetic;
};

// Statistics of one take (or, combined, of the reference set).
struct TakeStats {
  int frames = 0;
  std::vector<double> bone_spread;   // per edge: std/mean of its length over time
  std::vector<double> bone_length;   // per edge: mean length
  double mean_bone_spread = 0.0;     // over edges, each floored at spread_floor
  double raw_bone_spread = 0.0;      // over edges, not floored: 0 for a rigid skeleton
  double mean_speed = 0.0;           // per point, units/s
  double mean_acceleration = 0.0;    // units/s²
  double mean_jerk = 0.0;            // units/s³
  double median_frame_speed = 0.0;   // median over transitions of the mean point speed
  std::optional<double> foot_skating;  // mean horizontal foot speed in contact, units/s
  std::optional<double> pfc;           // physical foot contact score (physical_foot_contact)
};

// The angle at b between the edges to a and to c (each a group of points, as in Edge), and the
// range the reference takes it through, in degrees.
struct JointRange {
  std::vector<int> a, b, c;
  double low_deg = 0.0, high_deg = 180.0;
};

struct ReferenceStats {
  int points = 0;
  std::vector<std::string> names;
  std::vector<Edge> edges;            // what body integrity is measured on: the takes' edges
                                      // but those to a point that never moves (Bandai's root)
  std::vector<int> feet;              // points recognised as feet (foot_points)
  TakeStats stats;                    // frame-weighted over the reference takes
  std::vector<JointRange> joints;     // see MotionEvalOptions::joint_min_bone
  KineticFeatures features;
  // FID_k of real against real: the reference's takes split in two halves (every other take;
  // the two halves in time for a single take). What a perfect generator would score, to read
  // every fid_k against. Null when either half has no feature window.
  std::optional<double> fid_k_baseline;
  MotionEvalOptions options;
};

struct MotionEvaluation {
  int frames = 0;
  double bone_length_spread_ratio = 0.0;  // mean bone spread / reference's (1 = as rigid as real)
  // Fraction of frames where some bone is more than 1.5x or less than 1/1.5 of its reference
  // length (a stretched or collapsed limb a viewer sees).
  double bone_off_fraction = 0.0;
  // Fraction of frames where some joint bends beyond anything the reference does (a folded or
  // twisted figure, which fixed bone lengths alone do not rule out); null without joints.
  std::optional<double> joint_off_fraction;
  double speed_ratio = 0.0;
  double acceleration_ratio = 0.0;
  double jerk_ratio = 0.0;
  double stagnation = 0.0;                // fraction of stagnant frame transitions
  std::optional<double> distance_to_source;  // mean per-point error to the source phrase
  std::optional<double> diversity;        // mean pairwise per-point distance of the K samples
  std::optional<double> pose_diversity;   // the same with every frame centred horizontally
  std::optional<double> fid_k;            // null when either side has no feature window
  std::optional<double> fid_k_baseline;   // the reference's real-vs-real fid_k (see above)
  std::optional<double> foot_skating;     // generated, units/s
  std::optional<double> foot_skating_ratio;
  std::optional<double> foot_skating_reference;  // the reference's, units/s
  std::optional<double> pfc;              // generated (lower is better)
  std::optional<double> pfc_reference;    // the reference's
  std::optional<double> pfc_ratio;
  TakeStats stats;                        // the generated take's own numbers
};

// The edges body integrity uses: the motion's edges, else one per skeleton bone.
std::vector<Edge> integrity_edges(const Motion& m);
// Points whose name contains foot, toe, ankle, heel (any case; LTOE/RTOE, LeftFoot, lAnkle,
// Toes_L, LHEL ...); empty when none.
std::vector<int> foot_points(const Motion& m);

// Mean horizontal speed (units/s) of foot_points(m) over the transitions where such a point is
// down (options.contact_fraction); null when the take has no feet. TakeStats::foot_skating.
std::optional<double> foot_skating(const Motion& m, const MotionEvalOptions& options = {});

// EDGE's physical foot contact score (Tseng et al. 2023, "EDGE: Editable Dance Generation from
// Music", PFC): a body whose centre accelerates must have a foot that stands still. Per frame t,
// the pelvis's acceleration (the joint both legs hang from, a stand-in for the centre of mass;
// its upward component clipped at >= 0, as gravity gives an upward push only through a foot),
// divided by its largest over the take, times, for each of the two feet, the slower of its ankle's
// and toe's horizontal speeds; the mean over frames times 10,000. Speeds are in metres per 1/30 s
// as EDGE's are (its 30 fps frame displacements), in the take's unit when the take has none.
// Null for a take without two legs (motion/body_regions.h, leg_chains) or under 3 frames.
std::optional<double> physical_foot_contact(const Motion& m);

TakeStats take_stats(const Motion& m, const std::vector<Edge>& edges, const std::vector<int>& feet,
                     const MotionEvalOptions& options);

// All reference takes must have the same point count (and names, where named). Throws
// choreo::Error (BadArgument) naming the take that differs.
ReferenceStats reference_stats(const std::vector<const Motion*>& takes,
                               const MotionEvalOptions& options = {});

// Throws when `generated` has a different point count from the reference.
MotionEvaluation evaluate_motion(const Motion& generated, const ReferenceStats& reference);

// Mean over frames and points of |generated(t) − source(start + t)|, over the frames both have.
// Throws when the point counts differ or start is outside the source.
double distance_to_source(const Motion& generated, const Motion& source, int start);

// Mean over pairs of takes of their mean per-point distance (over the frames both have).
// Needs at least 2 takes with the same point count. `poses_only`: every frame of every take is
// first centred horizontally (as the models' pipeline does), so that the number says how
// differently the takes move, not where in the room they were captured: real held-out takes
// score mostly their room positions otherwise (Bandai-Namco: 181 in room, far less as poses).
double diversity(const std::vector<const Motion*>& takes, bool poses_only = false);

nlohmann::json to_json(const MotionEvaluation& e);

}  // namespace choreo
