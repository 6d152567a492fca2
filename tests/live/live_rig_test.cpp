// `choreo live --rig`: frames on a rig's bones, checked the way an avatar uses them. A VMC
// receiver (EVMC4U, VSeeFace) knows only its humanoid's T-pose and the local rotations it is
// sent: this test is such a receiver, composing the rotations down the hierarchy from the T-pose
// offsets, and must land every joint where choreo's positions say.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <map>

#include "live/live_stream.h"
#include "live/osc_layouts.h"
#include "live_test_support.h"
#include "motion/io.h"

namespace choreo {
namespace {

TEST(LiveRig, AVmcReceiverPosingAVrmTPoseReproducesThePositions) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion take = read_motion(test::live_bvh());
  LiveRig rig;
  rig.map = find_rig_map(take, Rig::Vrm, "");
  rig.unity_names = true;
  const Motion shown = on_live_rig(rig, take, take.slice(0, 1));
  const LiveBody body = live_body(shown);
  ASSERT_EQ(body.names[0], "Hips");  // Unity's HumanBodyBones spelling, as VMC sends it
  EXPECT_NE(std::find(body.names.begin(), body.names.end(), "LeftUpperArm"), body.names.end());

  const ReceiverConvention unity = default_convention(OscLayout::Vmc);
  const double to_m = millimetres_per_unit(shown.unit) / 1000.0;
  // The receiver's humanoid: the T-pose offsets in Unity's axes (left-handed: x mirrored).
  std::vector<Eigen::Vector3d> tpose;
  for (const Vec3& o : shown.skeleton->offsets) tpose.emplace_back(-o[0] * to_m, o[1] * to_m, o[2] * to_m);

  double worst = 0.0;
  for (int f = 0; f < shown.frames; f += 4) {
    const LiveFrame frame = make_live_frame(shown, f, unity);
    std::map<std::string, std::pair<Eigen::Vector3d, Eigen::Quaterniond>> bones;
    for (const OscMessage& m : layout_messages(OscLayout::Vmc, body, frame, 0.0)) {
      if (m.address != "/VMC/Ext/Bone/Pos") continue;
      auto v = [&](int i) { return double(std::get<float>(m.args[i])); };
      bones[std::get<std::string>(m.args[0])] = {Eigen::Vector3d(v(1), v(2), v(3)),
                                                 Eigen::Quaterniond(v(7), v(4), v(5), v(6))};
    }
    ASSERT_EQ(bones.size(), body.names.size());
    std::vector<Eigen::Vector3d> at(body.names.size());
    std::vector<Eigen::Quaterniond> turned(body.names.size());
    for (size_t j = 0; j < body.names.size(); ++j) {
      const auto& [local_position, local_rotation] = bones[body.names[j]];
      const int parent = body.parents[j];
      // The hips come with their place; every other bone hangs from its parent by its T-pose offset.
      at[j] = parent < 0 ? local_position : Eigen::Vector3d(at[parent] + turned[parent] * tpose[j]);
      turned[j] = parent < 0 ? local_rotation : turned[parent] * local_rotation;
      const float* sent = &frame.positions[j * 3];
      worst = std::max(worst, (at[j] - Eigen::Vector3d(sent[0], sent[1], sent[2])).norm());
    }
  }
  EXPECT_LT(worst, 0.01) << "metres";
}

}  // namespace
}  // namespace choreo
