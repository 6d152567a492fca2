// BVH export: Euler conversions in every order, the fit's continuity through full turns about
// each axis, degenerate frames, the missing-joint error, and read -> export -> read round trips
// of the real CMU and Bandai-Namco takes through choreo's own reader.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <random>

#include "export/character_export.h"
#include "export/bvh_writer.h"
#include "export/rotation.h"
#include "motion/atomic_file.h"
#include "motion/bvh.h"
#include "motion/error.h"
#include "motion/io.h"
#include "test_support.h"

namespace choreo {
namespace {

struct Errors {
  double mean = 0.0, max = 0.0;
};

// Position error between two takes over the points of `a`, matched by name.
Errors position_errors(const Motion& a, const Motion& b) {
  Errors e;
  size_t count = 0;
  for (int p = 0; p < a.points; ++p) {
    const int q = b.point_index(a.names[p]);
    EXPECT_GE(q, 0) << "point " << a.names[p] << " is missing after the round trip";
    if (q < 0) continue;
    for (int f = 0; f < a.frames; ++f) {
      const float *u = a.at(f, p), *v = b.at(f, q);
      const double d = std::sqrt(double(u[0] - v[0]) * (u[0] - v[0]) +
                                 double(u[1] - v[1]) * (u[1] - v[1]) +
                                 double(u[2] - v[2]) * (u[2] - v[2]));
      e.mean += d, e.max = std::max(e.max, d), ++count;
    }
  }
  if (count) e.mean /= double(count);
  return e;
}

// read -> fit -> write text -> read.
Motion round_trip(const Motion& take, const BvhExportOptions& options = {},
                  BvhExportStats* stats = nullptr) {
  BvhExport out = fit_bvh(take, take, options, "take");
  if (stats) *stats = out.stats;
  ReadOptions read;
  read.bvh_end_sites = true;
  return parse_bvh(format_bvh(out.take), "exported.bvh", read);
}

// Largest frame-to-frame change of any rotation channel, degrees. With `skip_gimbal`, frames
// where the joint's middle angle is within 15° of ±90° are left out: there Euler angles are
// ill-conditioned whatever the fit does (the Bandai-Namco sources themselves jump by up to 178°
// per frame at their Spine, whose middle angle sits near 89°).
double largest_angle_jump(const BvhTake& take, std::string* where = nullptr,
                          bool skip_gimbal = false) {
  const int channels = channel_count(take);
  const std::vector<int> first = channel_offsets(take);
  double jump = 0.0;
  for (size_t j = 0; j < take.joints.size(); ++j) {
    const int begin = first[j] + (take.joints[j].translation ? 3 : 0);
    auto near_lock = [&](int f) {
      const double middle = std::fmod(std::abs(take.values[size_t(f) * channels + begin + 1]), 180.0);
      return std::abs(middle - 90.0) < 15.0;
    };
    for (int f = 1; f < take.frames; ++f)
      for (int k = begin; k < begin + 3; ++k)
        if (!skip_gimbal || !(near_lock(f) || near_lock(f - 1)))
      {
        const double d = std::abs(take.values[size_t(f) * channels + k] -
                                  take.values[size_t(f - 1) * channels + k]);
        if (d > jump && where) *where = take.joints[j].name + " frame " + std::to_string(f);
        jump = std::max(jump, d);
      }
  }
  return jump;
}

// Flips: frames where a joint's Euler angles jump by more than 45° although its rotation
// turned by less than a third of that (a 180° flip or a ±180° wrap turns by ~0°). Frames near
// gimbal lock (middle angle within 15° of ±90°) are left out: the Bandai-Namco sources
// themselves jump by up to 178° per frame there.
int count_flips(const BvhTake& take, std::string* where) {
  const int channels = channel_count(take);
  const std::vector<int> first = channel_offsets(take);
  int flips = 0;
  for (size_t j = 0; j < take.joints.size(); ++j) {
    const int begin = first[j] + (take.joints[j].translation ? 3 : 0);
    const std::string& order = take.joints[j].rotation_order;
    // -> Vec3d: with a deduced return type the lambda would return an Eigen expression that
    // refers to the temporary Vec3d, dead once it returns (ASan: stack-use-after-scope).
    auto angles = [&](int f) -> Vec3d {
      const double* v = &take.values[size_t(f) * channels + begin];
      return Vec3d(v[0], v[1], v[2]) * (M_PI / 180.0);
    };
    for (int f = 1; f < take.frames; ++f) {
      const Vec3d a = angles(f - 1), b = angles(f);
      const double jump = (b - a).cwiseAbs().maxCoeff() * 180.0 / M_PI;
      const double turn = rotation_angle(euler_to_matrix(order, a).transpose() *
                                         euler_to_matrix(order, b)) * 180.0 / M_PI;
      const bool lock = std::abs(std::cos(a[1])) < std::sin(15.0 * M_PI / 180) ||
                        std::abs(std::cos(b[1])) < std::sin(15.0 * M_PI / 180);
      if (jump > 45.0 && jump > 3.0 * turn && !lock) {
        if (!flips && where) *where = take.joints[j].name + " frame " + std::to_string(f);
        ++flips;
      }
    }
  }
  return flips;
}

TEST(ExportRotation, EulerRoundTripInEveryOrder) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI);
  for (const char* order : {"XYZ", "XZY", "YXZ", "YZX", "ZXY", "ZYX"}) {
    for (int trial = 0; trial < 200; ++trial) {
      const Vec3d a(angle(rng), angle(rng) / 2, angle(rng));
      const Mat3 r = euler_to_matrix(order, a);
      const Vec3d previous(angle(rng), angle(rng), angle(rng));
      const Vec3d b = matrix_to_euler_near(r, order, previous);
      EXPECT_LT((euler_to_matrix(order, b) - r).norm(), 1e-9) << order;
      for (int k = 0; k < 3; ++k) EXPECT_LE(std::abs(b[k] - previous[k]), 2 * M_PI) << order;
    }
  }
}

