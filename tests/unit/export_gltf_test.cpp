// glTF export and rig maps: a known rotation on a tiny skeleton built here, written to GLB and
// read back by a second reader (this file's: the GLB container, the JSON, the binary chunk's
// accessors), every rig map resolved on Bandai-Namco's and CMU's names, the T-pose, and the
// errors a user reads. The Khronos validator and three.js read real exports in
// web/tests/gltf-clients.mjs.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstring>

#include "export/bvh_export.h"
#include "export/character_export.h"
#include "export/gltf_writer.h"
#include "export/rig_map.h"
#include "motion/atomic_file.h"
#include "motion/bvh.h"
#include "motion/error.h"
#include "test_support.h"

namespace choreo {
namespace {

using json = nlohmann::json;

// A GLB taken apart: the JSON chunk and the binary chunk.
struct Glb {
  json doc;
  std::string bin;
  uint32_t declared_length = 0;

  explicit Glb(const std::string& bytes) {
    auto u32 = [&](size_t at) {
      uint32_t v;
      std::memcpy(&v, bytes.data() + at, 4);
      return v;
    };
    EXPECT_GE(bytes.size(), 28u);
    EXPECT_EQ(u32(0), 0x46546C67u);  // "glTF"
    EXPECT_EQ(u32(4), 2u);
    declared_length = u32(8);
    const uint32_t json_length = u32(12);
    EXPECT_EQ(u32(16), 0x4E4F534Au);
    EXPECT_EQ(json_length % 4, 0u);
    doc = json::parse(bytes.substr(20, json_length));
    const size_t bin_at = 20 + json_length;
    EXPECT_EQ(u32(bin_at + 4), 0x004E4942u);
    bin = bytes.substr(bin_at + 8, u32(bin_at));
  }
  // Accessor `a`'s floats.
  std::vector<float> floats(int a) const {
    const json& acc = doc["accessors"][a];
    EXPECT_EQ(acc["componentType"], 5126);
    const json& view = doc["bufferViews"][int(acc["bufferView"])];
    const int width = acc["type"] == "SCALAR" ? 1 : acc["type"] == "VEC3" ? 3 : acc["type"] == "VEC4" ? 4 : 16;
    std::vector<float> out(acc["count"].get<size_t>() * width);
    EXPECT_LE(out.size() * 4, size_t(view["byteLength"]));
    std::memcpy(out.data(), bin.data() + size_t(view["byteOffset"]), out.size() * 4);
    return out;
  }
  int node(const std::string& name) const {
    for (size_t i = 0; i < doc["nodes"].size(); ++i)
      if (doc["nodes"][i]["name"] == name) return int(i);
    return -1;
  }
};

// root -> arm -> hand (End Site), metres, Y up; the arm turns 90° about Z at frame 1.
Motion tiny_arm() {
  Motion m(2, 3, 25.0f);
  m.names = {"root", "arm", "arm_end"};
  m.unit = Unit::Metre;
  Skeleton sk;
  sk.parents = {-1, 0, 1};
  sk.offsets = {Vec3{0, 1, 0}, Vec3{0.5f, 0, 0}, Vec3{0.4f, 0, 0}};
  JointChannels root{"ZXY", true, {"Xposition", "Yposition", "Zposition", "Zrotation", "Xrotation", "Yrotation"}};
  JointChannels arm{"ZXY", false, {"Zrotation", "Xrotation", "Yrotation"}};
  sk.channels = {root, arm, JointChannels{}};
  m.skeleton = sk;
  const float frames[2][3][3] = {{{0, 1, 0}, {0.5f, 1, 0}, {0.9f, 1, 0}},
                                 {{0.1f, 1, 0}, {0.6f, 1, 0}, {0.6f, 1.4f, 0}}};
  for (int f = 0; f < 2; ++f)
    for (int p = 0; p < 3; ++p) std::copy_n(frames[f][p], 3, m.at(f, p));
  return m;
}

TEST(GltfExport, AKnownRotationReadsBackFromTheGlb) {
  const Motion take = tiny_arm();
  BvhExportOptions o;
  o.unit = Unit::Metre;
  const BvhExport fitted = fit_bvh(take, take, o, "arm");
  const std::string bytes = format_glb(fitted.take, {});
  const Glb glb(bytes);
  EXPECT_EQ(glb.declared_length, bytes.size());
  EXPECT_EQ(glb.doc["asset"]["version"], "2.0");

  const int root = glb.node("root"), arm = glb.node("arm"), end = glb.node("arm_end");
  ASSERT_GE(root, 0);
  ASSERT_GE(arm, 0);
  ASSERT_GE(end, 0);
  EXPECT_EQ(glb.doc["nodes"][root]["children"], json::array({arm}));
  EXPECT_EQ(glb.doc["nodes"][arm]["translation"], json::array({0.5, 0.0, 0.0}));
  EXPECT_NEAR(double(glb.doc["nodes"][end]["translation"][0]), 0.4, 1e-6);

  // The animation: times at 25 fps, the arm's rotation is identity then 90° about +Z.
  const json& anim = glb.doc["animations"][0];
  bool saw_rotation = false, saw_translation = false;
  for (const json& ch : anim["channels"]) {
    const json& sampler = anim["samplers"][int(ch["sampler"])];
    const std::vector<float> times = glb.floats(sampler["input"]);
    ASSERT_EQ(times.size(), 2u);
    EXPECT_NEAR(times[1], 0.04f, 1e-6);
    const std::vector<float> v = glb.floats(sampler["output"]);
    if (ch["target"]["node"] == arm && ch["target"]["path"] == "rotation") {
      saw_rotation = true;
      EXPECT_NEAR(v[3], 1.0f, 1e-5);                      // frame 0: w = 1
      EXPECT_NEAR(v[4 + 2], std::sqrt(0.5f), 1e-5);      // frame 1: z = sin 45°
      EXPECT_NEAR(v[4 + 3], std::sqrt(0.5f), 1e-5);      //          w = cos 45°
    }
    if (ch["target"]["node"] == root && ch["target"]["path"] == "translation") {
      saw_translation = true;
      EXPECT_NEAR(v[3], 0.1f, 1e-6);
    }
  }
  EXPECT_TRUE(saw_rotation);
  EXPECT_TRUE(saw_translation);

  // The figure: one skinned mesh at the scene's root, every joint in the skin, every vertex
  // bound to one joint with weight 1.
  ASSERT_EQ(glb.doc["meshes"].size(), 1u);
  ASSERT_EQ(glb.doc["skins"][0]["joints"].size(), 2u);
  const json& prim = glb.doc["meshes"][0]["primitives"][0];
  const std::vector<float> weights = glb.floats(prim["attributes"]["WEIGHTS_0"]);
  for (size_t i = 0; i < weights.size(); i += 4) ASSERT_FLOAT_EQ(weights[i], 1.0f);
  const std::vector<float> ibm = glb.floats(glb.doc["skins"][0]["inverseBindMatrices"]);
  EXPECT_NEAR(ibm[16 + 12], -0.5f, 1e-6);  // the arm's bind: 0.5 m out along x, 1 m up
  EXPECT_NEAR(ibm[16 + 13], -1.0f, 1e-6);

  GlbOptions bare;
  bare.mesh = false;
  const Glb skeleton_only(format_glb(fitted.take, bare));
  EXPECT_FALSE(skeleton_only.doc.contains("meshes"));
  EXPECT_FALSE(skeleton_only.doc.contains("skins"));
}

TEST(GltfExport, NonFiniteValuesAndEmptyTakesAreRefused) {
  const Motion take = tiny_arm();
  BvhExportOptions o;
  o.unit = Unit::Metre;
  BvhTake t = fit_bvh(take, take, o, "arm").take;
  BvhTake empty = t;
  empty.frames = 0, empty.values.clear();
  EXPECT_EQ(test::error_of([&] { format_glb(empty, {}); }), "glTF: the take has no frames");
  t.values[4] = NAN;
  EXPECT_EQ(test::error_of([&] { format_glb(t, {}); }), "glTF: a channel value is not finite");
}

TEST(GltfExport, AGlbOfATakeInCentimetresIsInMetres) {
  Motion take = tiny_arm();
  take.unit = Unit::Centimetre;
  CharacterOptions o;
  const Glb glb(encode_character(take, "arm.glb", o));
  EXPECT_NEAR(double(glb.doc["nodes"][glb.node("arm")]["translation"][0]), 0.005, 1e-9);
}

TEST(GltfExport, ATakeWithoutASkeletonSaysHowToGetOne) {
  Motion points(3, 4, 30.0f);
  const std::string error = test::error_of([&] { encode_character(points, "gen.glb", {}); });
  EXPECT_NE(error.find("gen.glb: glTF needs a skeleton, and this take has none"), std::string::npos)
      << error;
  EXPECT_NE(error.find("--skeleton SKELETON.bvh"), std::string::npos) << error;
}

// --- rig maps -------------------------------------------------------------------------------

Motion read_with_end_sites(const std::string& path) {
  ReadOptions read;
  read.bvh_end_sites = true;
  return read_bvh(path, read);
}

std::string source_of(const Motion& take, const RigMap& map, const std::string& bone) {
  const auto& bones = rig_bones(map.rig);
  for (size_t b = 0; b < bones.size(); ++b)
    if (bones[b].name == bone) return map.source[b] >= 0 ? take.names[map.source[b]] : "(none)";
  return "(no such bone)";
}

bool contains(const std::vector<std::string>& v, const std::string& s) {
  return std::find(v.begin(), v.end(), s) != v.end();
}

TEST(RigMap, BandaiNamcoNamesResolveOnEveryRig) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion take = read_with_end_sites(test::shared_file("bandai-namco-1/dataset-1_bow_active_001.bvh"));
  const RigMap mixamo = find_rig_map(take, Rig::Mixamo, "");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:Hips"), "Hips");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:Spine"), "Spine");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:Spine2"), "Chest");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:Head"), "Head");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:LeftShoulder"), "Shoulder_L");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:LeftArm"), "UpperArm_L");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:RightForeArm"), "LowerArm_R");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:RightHand"), "Hand_R");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:LeftUpLeg"), "UpperLeg_L");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:RightToeBase"), "Toes_R");
  EXPECT_EQ(mixamo.unmapped, std::vector<std::string>{"joint_Root"});
  EXPECT_EQ(mixamo.missing, std::vector<std::string>{"mixamorig:Spine1"});

  const RigMap vrm = find_rig_map(take, Rig::Vrm, "");
  EXPECT_EQ(source_of(take, vrm, "leftLowerLeg"), "LowerLeg_L");
  EXPECT_EQ(source_of(take, vrm, "upperChest"), "Chest");
  const RigMap ue5 = find_rig_map(take, Rig::Ue5, "");
  EXPECT_EQ(source_of(take, ue5, "pelvis"), "Hips");
  EXPECT_EQ(source_of(take, ue5, "clavicle_r"), "Shoulder_R");
  EXPECT_EQ(source_of(take, ue5, "ball_l"), "Toes_L");
  EXPECT_EQ(source_of(take, ue5, "spine_05"), "Chest");
}

