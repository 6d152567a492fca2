// Each layout's messages for a hand-made frame: addresses, argument types, joint counts, and
// the conversions into the receiver's unit, up axis and handedness.
#include "live/osc_layouts.h"

#include <gtest/gtest.h>

#include <cmath>

#include "motion/error.h"

namespace choreo {
namespace {

// Three points in metres, Y up: a root, a child straight above it, a grandchild to its side.
Motion three_points(bool with_skeleton) {
  Motion m(1, 3, 30.0f);
  m.names = {"Hips", "Spine", "Hand"};
  m.unit = Unit::Metre;
  const float p[3][3] = {{0, 1, 0}, {0, 1.5f, 0}, {0.5f, 1.5f, 0}};
  for (int j = 0; j < 3; ++j)
    for (int k = 0; k < 3; ++k) m.at(0, j)[k] = p[j][k];
  if (with_skeleton) {
    Skeleton s;
    s.parents = {-1, 0, 1};
    // The rest pose: the hand's bone points up too, so in this frame the spine joint has
    // turned 90° about -z (up onto +x).
    s.offsets = {Vec3{0, 0, 0}, Vec3{0, 0.5f, 0}, Vec3{0, 0.5f, 0}};
    m.skeleton = s;
  }
  return m;
}

TEST(OscLayouts, ParsesTheThreeNamesAndRejectsOthers) {
  EXPECT_EQ(parse_osc_layout("aitoolbox"), OscLayout::AiToolbox);
  EXPECT_EQ(parse_osc_layout("vmc"), OscLayout::Vmc);
  EXPECT_EQ(parse_osc_layout("ram"), OscLayout::Ram);
  try {
    parse_osc_layout("touchdesigner");
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("layout 'touchdesigner': expected aitoolbox, vmc or ram"),
              std::string::npos)
        << e.what();
  }
}

TEST(OscLayouts, AiToolboxSendsCentimetresAndWorldAndLocalRotationsOnlyWithASkeleton) {
  const Motion markers = three_points(false);
  auto m = layout_messages(OscLayout::AiToolbox, live_body(markers),
                           make_live_frame(markers, 0, default_convention(OscLayout::AiToolbox)), 0.0);
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].address, "/mocap/0/joint/pos_world");
  EXPECT_EQ(m[0].types(), std::string(9, 'f'));
  EXPECT_FLOAT_EQ(std::get<float>(m[0].args[7]), 150.0f);  // Hand y, cm (AI-Toolbox's unit)

  const Motion skeleton = three_points(true);
  m = layout_messages(OscLayout::AiToolbox, live_body(skeleton),
                      make_live_frame(skeleton, 0, default_convention(OscLayout::AiToolbox)), 0.0);
  ASSERT_EQ(m.size(), 4u);
  EXPECT_EQ(m[1].address, "/mocap/0/joint/rot_world");
  EXPECT_EQ(m[1].types(), std::string(12, 'f'));
  // The spine joint (index 1): 90° about -z, w = cos 45°, z = -sin 45°.
  EXPECT_NEAR(std::get<float>(m[1].args[4]), std::sqrt(0.5f), 1e-5);
  EXPECT_NEAR(std::get<float>(m[1].args[7]), -std::sqrt(0.5f), 1e-5);
  // The hips (one child, straight up as at rest): no rotation.
  EXPECT_NEAR(std::get<float>(m[1].args[0]), 1.0f, 1e-5);
  // Local: the hand 50 cm along the turned spine's +y; the hips at their world place; the
  // spine's rotation relative to the unturned hips is its world one.
  EXPECT_EQ(m[2].address, "/mocap/0/joint/pos_local");
  EXPECT_EQ(m[2].types(), std::string(9, 'f'));
  EXPECT_NEAR(std::get<float>(m[2].args[6]), 0.0f, 1e-4);
  EXPECT_NEAR(std::get<float>(m[2].args[7]), 50.0f, 1e-4);
  EXPECT_NEAR(std::get<float>(m[2].args[1]), 100.0f, 1e-4);
  EXPECT_EQ(m[3].address, "/mocap/0/joint/rot_local");
  EXPECT_EQ(m[3].types(), std::string(12, 'f'));
  EXPECT_NEAR(std::get<float>(m[3].args[4]), std::sqrt(0.5f), 1e-5);
  EXPECT_NEAR(std::get<float>(m[3].args[7]), -std::sqrt(0.5f), 1e-5);
}