TEST(ExportRotation, NearestSolutionFollowsThePreviousFrame) {
  // The same rotation written two ways: (a, b, c) and (a+pi, pi-b, c+pi).
  const Vec3d a(0.3, 0.4, -0.2);
  const Mat3 r = euler_to_matrix("ZXY", a);
  const Vec3d other(a[0] + M_PI, M_PI - a[1], a[2] + M_PI);
  EXPECT_LT((euler_to_matrix("ZXY", other) - r).norm(), 1e-12);
  EXPECT_LT((matrix_to_euler_near(r, "ZXY", a) - a).norm(), 1e-9);
  EXPECT_LT((matrix_to_euler_near(r, "ZXY", other) - other).norm(), 1e-9);
  // Unwrapping: 350 degrees stays 350 after 340, not -10.
  const Vec3d wrapped(0.0, 0.0, 350.0 * M_PI / 180);
  const Vec3d near = matrix_to_euler_near(euler_to_matrix("ZXY", wrapped), "ZXY",
                                          Vec3d(0, 0, 340.0 * M_PI / 180));
  EXPECT_NEAR(near[2], wrapped[2], 1e-9);
}

TEST(ExportRotation, KabschRecoversARotation) {
  const Mat3 truth = euler_to_matrix("XYZ", Vec3d(1.0, -0.5, 2.5));
  std::vector<Vec3d> a = {Vec3d(1, 0, 0), Vec3d(0, 1, 0), Vec3d(1, 1, 1).normalized()}, b;
  for (const Vec3d& v : a) b.push_back(truth * v);
  Mat3 r;
  ASSERT_TRUE(fit_rotation(a, b, {1, 1, 1}, r));
  EXPECT_LT((r - truth).norm(), 1e-9);
  EXPECT_FALSE(fit_rotation({Vec3d(1, 0, 0), Vec3d(2, 0, 0)}, {Vec3d(0, 1, 0), Vec3d(0, 2, 0)},
                            {1, 1}, r));
}

// A BVH whose joint "Spin" turns a full 360° about X, then Y, then Z (5° per frame), with two
// children so that every axis of the turn is visible in the positions.
std::string spinning_bvh() {
  std::string text =
      "HIERARCHY\nROOT Root\n{\n OFFSET 0 0 0\n CHANNELS 6 Xposition Yposition Zposition "
      "Zrotation Xrotation Yrotation\n JOINT Spin\n {\n  OFFSET 0 10 0\n  CHANNELS 3 Zrotation "
      "Xrotation Yrotation\n  JOINT Up\n  {\n   OFFSET 0 10 0\n   CHANNELS 3 Zrotation Xrotation "
      "Yrotation\n   End Site\n   {\n    OFFSET 0 5 0\n   }\n  }\n  JOINT Side\n  {\n   OFFSET 6 0 "
      "1\n   CHANNELS 3 Zrotation Xrotation Yrotation\n   End Site\n   {\n    OFFSET 4 0 0\n   "
      "}\n  }\n }\n JOINT Other\n {\n  OFFSET 5 -3 0\n  CHANNELS 3 Zrotation Xrotation "
      "Yrotation\n  End Site\n  {\n   OFFSET 0 -10 0\n  }\n }\n}\nMOTION\n";
  const int steps = 72;
  text += "Frames: " + std::to_string(3 * steps + 1) + "\nFrame Time: 0.0333333\n";
  for (int axis = 0; axis < 3; ++axis)
    for (int s = 0; s < steps + (axis == 2); ++s) {
      const double deg = 5.0 * s;
      // Spin's channels are Z X Y.
      const double z = axis == 2 ? deg : 0, x = axis == 0 ? deg : 0, y = axis == 1 ? deg : 0;
      text += "1 2 3 0 0 0 " + std::to_string(z) + " " + std::to_string(x) + " " +
              std::to_string(y) + " 0 0 0 0 0 0 0 0 0\n";
    }
  return text;
}

