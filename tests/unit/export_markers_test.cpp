// Marker -> joint mapping: a synthetic 53-marker take built around the joints of the real CMU
// take (so the true joint centres are known), the BVH fit of the derived skeleton, the
// Plug-in-Gait lower-body variant, and the exact missing-marker error text.
#include "export/marker_skeleton.h"

#include <gtest/gtest.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>

#include "export/bvh_export.h"
#include "motion/bvh.h"
#include "motion/error.h"
#include "motion/presets.h"
#include "test_support.h"

namespace choreo {
namespace {

using V3 = Eigen::Vector3d;

// The paper's 53 markers placed around the CMU skeleton's joints: each marker group the mapping
// averages is symmetric about its joint, so the derived centres equal the CMU joints.
Motion markers_from_cmu(const Motion& cmu) {
  const auto& names = vicon53_preset().names;
  Motion m(cmu.frames, int(names.size()), cmu.fps);
  m.names = names;
  m.unit = cmu.unit;
  m.up = cmu.up;
  auto joint = [&](int f, const char* n) {
    const float* v = cmu.at(f, cmu.point_index(n));
    return V3(v[0], v[1], v[2]);
  };
  for (int f = 0; f < cmu.frames; ++f) {
    const V3 lat = (joint(f, "lThigh") - joint(f, "rThigh")).normalized();
    V3 fwd = lat.cross(V3::UnitY()).normalized();
    auto put = [&](const char* n, const V3& v) {
      float* d = m.at(f, m.point_index(n));
      for (int k = 0; k < 3; ++k) d[k] = float(v[k]);
    };
    const V3 hip = joint(f, "hip");
    put("LFWT", hip + 0.12 * lat + 0.06 * fwd), put("RFWT", hip - 0.12 * lat + 0.06 * fwd);
    put("LBWT", hip + 0.12 * lat - 0.06 * fwd), put("RBWT", hip - 0.12 * lat - 0.06 * fwd);
    put("MFWT", hip + 0.07 * fwd), put("MBWT", hip - 0.07 * fwd);
    for (const char* side : {"l", "r"}) {
      const bool left = side[0] == 'l';
      const std::string s = left ? "L" : "R";
      const std::string j = side;
      auto P = [&](const std::string& n, const V3& v) { put(n.c_str(), v); };
      const V3 knee = joint(f, (j + "Shin").c_str()), ankle = joint(f, (j + "Foot").c_str());
      const V3 toe = joint(f, (j + "Foot_end").c_str());
      P(s + "KNE", knee + (left ? 0.05 : -0.05) * lat), P(s + "KNI", knee - (left ? 0.05 : -0.05) * lat);
      P(s + "ANK", ankle), P(s + "TOE", toe), P(s + "HEL", ankle - 0.05 * fwd);
      P(s + "MT1", toe), P(s + "MT5", toe);
      P(s + "THI", (joint(f, (j + "Thigh").c_str()) + knee) / 2), P(s + "SHN", (knee + ankle) / 2);
      const V3 shoulder = joint(f, (j + "Shldr").c_str()), elbow = joint(f, (j + "ForeArm").c_str());
      const V3 wrist = joint(f, (j + "Hand").c_str()), hand = joint(f, (j + "Mid1").c_str());
      P(s + "FSH", shoulder + 0.04 * fwd), P(s + "BSH", shoulder - 0.04 * fwd);
      P(s + "ELB", elbow + 0.03 * fwd), P(s + "IEL", elbow - 0.03 * fwd);
      P(s + "OWR", wrist + 0.02 * fwd), P(s + "IWR", wrist - 0.02 * fwd);
      P(s + "OHAND", hand + 0.02 * fwd), P(s + "IHAND", hand - 0.02 * fwd);
      P(s + "UPA", (shoulder + elbow) / 2), P(s + "FRM", (elbow + wrist) / 2);
    }
    const V3 chest = joint(f, "chest"), neck = joint(f, "neck"), head = joint(f, "head");
    put("STRN", chest + 0.08 * fwd), put("T10", chest - 0.08 * fwd);
    put("CLAV", neck + 0.06 * fwd), put("C7", neck - 0.06 * fwd);
    put("LFHD", head + 0.07 * fwd + 0.05 * lat), put("RFHD", head + 0.07 * fwd - 0.05 * lat);
    put("LBHD", head - 0.07 * fwd + 0.05 * lat), put("RBHD", head - 0.07 * fwd - 0.05 * lat);
    put("ARIEL", head + 0.1 * (head - neck).normalized());
  }
  return m;
}

Motion cmu_take() {
  ReadOptions read;
  read.bvh_end_sites = true;
  return read_bvh(choreo::test::shared_file("cmu/60_10_scaled.bvh"), read).slice(0, 400);
}

double distance(const Motion& a, int f, const char* na, const Motion& b, const char* nb) {
  const float *u = a.at(f, a.point_index(na)), *v = b.at(f, b.point_index(nb));
  return std::sqrt(double(u[0] - v[0]) * (u[0] - v[0]) + double(u[1] - v[1]) * (u[1] - v[1]) +
                   double(u[2] - v[2]) * (u[2] - v[2]));
}

TEST(ExportMarkers, JointCentresFromTheFiftyThreeMarkers) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion cmu = cmu_take();
  const Motion joints = joints_from_markers(markers_from_cmu(cmu), "synthetic.c3d");
  ASSERT_EQ(joints.points, 21);
  ASSERT_TRUE(joints.skeleton);
  const std::pair<const char*, const char*> same[] = {
      {"Hips", "hip"}, {"LeftLeg", "lShin"}, {"RightFoot", "rFoot"}, {"Spine", "chest"},
      {"Neck", "neck"}, {"Head", "head"}, {"LeftArm", "lShldr"}, {"RightForeArm", "rForeArm"},
      {"LeftHand", "lHand"}};
  for (int f = 0; f < joints.frames; f += 37)
    for (auto [ours, theirs] : same) EXPECT_LT(distance(joints, f, ours, cmu, theirs), 1e-5) << ours;
  // Hip joints: below the pelvis centre, one to each side.
  const float *pelvis = joints.at(0, 0), *left = joints.at(0, joints.point_index("LeftUpLeg")),
              *right = joints.at(0, joints.point_index("RightUpLeg"));
  EXPECT_LT(left[1], pelvis[1]);
  EXPECT_LT(right[1], pelvis[1]);
  EXPECT_GT(distance(joints, 0, "LeftUpLeg", cmu, "rThigh"), distance(joints, 0, "LeftUpLeg", cmu, "lThigh"));
}

TEST(ExportMarkers, DerivedSkeletonExportsToBvh) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion joints = joints_from_markers(markers_from_cmu(cmu_take()), "synthetic.c3d");
  BvhExport out = fit_bvh(joints, joints, {}, "synthetic.c3d");
  const Motion back = parse_bvh(format_bvh(out.take), "exported.bvh");
  double sum = 0.0, worst = 0.0;
  size_t count = 0;
  for (int p = 0; p < joints.points; ++p)
    for (int f = 0; f < joints.frames; ++f) {
      const double d = distance(joints, f, joints.names[p].c_str(), back, joints.names[p].c_str());
      sum += d, worst = std::max(worst, d), ++count;
    }
  const double mm = millimetres_per_unit(joints.unit);
  ASSERT_GT(mm, 0);
  std::printf("53 synthetic markers -> 21 joints -> BVH: mean %.3f mm, max %.3f mm\n",
              sum / count * mm, worst * mm);
  // BVH bones are rigid: the hips (spine + two hip joints) and the neck (head + two shoulders)
  // each get one rotation, so when the dancer's chest bends against the pelvis the children
  // are fitted in the least-squares sense, not exactly (6 mm mean, 128 mm worst on this take).
  EXPECT_LT(sum / count * mm, 8.0);
  EXPECT_LT(worst * mm, 150.0);
  EXPECT_NEAR(out.stats.mean_error * mm, sum / count * mm, 0.01);
}