TEST(OscLayouts, VmcSendsRootOneBonePerJointThenOkAndTime) {
  const Motion skeleton = three_points(true);
  const auto m = layout_messages(OscLayout::Vmc, live_body(skeleton),
                                 make_live_frame(skeleton, 0, default_convention(OscLayout::Vmc)), 2.5);
  ASSERT_EQ(m.size(), 1u + 3u + 2u);
  EXPECT_EQ(m[0].address, "/VMC/Ext/Root/Pos");
  EXPECT_EQ(m[0].types(), "sfffffff");
  for (int j = 0; j < 3; ++j) {
    EXPECT_EQ(m[1 + j].address, "/VMC/Ext/Bone/Pos");
    EXPECT_EQ(m[1 + j].types(), "sfffffff");
    EXPECT_EQ(std::get<std::string>(m[1 + j].args[0]), skeleton.names[j]);
  }
  EXPECT_EQ(m[4].address, "/VMC/Ext/OK");
  EXPECT_EQ(m[4].types(), "i");
  EXPECT_EQ(m[5].address, "/VMC/Ext/T");
  EXPECT_FLOAT_EQ(std::get<float>(m[5].args[0]), 2.5f);
  // The hand, local to the turned spine: its rest offset, 0.5 m along the bone (+y).
  EXPECT_NEAR(std::get<float>(m[3].args[1]), 0.0f, 1e-5);
  EXPECT_NEAR(std::get<float>(m[3].args[2]), 0.5f, 1e-5);
  // The hips at their world place, x mirrored for Unity (0 stays 0), y up.
  EXPECT_NEAR(std::get<float>(m[1].args[2]), 1.0f, 1e-5);
}

TEST(OscLayouts, RamSendsOneSkeletonInCentimetresWithAngleAxis) {
  const Motion skeleton = three_points(true);
  const auto m = layout_messages(OscLayout::Ram, live_body(skeleton),
                                 make_live_frame(skeleton, 0, default_convention(OscLayout::Ram)), 1.0,
                                 "dancer");
  ASSERT_EQ(m.size(), 1u);
  EXPECT_EQ(m[0].address, "/ram/skeleton");
  EXPECT_EQ(m[0].types(), "si" + std::string("sfffffff") + "sfffffff" + "sfffffff" + "f");
  EXPECT_EQ(std::get<std::string>(m[0].args[0]), "dancer");
  EXPECT_EQ(std::get<int32_t>(m[0].args[1]), 3);
  EXPECT_FLOAT_EQ(std::get<float>(m[0].args[2 + 8 * 2 + 1]), 50.0f);  // Hand x, cm
  EXPECT_NEAR(std::get<float>(m[0].args[2 + 8 + 4]), 90.0f, 1e-3);    // spine angle, degrees
}

TEST(OscLayouts, ConvertsUnitsAndUpAxis) {
  Motion z_up(1, 1, 30.0f);
  z_up.unit = Unit::Millimetre;
  z_up.up = UpAxis::Z;
  z_up.at(0, 0)[0] = 100, z_up.at(0, 0)[1] = 200, z_up.at(0, 0)[2] = 1000;
  ReceiverConvention to;  // metres, y up
  const LiveFrame f = make_live_frame(z_up, 0, to);
  EXPECT_FLOAT_EQ(f.positions[0], 0.1f);
  EXPECT_FLOAT_EQ(f.positions[1], 1.0f);   // height
  EXPECT_FLOAT_EQ(f.positions[2], -0.2f);  // right-handed: z = -y
  EXPECT_TRUE(f.rotations.empty());
}

TEST(OscLayouts, BlendInterpolatesPositionsAndKeepsQuaternionsUnit) {
  LiveFrame a{{0, 0, 0}, {1, 0, 0, 0}};
  LiveFrame b{{2, 4, 6}, {-0.6f, 0, 0, -0.8f}};  // a turn about z, given with a negative sign
  const LiveFrame half = blend_live_frames(a, b, 0.5f);
  EXPECT_FLOAT_EQ(half.positions[1], 2.0f);
  float norm = 0;
  for (float v : half.rotations) norm += v * v;
  EXPECT_NEAR(norm, 1.0f, 1e-5);
  EXPECT_GT(half.rotations[3], 0.0f);  // went the short way (b flipped to +z)
}

}  // namespace
}  // namespace choreo
