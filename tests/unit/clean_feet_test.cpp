// Foot contacts (edit/foot_contacts.h) on a synthetic walk with known steps, clean_feet
// (edit/clean_feet.h) on the same walk with sliding feet, the legs of real rigs, and the
// physical foot-contact score (eval/motion_metrics.h).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "edit/clean_feet.h"
#include "edit/foot_lock.h"
#include "edit/foot_contacts.h"
#include "eval/motion_metrics.h"
#include "motion/body_regions.h"
#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {

// The walk: Y up, metres, 30 fps; hips at 0.9 m walking +x at 1 m/s; each foot stands for 0.6 s
// of every 1 s step (the right foot half a step after the left) and swings 1 m forward in 0.4 s.
constexpr float kFps = 30.0f;
constexpr double kStep = 1.0, kStance = 0.6, kSpeed = 1.0, kThigh = 0.45, kShin = 0.45;
enum Joint { kHips, kSpine, kHead, kUpL, kLowL, kFootL, kToeL, kUpR, kLowR, kFootR, kToeR, kJoints };

double smooth(double u) { return u * u * (3 - 2 * u); }

// The ankle of a foot whose steps start `phase` seconds into the take, at time t; `slide` metres
// of sliding forward over each stance (0: planted).
void ankle_at(double t, double phase, double slide, double out[3], bool* standing) {
  const double tau = t - phase;
  const double n = std::floor(tau / kStep), s = tau - n * kStep;
  const double x0 = kSpeed * (n * kStep + phase) + 0.3;
  if (s < kStance) {
    out[0] = x0 + slide * (s / kStance - 0.5);
    out[1] = 0.08;
    *standing = true;
  } else {
    const double u = (s - kStance) / (kStep - kStance);
    const double from = x0 + slide / 2, to = x0 + kSpeed * kStep - slide / 2;
    out[0] = from + (to - from) * smooth(u);
    // Up and away quickly, as a real step clears the floor (foot skating counts a low foot).
    out[1] = 0.08 + 0.3 * std::sin(M_PI * u);
    *standing = false;
  }
  out[2] = 0;
}

// The knee a thigh from the hip and a shin from the ankle, bent forward (+x).
void knee_for(const double hip[3], const double ankle[3], double knee[3]) {
  double d[3] = {ankle[0] - hip[0], ankle[1] - hip[1], ankle[2] - hip[2]};
  const double r = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (double& v : d) v /= r;
  const double along = (kThigh * kThigh - kShin * kShin + r * r) / (2 * r);
  const double out = std::sqrt(std::max(0.0, kThigh * kThigh - along * along));
  double fwd[3] = {1 - d[0] * d[0], -d[0] * d[1], -d[0] * d[2]};  // +x less its part along d
  const double n = std::sqrt(fwd[0] * fwd[0] + fwd[1] * fwd[1] + fwd[2] * fwd[2]);
  for (int k = 0; k < 3; ++k) knee[k] = hip[k] + along * d[k] + out * fwd[k] / n;
}