TEST(RigMap, CmuSalsaNamesResolveOnEveryRig) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion take = read_with_end_sites(test::shared_file("cmu-salsa/60_02_scaled.bvh"));
  const RigMap mixamo = find_rig_map(take, Rig::Mixamo, "");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:Hips"), "hip");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:Spine"), "abdomen");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:Spine2"), "chest");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:Neck"), "neck");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:Head"), "head");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:LeftShoulder"), "lCollar");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:LeftArm"), "lShldr");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:LeftForeArm"), "lForeArm");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:RightHand"), "rHand");
  // CMU's buttock bone (hips to thigh) is short: the thigh is the leg's first long bone.
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:LeftUpLeg"), "lThigh");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:RightLeg"), "rShin");
  EXPECT_EQ(source_of(take, mixamo, "mixamorig:RightFoot"), "rFoot");
  EXPECT_TRUE(contains(mixamo.unmapped, "lButtock"));
  EXPECT_TRUE(contains(mixamo.unmapped, "leftEye"));
  EXPECT_TRUE(contains(mixamo.unmapped, "rIndex1"));
  EXPECT_TRUE(contains(mixamo.missing, "mixamorig:LeftToeBase"));
  const RigMap vrm = find_rig_map(take, Rig::Vrm, "");
  EXPECT_EQ(source_of(take, vrm, "rightUpperArm"), "rShldr");
  const RigMap ue5 = find_rig_map(take, Rig::Ue5, "");
  EXPECT_EQ(source_of(take, ue5, "thigh_l"), "lThigh");
}