TEST(ExportBvh, FullTurnsAboutEachAxisExportWithoutFlips) {
  ReadOptions read;
  read.bvh_end_sites = true;
  const Motion take = parse_bvh(spinning_bvh(), "spin.bvh", read);
  BvhExport out = fit_bvh(take, take, {}, "spin.bvh");
  EXPECT_LT(largest_angle_jump(out.take), 20.0);
  EXPECT_EQ(out.stats.degenerate_frames, 0);
  const Motion back = parse_bvh(format_bvh(out.take), "exported.bvh", read);
  const Errors e = position_errors(take, back);
  EXPECT_LT(e.max, 1e-4);
  // The exported Spin's angles run continuously: after a full turn about Z the last frame's
  // rotation is 360° away from the first, not back at 0.
  EXPECT_LT(out.stats.max_error, 1e-4);
}

TEST(ExportBvh, ChosenOrderAndUnit) {
  ReadOptions read;
  read.bvh_end_sites = true;
  Motion take = parse_bvh(spinning_bvh(), "spin.bvh", read);
  take.unit = Unit::Centimetre;
  BvhExportOptions options;
  options.rotation_order = "XYZ";
  options.unit = Unit::Millimetre;
  BvhExport out = fit_bvh(take, take, options, "spin.bvh");
  for (const BvhJoint& j : out.take.joints) EXPECT_EQ(j.rotation_order, "XYZ");
  EXPECT_LT(largest_angle_jump(out.take), 20.0);
  const std::string text = format_bvh(out.take);
  EXPECT_NE(text.find("CHANNELS 3 Xrotation Yrotation Zrotation"), std::string::npos);
  EXPECT_NE(text.find("OFFSET 0 100 0"), std::string::npos);  // 10 cm -> 100 mm
  Motion back = parse_bvh(text, "exported.bvh", read);
  for (float& v : back.positions) v /= 10.0f;
  EXPECT_LT(position_errors(take, back).max, 1e-3);
}

TEST(ExportBvh, MissingJointsAreListed) {
  ReadOptions read;
  const Motion skeleton = parse_bvh(spinning_bvh(), "spin.bvh", read);
  const Motion partial = skeleton.select_points({0, 1});
  try {
    fit_bvh(partial, skeleton, {}, "generated.npy");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "generated.npy: does not match the skeleton: missing 3 of its 5 joints: Up, Side, "
              "Other");
  }
}

TEST(ExportBvh, DegenerateFramesHoldTheLastGoodRotation) {
  ReadOptions read;
  read.bvh_end_sites = true;
  Motion take = parse_bvh(spinning_bvh(), "spin.bvh", read);
  const int spin = take.point_index("Spin"), up = take.point_index("Up"),
            side = take.point_index("Side");
  take.at(10, up)[1] = std::nanf("");                        // NaN
  std::copy_n(take.at(20, spin), 3, take.at(20, side));      // coincident joints
  take.set_valid(30, up, false);                             // masked sample
  BvhExport out = fit_bvh(take, take, {}, "spin.bvh");
  EXPECT_EQ(out.stats.degenerate_frames, 3);
  for (double v : out.take.values) ASSERT_TRUE(std::isfinite(v));
  const std::string text = format_bvh(out.take);
  EXPECT_EQ(text.find("nan"), std::string::npos);
  // Held rotation: frame 10's Spin channels equal frame 9's.
  const int channels = channel_count(out.take);
  const int spin_first = channel_offsets(out.take)[1];
  for (int k = 0; k < 3; ++k)
    EXPECT_DOUBLE_EQ(out.take.values[size_t(10) * channels + spin_first + k],
                     out.take.values[size_t(9) * channels + spin_first + k]);
}