// The walk over `frames` frames; `truth[leg][f]` says whether that foot stands on frame f.
Motion walk(int frames, double slide, std::vector<std::vector<char>>* truth = nullptr) {
  Motion m(frames, kJoints, kFps);
  m.names = {"Hips", "Spine", "Head", "UpperLeg_L", "LowerLeg_L", "Foot_L", "Toes_L",
             "UpperLeg_R", "LowerLeg_R", "Foot_R", "Toes_R"};
  Skeleton s;
  s.parents = {-1, 0, 1, 0, 3, 4, 5, 0, 7, 8, 9};
  s.offsets.assign(kJoints, Vec3{0, 0, 0});
  m.skeleton = s;
  m.unit = Unit::Metre;
  if (truth) truth->assign(2, std::vector<char>(size_t(frames), 0));
  for (int f = 0; f < frames; ++f) {
    const double t = f / double(kFps);
    const double hips[3] = {kSpeed * t, 1.0, 0};
    auto put = [&](int j, const double p[3]) {
      for (int k = 0; k < 3; ++k) m.at(f, j)[k] = float(p[k]);
    };
    put(kHips, hips);
    const double spine[3] = {hips[0], 1.3, 0}, head[3] = {hips[0] + 0.05, 1.7, 0};
    put(kSpine, spine);
    put(kHead, head);
    for (int leg = 0; leg < 2; ++leg) {
      const double side = leg == 0 ? 0.1 : -0.1;
      const double hip[3] = {hips[0], 0.9, side};
      double ankle[3], knee[3];
      bool standing = false;
      ankle_at(t, leg == 0 ? 0.0 : 0.5, slide, ankle, &standing);
      ankle[2] = side;
      knee_for(hip, ankle, knee);
      const double toe[3] = {ankle[0] + 0.15, ankle[1] - 0.08, side};
      const int base = leg == 0 ? kUpL : kUpR;
      put(base, hip);
      put(base + 1, knee);
      put(base + 2, ankle);
      put(base + 3, toe);
      if (truth) (*truth)[size_t(leg)][size_t(f)] = standing;
    }
  }
  return m;
}

double bone(const Motion& m, int f, int a, int b) {
  const float *p = m.at(f, a), *q = m.at(f, b);
  return std::sqrt((p[0] - q[0]) * (p[0] - q[0]) + (p[1] - q[1]) * (p[1] - q[1]) + (p[2] - q[2]) * (p[2] - q[2]));
}

double accel(const Motion& m, int f, int p) {
  double s = 0;
  for (int k = 0; k < 3; ++k) {
    const double a = (double(m.at(f + 1, p)[k]) - 2.0 * m.at(f, p)[k] + m.at(f - 1, p)[k]) * kFps * kFps;
    s += a * a;
  }
  return std::sqrt(s);
}

TEST(FootContacts, FindsTheStepsOfAWalk) {
  std::vector<std::vector<char>> truth;
  const Motion m = walk(150, 0.0, &truth);
  const std::vector<LegContacts> legs = detect_foot_contacts(m);
  ASSERT_EQ(legs.size(), 2u);
  EXPECT_EQ(legs[0].leg.side, "left");
  EXPECT_EQ(legs[0].leg.ankle, kFootL);
  EXPECT_EQ(legs[0].leg.toe, kToeL);
  EXPECT_EQ(legs[1].leg.knee, kLowR);
  EXPECT_NEAR(legs[0].leg_length, kThigh + kShin, 1e-4);
  for (int leg = 0; leg < 2; ++leg) {
    // The true stances, as runs.
    std::vector<FootContact> want;
    for (int f = 0; f < m.frames; ++f)
      if (truth[size_t(leg)][size_t(f)] && (f == 0 || !truth[size_t(leg)][size_t(f - 1)])) {
        int e = f;
        while (e < m.frames && truth[size_t(leg)][size_t(e)]) ++e;
        want.push_back({f, e});
      }
    const std::vector<FootContact>& got = legs[size_t(leg)].contacts;
    ASSERT_EQ(got.size(), want.size()) << "leg " << leg;
    for (size_t k = 0; k < got.size(); ++k) {
      // The foot slows to a stop and leaves smoothly: a frame or two either side is still planted.
      EXPECT_NEAR(got[k].begin, want[k].begin, 2) << "leg " << leg << " step " << k;
      EXPECT_NEAR(got[k].end, want[k].end, 2) << "leg " << leg << " step " << k;
    }
  }
}