TEST(RigMap, TheRigsRestIsATPose) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion take = read_with_end_sites(test::shared_file("cmu-salsa/60_02_scaled.bvh"));
  const Motion on_rig = retarget_to_rig(take, find_rig_map(take, Rig::Mixamo, ""), "salsa");
  ASSERT_TRUE(on_rig.skeleton);
  auto offset = [&](const std::string& name) {
    const int i = on_rig.point_index(name);
    EXPECT_GE(i, 0) << name;
    const Vec3 o = on_rig.skeleton->offsets[std::max(i, 0)];
    const float n = std::sqrt(o[0] * o[0] + o[1] * o[1] + o[2] * o[2]);
    return Vec3{o[0] / n, o[1] / n, o[2] / n};
  };
  // Y up: the forearm hangs from the arm along +x on the left, -x on the right; the shin below
  // the thigh straight down.
  EXPECT_NEAR(offset("mixamorig:LeftForeArm")[0], 1.0f, 1e-4);
  EXPECT_NEAR(offset("mixamorig:RightHand")[0], -1.0f, 1e-4);
  EXPECT_NEAR(offset("mixamorig:LeftLeg")[1], -1.0f, 1e-4);
  EXPECT_NEAR(offset("mixamorig:RightFoot")[1], -1.0f, 1e-4);
  // Positions are the capture's, frame by frame.
  const int arm = on_rig.point_index("mixamorig:LeftArm"), shldr = take.point_index("lShldr");
  for (int f : {0, 100, take.frames - 1})
    for (int k = 0; k < 3; ++k) EXPECT_EQ(on_rig.at(f, arm)[k], take.at(f, shldr)[k]);
}