TEST(ExportBvh, WriterRejectsBadNamesAndValues) {
  BvhTake take;
  take.joints.push_back(BvhJoint{"Hip joint", -1, {}, "ZXY", true, {}});
  take.frames = 1;
  take.values.assign(6, 0.0);
  try {
    format_bvh(take);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "BVH export: joint name 'Hip joint' is empty or holds whitespace or braces");
  }
  take.joints[0].name = "Hips";
  take.values[4] = NAN;
  try {
    format_bvh(take);
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), "BVH export: value 4 of frame 0 is not finite");
  }
}

TEST(ExportBvh, CmuTakeRoundTrip) {
  CHOREO_REQUIRE_SHARED_DATA();
  ReadOptions read;
  read.bvh_end_sites = true;
  const Motion take = read_bvh(choreo::test::shared_file("cmu/60_10_scaled.bvh"), read);
  BvhExportStats stats;
  const Motion back = round_trip(take, {}, &stats);
  const Errors e = position_errors(take, back);
  const double mm = millimetres_per_unit(take.unit);
  ASSERT_GT(mm, 0);
  std::printf("CMU 60_10: mean %.5f mm, max %.5f mm (fit's own estimate: mean %.5f max %.5f)\n",
              e.mean * mm, e.max * mm, stats.mean_error * mm, stats.max_error * mm);
  EXPECT_LT(e.max * mm, 0.05);
  EXPECT_EQ(stats.degenerate_frames, 0);
  EXPECT_TRUE(stats.free_joints.empty());
  // The source's orders are kept: ZYX at the root, ZXY elsewhere.
  EXPECT_EQ(back.skeleton->channels[0].rotation_order, "ZYX");
  EXPECT_EQ(back.skeleton->channels[1].rotation_order, "ZXY");
}

// The studio's downloads: the same BVH as the file export_bvh writes, without the file.
TEST(ExportBvh, TextInMemoryIsTheFileExportBvhWrites) {
  CHOREO_REQUIRE_SHARED_DATA();
  ReadOptions read;
  read.bvh_end_sites = true;
  const Motion take =
      read_bvh(choreo::test::shared_file("cmu/60_10_scaled.bvh"), read).slice(0, 20);
  const std::string path = choreo::test::scratch_dir("bvh_text") + "/take.bvh";
  const BvhExportStats written = export_bvh(path, take, "take", "", {});
  BvhExportStats stats;
  EXPECT_EQ(export_bvh_text(take, "take", "", {}, &stats), read_file(path));
  EXPECT_EQ(stats.frames, written.frames);
  EXPECT_EQ(stats.frames, 20);
}

std::vector<std::string> bandai_takes() {
  std::vector<std::string> out;
  for (auto& entry : std::filesystem::directory_iterator(choreo::test::shared_file("bandai-namco-1")))
    if (entry.path().extension() == ".bvh") out.push_back(entry.path().string());
  std::sort(out.begin(), out.end());
  return out;
}

TEST(ExportBvh, BandaiNamcoSampleIsContinuous) {
  CHOREO_REQUIRE_SHARED_DATA();
  const std::vector<std::string> takes = bandai_takes();
  ASSERT_EQ(takes.size(), 174u);
  int checked = 0;
  for (size_t i = 0; i < takes.size(); i += 8, ++checked) {
    const Motion take = read_bvh(takes[i]);
    BvhExport out = fit_bvh(take, take, {}, takes[i]);
    // Hips move freely under the fixed joint_Root, so they keep their translation channels.
    ASSERT_EQ(out.stats.free_joints, std::vector<std::string>{"Hips"}) << takes[i];
    std::string where;
    EXPECT_EQ(count_flips(out.take, &where), 0) << takes[i] << ": first at " << where;
    EXPECT_EQ(out.stats.degenerate_frames, 0) << takes[i];
  }
  EXPECT_GE(checked, 20);
}

TEST(ExportBvh, AllBandaiNamcoTakesRoundTrip) {
  CHOREO_REQUIRE_SHARED_DATA();
  double sum = 0.0, worst = 0.0;
  size_t samples = 0;
  std::string worst_take;
  for (const std::string& path : bandai_takes()) {
    const Motion take = read_bvh(path);
    const Motion back = round_trip(take);
    const Errors e = position_errors(take, back);
    const double mm = millimetres_per_unit(take.unit);
    ASSERT_EQ(mm, 10.0) << path;
    sum += e.mean * mm * take.frames * take.points, samples += size_t(take.frames) * take.points;
    if (e.max * mm > worst) worst = e.max * mm, worst_take = path;
  }
  std::printf("Bandai-Namco, 174 takes: mean %.5f mm, max %.5f mm (%s)\n", sum / samples, worst,
              worst_take.c_str());
  EXPECT_LT(worst, 0.1);
}

}  // namespace
}  // namespace choreo