TEST(FootContacts, AnyUpAxisUnitAndFrameRate) {
  std::vector<std::vector<char>> truth;
  const Motion y_up = walk(150, 0.0, &truth);
  // The same walk in centimetres, Z up (y -> z, z -> -y), at 120 fps (every frame repeated
  // 4 times would stall the feet: resample by interpolating instead).
  Motion z(600, kJoints, 120.0f);
  z.names = y_up.names;
  z.skeleton = y_up.skeleton;
  z.up = UpAxis::Z;
  z.unit = Unit::Centimetre;
  for (int f = 0; f < z.frames; ++f) {
    const double src = f / 4.0;
    const int a = std::min(int(src), y_up.frames - 2);
    const double w = src - a;
    for (int p = 0; p < kJoints; ++p) {
      double v[3];
      for (int k = 0; k < 3; ++k) v[k] = (1 - w) * y_up.at(a, p)[k] + w * y_up.at(a + 1, p)[k];
      z.at(f, p)[0] = float(100 * v[0]), z.at(f, p)[1] = float(-100 * v[2]), z.at(f, p)[2] = float(100 * v[1]);
    }
  }
  const auto a = detect_foot_contacts(y_up), b = detect_foot_contacts(z);
  ASSERT_EQ(a.size(), b.size());
  for (size_t leg = 0; leg < a.size(); ++leg) {
    ASSERT_EQ(a[leg].contacts.size(), b[leg].contacts.size());
    for (size_t k = 0; k < a[leg].contacts.size(); ++k) {
      EXPECT_NEAR(b[leg].contacts[k].begin / 4.0, a[leg].contacts[k].begin, 1.0);
      EXPECT_NEAR(b[leg].contacts[k].end / 4.0, a[leg].contacts[k].end, 1.0);
    }
  }
}

TEST(FootContacts, AWobbleAtTheThresholdIsOneContact) {
  Motion m = walk(60, 0.0);
  // Frames 5..12 of the left stance: the foot hops up and down across the height threshold
  // (9 cm for a 0.9 m leg) every other frame, at 7 to 11 cm.
  for (int f = 5; f < 13; ++f)
    for (int p : {kFootL, kToeL}) m.at(f, p)[1] += f % 2 ? 0.11f - 0.08f : 0.07f - 0.08f;
  const auto legs = detect_foot_contacts(m);
  ASSERT_FALSE(legs[0].contacts.empty());
  EXPECT_LE(legs[0].contacts[0].begin, 1);
  EXPECT_GE(legs[0].contacts[0].end, 17);
}

TEST(FootContacts, ATakeWithoutLegsIsAClearError) {
  Motion m(10, 3, 30.0f);  // p0 p1 p2, no skeleton
  EXPECT_EQ(test::error_of([&] { detect_foot_contacts(m, {}, "gen/take_000.npy"); }),
            "gen/take_000.npy: no feet found: cleaning feet needs a skeleton with a hip-knee-ankle "
            "chain for each leg (a BVH take, or one generated from a model trained on BVH); it has "
            "3 points and no skeleton");
  Motion arms = walk(10, 0.0);
  arms.names = {"Hips", "Spine", "Head", "UpperArm_L", "LowerArm_L", "Hand_L", "Finger_L",
                "UpperArm_R", "LowerArm_R", "Hand_R", "Finger_R"};
  EXPECT_NE(test::error_of([&] { CleanFeetReport r = clean_feet(arms, {}, "arms.bvh"); })
                .find("arms.bvh: no feet found: "),
            std::string::npos);
  EXPECT_NE(test::error_of([&] { legs_of(arms, "arms.bvh"); }).find("has no leg named as one"), std::string::npos);
}