TEST(RigMap, MappingFilesAndRigNamesAreChecked) {
  CHOREO_REQUIRE_SHARED_DATA();
  const Motion take = read_with_end_sites(test::shared_file("bandai-namco-1/dataset-1_bow_active_001.bvh"));
  EXPECT_EQ(test::error_of([] { parse_rig("maya"); }),
            "unknown rig 'maya'; expected source, mixamo, vrm or ue5");
  EXPECT_EQ(test::error_of([&] {
              find_rig_map(take, Rig::Mixamo, R"({"LeftElbow": "mixamorig:LeftForeArm"})", "take.bvh", "map.json");
            }),
            "map.json: \"LeftElbow\": take.bvh has no joint of that name");
  const std::string unknown_bone = test::error_of([&] {
    find_rig_map(take, Rig::Mixamo, R"({"Hips": "mixamorig:Pelvis"})", "take.bvh", "map.json");
  });
  EXPECT_EQ(unknown_bone.rfind("map.json: \"Hips\": 'mixamorig:Pelvis' is not a bone of the mixamo rig (mixamorig:Hips, ", 0), 0u)
      << unknown_bone;
  EXPECT_EQ(test::error_of([&] { find_rig_map(take, Rig::Mixamo, "[1, 2", "take.bvh", "map.json"); })
                .rfind("map.json: byte ", 0),
            0u);
  // A file's entry wins over the automatic map: here the chest is taken as the first spine bone.
  const RigMap moved = find_rig_map(take, Rig::Mixamo, R"({"Chest": "mixamorig:Spine1"})", "take.bvh");
  EXPECT_EQ(source_of(take, moved, "mixamorig:Spine1"), "Chest");
  EXPECT_EQ(source_of(take, moved, "mixamorig:Spine2"), "(none)");

  Motion bare(3, 4, 30.0f);
  EXPECT_NE(test::error_of([&] { find_rig_map(bare, Rig::Vrm, "", "gen.npy"); })
                .find("gen.npy: has no skeleton to map onto a rig"),
            std::string::npos);
}

}  // namespace
}  // namespace choreo