TEST(ExportMarkers, MissingMarkersAreNamed) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion markers = markers_from_cmu(cmu_take().slice(0, 5));
  std::vector<int> keep;
  for (int p = 0; p < markers.points; ++p)
    if (markers.names[p] != "LKNI" && markers.names[p] != "RKNI") keep.push_back(p);
  try {
    joints_from_markers(markers.select_points(keep), "take.c3d");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "take.c3d: cannot build a skeleton: missing markers LKNI, RKNI (needed for the knees)");
  }
  keep.clear();
  for (int p = 0; p < markers.points; ++p)
    if (markers.names[p] != "LANK" && markers.names[p] != "STRN") keep.push_back(p);
  try {
    joints_from_markers(markers.select_points(keep), "take.c3d");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "take.c3d: cannot build a skeleton: missing markers LANK (needed for the ankles); "
              "STRN (needed for the chest)");
  }
}

TEST(ExportMarkers, NoMarkerNamesAtAll) {
  Motion m(3, 4, 30);
  try {
    joints_from_markers(m, "gen.npy");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()),
              "gen.npy: has no skeleton and no Plug-in-Gait marker names (LFWT, LKNE, ...): pass "
              "--skeleton FROM.bvh to name its joints' hierarchy");
  }
}

TEST(ExportMarkers, PlugInGaitLowerBody) {
  // A standing figure, lower body only: pelvis at 1 m, knees at 0.5 m, ankles at 0.1 m.
  Motion m(2, 12, 100);
  m.names = {"LASI", "RASI", "LPSI", "RPSI", "LKNE", "RKNE", "LANK", "RANK", "LTOE", "RTOE",
             "LHEE", "RHEE"};
  m.unit = Unit::Metre;
  m.up = UpAxis::Z;
  const float xyz[12][3] = {{0.1f, 0.12f, 1.0f},  {0.1f, -0.12f, 1.0f}, {-0.1f, 0.06f, 1.0f},
                            {-0.1f, -0.06f, 1.0f}, {0.02f, 0.1f, 0.5f},  {0.02f, -0.1f, 0.5f},
                            {0.0f, 0.1f, 0.1f},   {0.0f, -0.1f, 0.1f},  {0.15f, 0.1f, 0.0f},
                            {0.15f, -0.1f, 0.0f}, {-0.05f, 0.1f, 0.0f}, {-0.05f, -0.1f, 0.0f}};
  for (int f = 0; f < 2; ++f)
    for (int p = 0; p < 12; ++p) std::copy_n(xyz[p], 3, m.at(f, p));
  const Motion joints = joints_from_markers(m, "gait.c3d");
  ASSERT_EQ(joints.points, 9);  // pelvis, 2 × (hip, knee, ankle, toe)
  EXPECT_EQ(joints.names[2], "LeftLeg");
  EXPECT_NEAR(joints.at(0, 2)[2], 0.5f, 1e-6);
  EXPECT_LT(joints.at(0, 1)[2], 1.0f);  // hip below the pelvis (Z up)
  EXPECT_GT(joints.at(0, 1)[1], 0.0f);  // left is +Y here
  BvhExport out = fit_bvh(joints, joints, {}, "gait.c3d");
  EXPECT_LT(out.stats.max_error, 1e-5);
}

}  // namespace
}  // namespace choreo