TEST(CleanFeet, SlidingFeetStayPlantedWithBonesAndTheRestKept) {
  const Motion sliding = walk(150, /*slide=*/0.15);  // 0.25 m/s while standing
  Motion cleaned = sliding;
  const CleanFeetReport r = clean_feet(cleaned);
  EXPECT_GE(r.contacts, 8);
  ASSERT_TRUE(r.skating_before && r.skating_after);
  EXPECT_GT(*r.skating_before, 0.1);
  EXPECT_LT(*r.skating_after, 0.2 * *r.skating_before) << *r.skating_before << " -> " << *r.skating_after;
  EXPECT_LT(*foot_skating(cleaned), 0.2 * *foot_skating(sliding));
  // A locked foot stands still over most of each contact (all but its ramps in and out).
  for (const LegContacts& leg : r.legs)
    for (const FootContact& c : leg.contacts) {
      int still = 0;
      for (int f = c.begin + 1; f < c.end; ++f) {
        double least = INFINITY;
        for (int p : leg.foot) {
          double d = 0;
          for (int k = 0; k < 3; ++k) d += std::pow(cleaned.at(f, p)[k] - cleaned.at(f - 1, p)[k], 2);
          least = std::min(least, std::sqrt(d));
        }
        still += least < 1e-3;  // a millimetre (30 mm/s) on a 0.9 m leg
      }
      if (c.begin > 0 && c.end < cleaned.frames) EXPECT_GE(still, (c.end - c.begin) / 3) << c.begin << ":" << c.end;
    }
  const std::vector<int>& parents = sliding.skeleton->parents;
  for (int f = 0; f < sliding.frames; ++f) {
    for (int p = 1; p < kJoints; ++p)
      EXPECT_NEAR(bone(cleaned, f, p, parents[size_t(p)]), bone(sliding, f, p, parents[size_t(p)]), 1e-5)
          << "frame " << f << " bone " << p;
    for (int p : {kHips, kSpine, kHead, kUpL, kUpR})
      for (int k = 0; k < 3; ++k) EXPECT_EQ(cleaned.at(f, p)[k], sliding.at(f, p)[k]);  // bit-exact
  }
  // No pop: around each contact's edges cleaning adds to no leg point's acceleration more than
  // 1.5 times the take's 95th percentile (computed here, independently of the report; the walk's
  // own swing, which cleaning does not touch, accelerates at 3 times it).
  std::vector<double> all;
  for (int f = 1; f + 1 < sliding.frames; ++f)
    for (int p = 0; p < kJoints; ++p) all.push_back(accel(sliding, f, p));
  std::sort(all.begin(), all.end());
  const double p95 = all[size_t(0.95 * double(all.size() - 1) + 0.5)];
  EXPECT_NEAR(r.acceleration_p95, p95, 1e-6 * p95);
  double edge = 0;
  for (const LegContacts& leg : r.legs)
    for (const FootContact& c : leg.contacts)
      for (int f : {c.begin, c.end})
        for (int g = f - 20; g <= f + 20; ++g)
          if (g >= 1 && g + 1 < cleaned.frames)
            for (int p : {leg.leg.knee, leg.leg.ankle, leg.leg.toe})
              edge = std::max(edge, accel(cleaned, g, p) - accel(sliding, g, p));
  EXPECT_LE(edge, 1.5 * p95) << "p95 " << p95;
  EXPECT_LE(r.edge_acceleration_added, 1.5 * r.acceleration_p95);
}

TEST(CleanFeet, APlantedWalkBarelyChangesAndFarFramesStayExact) {
  const Motion planted = walk(150, 0.0);
  Motion cleaned = planted;
  const CleanFeetReport r = clean_feet(cleaned);
  double most = 0;
  for (size_t i = 0; i < planted.positions.size(); ++i)
    most = std::max(most, double(std::abs(cleaned.positions[i] - planted.positions[i])));
  EXPECT_LT(most, 0.01);  // under a centimetre: the lock is where the foot already stands
  EXPECT_LE(*r.skating_after, *r.skating_before + 1e-9);
}

TEST(CleanFeet, OnlyTheSpansChange) {
  const Motion sliding = walk(150, 0.15);
  Motion cleaned = sliding;
  CleanFeetOptions o;
  o.spans = {{40, 90}};
  const CleanFeetReport r = clean_feet(cleaned, o);
  EXPECT_GT(r.frames_changed, 0);
  for (int f = 0; f < sliding.frames; ++f)
    if (f < 40 || f >= 90)
      for (int p = 0; p < kJoints; ++p)
        for (int k = 0; k < 3; ++k) ASSERT_EQ(cleaned.at(f, p)[k], sliding.at(f, p)[k]) << f;
  // Inside, the feet slide less than before.
  const Motion in_before = sliding.slice(40, 90), in_after = cleaned.slice(40, 90);
  EXPECT_LT(*foot_skating(in_after), 0.5 * *foot_skating(in_before));
  o.spans = {{40, 200}};
  EXPECT_NE(test::error_of([&] { clean_feet(cleaned, o, "x.bvh"); }).find("span 40:200 is not a range of frames inside x.bvh's 150"),
            std::string::npos);
}

// A stream, fed a frame at a time: FootLock holds the sliding feet from the frames before alone.
TEST(FootLock, AStreamKeepsItsFeetPlantedFrameByFrame) {
  const Motion sliding = walk(150, /*slide=*/0.15);
  FootLock lock(sliding.slice(0, 0));
  Motion streamed = sliding;
  for (int f = 0; f < sliding.frames; ++f) {
    Motion one = sliding.slice(f, f + 1);
    lock.apply(one);
    std::copy(one.positions.begin(), one.positions.end(), streamed.at(f, 0));
  }
  EXPECT_GE(lock.contacts(), 8);
  // Less than clean_feet's 0.2x: a stream cannot ramp onto a hold before the foot lands, so each
  // landing settles over a few frames, and it lets go when the foot starts to lift.
  EXPECT_LT(*foot_skating(streamed), 0.6 * *foot_skating(sliding))
      << *foot_skating(sliding) << " -> " << *foot_skating(streamed);
  const std::vector<int>& parents = sliding.skeleton->parents;
  for (int f = 0; f < sliding.frames; ++f) {
    for (int p = 1; p < kJoints; ++p)
      EXPECT_NEAR(bone(streamed, f, p, parents[size_t(p)]), bone(sliding, f, p, parents[size_t(p)]), 1e-5)
          << "frame " << f << " bone " << p;
    for (int p : {kHips, kSpine, kHead, kUpL, kUpR})
      for (int k = 0; k < 3; ++k) EXPECT_EQ(streamed.at(f, p)[k], sliding.at(f, p)[k]);
  }
  // No pop as a held foot is let go: what holding adds to a leg point's acceleration stays
  // within 1.5 times the walk's 95th percentile.
  std::vector<double> all;
  for (int f = 1; f + 1 < sliding.frames; ++f)
    for (int p = 0; p < kJoints; ++p) all.push_back(accel(sliding, f, p));
  std::sort(all.begin(), all.end());
  const double p95 = all[size_t(0.95 * double(all.size() - 1) + 0.5)];
  double added = 0;
  for (int f = 1; f + 1 < sliding.frames; ++f)
    for (int p : {kLowL, kFootL, kToeL, kLowR, kFootR, kToeR})
      added = std::max(added, accel(streamed, f, p) - accel(sliding, f, p));
  EXPECT_LE(added, 1.5 * p95) << "p95 " << p95;
  // After a reset nothing is held: a frame far away is sent as it is.
  lock.reset();
  Motion far = sliding.slice(0, 1);
  for (float& v : far.positions) v += 5.0f;
  const Motion before = far;
  lock.apply(far);
  EXPECT_EQ(far.positions, before.positions);
}

TEST(FootLock, AStreamWithoutLegsIsAClearError) {
  Motion markers(1, 3, 30.0f);
  markers.names = {"a", "b", "c"};
  EXPECT_NE(test::error_of([&] { FootLock lock(markers, {}, "m.choreo"); }).find("m.choreo: no feet found"),
            std::string::npos);
}

TEST(LegChains, RealRigs) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion bandai = read_motion(test::shared_file("bandai-namco-1/dataset-1_walk_normal_001.bvh"));
  auto legs = leg_chains(bandai);
  ASSERT_EQ(legs.size(), 2u);
  EXPECT_EQ(bandai.names[size_t(legs[0].hip)], "UpperLeg_L");
  EXPECT_EQ(bandai.names[size_t(legs[0].knee)], "LowerLeg_L");
  EXPECT_EQ(bandai.names[size_t(legs[0].ankle)], "Foot_L");
  EXPECT_EQ(bandai.names[size_t(legs[0].toe)], "Toes_L");
  EXPECT_EQ(bandai.names[size_t(legs[1].ankle)], "Foot_R");
  const Motion cmu = read_motion(test::shared_file("cmu-salsa/60_02_scaled.bvh"));
  legs = leg_chains(cmu);
  ASSERT_EQ(legs.size(), 2u);
  EXPECT_EQ(cmu.names[size_t(legs[0].hip)], "lThigh");
  EXPECT_EQ(cmu.names[size_t(legs[0].knee)], "lShin");
  EXPECT_EQ(cmu.names[size_t(legs[0].ankle)], "lFoot");
  EXPECT_EQ(legs[0].toe, -1);
  EXPECT_EQ(cmu.names[size_t(legs[1].ankle)], "rFoot");
  EXPECT_TRUE(leg_chains(read_motion(test::shared_file("mariel/mariel_selected_15x2000.json"))).empty());
}

// A real walk (Bandai-Namco, 30 fps, centimetres) and real salsa (CMU, 120 fps, its own unit):
// steps are found, cleaning keeps the bones and every joint above the legs, and adds no pop.
TEST(CleanFeet, RealTakes) {
  CHOREO_REQUIRE_SHARED_DATA();
  for (const char* file : {"bandai-namco-1/dataset-1_walk_normal_001.bvh", "cmu-salsa/60_02_scaled.bvh"}) {
    SCOPED_TRACE(file);
    const Motion take = read_motion(test::shared_file(file));
    Motion cleaned = take;
    const CleanFeetReport r = clean_feet(cleaned, {}, file);
    const double seconds = take.duration_seconds();
    EXPECT_GT(r.contacts, seconds * 0.5);  // a walk and a dance both step at least every 2 s
    ASSERT_TRUE(r.skating_before && r.skating_after);
    // Real feet already stand still: cleaning takes off what capture noise and pivots add (PFC),
    // and foot skating, which counts a swing that skims the floor too, stays about where it was.
    EXPECT_LT(*physical_foot_contact(cleaned), *physical_foot_contact(take));
    EXPECT_LT(*r.skating_after, 1.05 * *r.skating_before);
    EXPECT_LE(r.edge_acceleration_added, 1.5 * r.acceleration_p95);
    // What may move: each knee, each ankle and what hangs below it.
    const std::vector<int>& parents = take.skeleton->parents;
    std::vector<char> leg(size_t(take.points), 0);
    for (const LegContacts& l : r.legs) {
      leg[size_t(l.leg.knee)] = leg[size_t(l.leg.ankle)] = 1;
      for (int p = l.leg.ankle + 1; p < take.points; ++p)
        if (parents[size_t(p)] >= 0 && leg[size_t(parents[size_t(p)])] && parents[size_t(p)] != l.leg.knee) leg[size_t(p)] = 1;
    }
    for (int f = 0; f < take.frames; ++f)
      for (int p = 0; p < take.points; ++p) {
        if (parents[size_t(p)] >= 0) {
          const double before = bone(take, f, p, parents[size_t(p)]);
          ASSERT_NEAR(bone(cleaned, f, p, parents[size_t(p)]), before, 1e-4 * (1 + before)) << f << " " << p;
        }
        if (!leg[size_t(p)])
          for (int k = 0; k < 3; ++k) ASSERT_EQ(cleaned.at(f, p)[k], take.at(f, p)[k]) << take.names[size_t(p)];
      }
  }
}

TEST(PhysicalFootContact, StillFeetScoreNothingSlidingFeetScore) {
  const Motion planted = walk(150, 0.0), sliding = walk(150, 0.15);
  // Hips walking at a constant speed do not accelerate: a bob makes them push.
  auto bob = [](Motion m) {
    for (int f = 0; f < m.frames; ++f)
      for (int p = 0; p < m.points; ++p) m.at(f, p)[1] += float(0.02 * std::sin(2 * M_PI * 2 * f / kFps));
    return m;
  };
  const auto a = physical_foot_contact(bob(planted)), b = physical_foot_contact(bob(sliding));
  ASSERT_TRUE(a && b);
  EXPECT_GT(*b, *a);
  EXPECT_GT(*b, 0.0);
  EXPECT_FALSE(physical_foot_contact(Motion(10, 3, 30.0f)).has_value());
}

}  // namespace
}  // namespace choreo
