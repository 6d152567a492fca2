#include "export/rig_map.h"

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include <Eigen/Geometry>
#include <algorithm>
#include <cctype>
#include <cmath>
#include <functional>
#include <map>

#include "export/rotation.h"
#include "motion/error.h"

namespace choreo {

namespace {

// What a rig bone is, so that it can be found in a capture and given its T-pose direction.
enum class Slot { Hips, Spine, Neck, Head, Shoulder, UpperArm, LowerArm, Hand, UpperLeg, LowerLeg,
                  Foot, Toes };
enum Side { kNone = 0, kLeft = 1, kRight = 2 };

struct RigSpec {
  std::vector<RigBone> bones;
  std::vector<Slot> slot;
  std::vector<int> side;
  std::vector<int> chain_index;  // position within the spine or neck chain
};

// One humanoid layout, named by `name_of(slot, side, chain index)`: hips, a spine chain, a neck
// chain, head; per side a shoulder, arm, forearm, hand (from the top of the spine) and a thigh,
// shin, foot, toes (from the hips).
RigSpec make_rig(int spine_bones, int neck_bones,
                 const std::function<std::string(Slot, int, int)>& name_of) {
  RigSpec r;
  auto add = [&](Slot s, int side, int index, int parent) {
    r.bones.push_back({name_of(s, side, index), parent});
    r.slot.push_back(s), r.side.push_back(side), r.chain_index.push_back(index);
    return int(r.bones.size()) - 1;
  };
  const int hips = add(Slot::Hips, kNone, 0, -1);
  int top = hips;
  for (int i = 0; i < spine_bones; ++i) top = add(Slot::Spine, kNone, i, top);
  int neck = top;
  for (int i = 0; i < neck_bones; ++i) neck = add(Slot::Neck, kNone, i, neck);
  add(Slot::Head, kNone, 0, neck);
  for (int side : {kLeft, kRight}) {
    int b = top;
    for (Slot s : {Slot::Shoulder, Slot::UpperArm, Slot::LowerArm, Slot::Hand}) b = add(s, side, 0, b);
  }
  for (int side : {kLeft, kRight}) {
    int b = hips;
    for (Slot s : {Slot::UpperLeg, Slot::LowerLeg, Slot::Foot, Slot::Toes}) b = add(s, side, 0, b);
  }
  return r;
}

const RigSpec& mixamo() {
  static const RigSpec r = make_rig(3, 1, [](Slot s, int side, int i) {
    const std::string lr = side == kLeft ? "Left" : "Right";
    std::string n;
    switch (s) {
      case Slot::Hips: n = "Hips"; break;
      case Slot::Spine: n = i == 0 ? "Spine" : "Spine" + std::to_string(i); break;
      case Slot::Neck: n = "Neck"; break;
      case Slot::Head: n = "Head"; break;
      case Slot::Shoulder: n = lr + "Shoulder"; break;
      case Slot::UpperArm: n = lr + "Arm"; break;
      case Slot::LowerArm: n = lr + "ForeArm"; break;
      case Slot::Hand: n = lr + "Hand"; break;
      case Slot::UpperLeg: n = lr + "UpLeg"; break;
      case Slot::LowerLeg: n = lr + "Leg"; break;
      case Slot::Foot: n = lr + "Foot"; break;
      case Slot::Toes: n = lr + "ToeBase"; break;
    }
    return "mixamorig:" + n;
  });
  return r;
}

// VRM 1.0's humanoid bone names (Unity's HumanBodyBones with a lower-case first letter).
const RigSpec& vrm() {
  static const RigSpec r = make_rig(3, 1, [](Slot s, int side, int i) {
    const std::string lr = side == kLeft ? "left" : "right";
    switch (s) {
      case Slot::Hips: return std::string("hips");
      case Slot::Spine: return std::string(i == 0 ? "spine" : i == 1 ? "chest" : "upperChest");
      case Slot::Neck: return std::string("neck");
      case Slot::Head: return std::string("head");
      case Slot::Shoulder: return lr + "Shoulder";
      case Slot::UpperArm: return lr + "UpperArm";
      case Slot::LowerArm: return lr + "LowerArm";
      case Slot::Hand: return lr + "Hand";
      case Slot::UpperLeg: return lr + "UpperLeg";
      case Slot::LowerLeg: return lr + "LowerLeg";
      case Slot::Foot: return lr + "Foot";
      case Slot::Toes: return lr + "Toes";
    }
    return std::string();
  });
  return r;
}

// Unreal Engine 5's Manny / Quinn (the mannequin's `root` bone at the floor is not written: the
// pelvis is the root and carries the translation).
const RigSpec& ue5() {
  static const RigSpec r = make_rig(5, 2, [](Slot s, int side, int i) {
    const std::string lr = side == kLeft ? "_l" : "_r";
    switch (s) {
      case Slot::Hips: return std::string("pelvis");
      case Slot::Spine: return fmt::format("spine_{:02d}", i + 1);
      case Slot::Neck: return fmt::format("neck_{:02d}", i + 1);
      case Slot::Head: return std::string("head");
      case Slot::Shoulder: return "clavicle" + lr;
      case Slot::UpperArm: return "upperarm" + lr;
      case Slot::LowerArm: return "lowerarm" + lr;
      case Slot::Hand: return "hand" + lr;
      case Slot::UpperLeg: return "thigh" + lr;
      case Slot::LowerLeg: return "calf" + lr;
      case Slot::Foot: return "foot" + lr;
      case Slot::Toes: return "ball" + lr;
    }
    return std::string();
  });
  return r;
}

const RigSpec& spec(Rig rig) {
  static const RigSpec none;
  switch (rig) {
    case Rig::Mixamo: return mixamo();
    case Rig::Vrm: return vrm();
    case Rig::Ue5: return ue5();
    case Rig::Source: break;
  }
  return none;
}

// Y up, right-handed, as bvh_export.cpp turns Z-up takes: (x, y, z) -> (x, z, -y).
Vec3d to_y_up(const Vec3d& v, UpAxis up) { return up == UpAxis::Z ? Vec3d(v[0], v[2], -v[1]) : v; }
Vec3d from_y_up(const Vec3d& v, UpAxis up) { return up == UpAxis::Z ? Vec3d(v[0], -v[2], v[1]) : v; }

// Words of a joint name: "lShldr" -> l, Shldr; "LHipJoint" -> L, Hip, Joint; "UpperArm_L" ->
// Upper, Arm, L; "mixamorig:LeftArm" -> mixamorig, Left, Arm.
std::vector<std::string> words(const std::string& name) {
  std::vector<std::string> out;
  std::string w;
  auto flush = [&] {
    if (!w.empty()) out.push_back(w), w.clear();
  };
  for (size_t i = 0; i < name.size(); ++i) {
    const char c = name[i];
    if (!std::isalnum(static_cast<unsigned char>(c))) {
      flush();
      continue;
    }
    const bool upper = std::isupper(static_cast<unsigned char>(c));
    const bool prev_lower = i > 0 && std::islower(static_cast<unsigned char>(name[i - 1]));
    const bool next_lower = i + 1 < name.size() && std::islower(static_cast<unsigned char>(name[i + 1]));
    const bool prev_upper = i > 0 && std::isupper(static_cast<unsigned char>(name[i - 1]));
    if (upper && (prev_lower || (prev_upper && next_lower))) flush();
    w += char(std::tolower(static_cast<unsigned char>(c)));
  }
  flush();
  return out;
}

int side_of(const std::string& name) {
  int side = kNone;
  for (const std::string& w : words(name)) {
    if (w == "l" || w == "left") side |= kLeft;
    if (w == "r" || w == "right") side |= kRight;
  }
  return side == (kLeft | kRight) ? kNone : side;
}

bool has_word(const std::string& name, const std::string& word) {
  for (const std::string& w : words(name))
    if (w == word) return true;
  return false;
}

// Where `positions` holds point `s` of `skeleton_take`: by name, or by index where its names
// are the defaults p0, p1 ... and it has as many points; -1 when absent.
int point_in(const Motion& positions, const Motion& skeleton_take, int s) {
  const int p = positions.point_index(skeleton_take.names[s]);
  if (p >= 0 || positions.points != skeleton_take.points) return p;
  for (int i = 0; i < positions.points; ++i)
    if (positions.names[i] != "p" + std::to_string(i)) return -1;
  return s;
}

struct Tree {
  const Motion& take;
  const Skeleton& sk;
  std::vector<std::vector<int>> children;
  // A pose of the body, Y up, to read its shape from: the frame of `frames` where the body
  // stands tallest (the rest offsets alone can lie: Bandai-Namco's rest pose points the spine
  // along x and leaves the hips 4.5 m away). Joints `frames` lacks hang from their parent by
  // their rest offset; with no frames at all, the rest pose.
  std::vector<Vec3d> rest;
  std::vector<int> size;    // points in the subtree

  Tree(const Motion& m, const Motion& frames) : take(m), sk(*m.skeleton) {
    const int n = int(sk.parents.size());
    children.resize(n);
    size.assign(n, 1);
    std::vector<int> at(n);
    for (int i = 0; i < n; ++i) {
      if (sk.parents[i] >= 0) children[sk.parents[i]].push_back(i);
      at[i] = point_in(frames, m, i);
    }
    for (int i = n - 1; i >= 0; --i)
      if (sk.parents[i] >= 0) size[sk.parents[i]] += size[i];
    auto pose_at = [&](int f) {
      std::vector<Vec3d> pose(n);
      for (int i = 0; i < n; ++i) {
        const float* v = f >= 0 && at[i] >= 0 && frames.is_valid(f, at[i]) ? frames.at(f, at[i]) : nullptr;
        if (v && std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2])) {
          pose[i] = to_y_up(Vec3d(v[0], v[1], v[2]), frames.up);
        } else {
          const Vec3d off = to_y_up(Vec3d(sk.offsets[i][0], sk.offsets[i][1], sk.offsets[i][2]), m.up);
          pose[i] = sk.parents[i] >= 0 ? Vec3d(pose[sk.parents[i]] + off) : off;
        }
      }
      return pose;
    };
    int best = -1;
    double tallest = -1;
    const int step = std::max(1, frames.frames / 200);
    for (int f = 0; f < frames.frames; f += step) {
      const std::vector<Vec3d> pose = pose_at(f);
      double lo = INFINITY, hi = -INFINITY;
      for (const Vec3d& p : pose) lo = std::min(lo, p.y()), hi = std::max(hi, p.y());
      if (hi - lo > tallest) tallest = hi - lo, best = f;
    }
    rest = pose_at(best);
  }
  double highest(int i) const {
    double h = rest[i].y();
    for (int c : children[i]) h = std::max(h, highest(c));
    return h;
  }
  // Down the biggest subtree from `i`: an arm's or leg's main line (fingers, toes).
  std::vector<int> main_line(int i) const {
    std::vector<int> line{i};
    while (!children[i].empty()) {
      i = *std::max_element(children[i].begin(), children[i].end(),
                            [&](int a, int b) { return size[a] < size[b]; });
      line.push_back(i);
    }
    return line;
  }
  bool is_end_site(int i) const {
    return !sk.channels.empty() && children[i].empty() && sk.channels[i].names.empty();
  }
};

// What an automatic map found: source points per slot.
struct Humanoid {
  int hips = -1, head = -1;
  std::vector<int> spine, neck;
  int shoulder[3] = {-1, -1, -1}, upper_arm[3] = {-1, -1, -1}, lower_arm[3] = {-1, -1, -1},
      hand[3] = {-1, -1, -1}, upper_leg[3] = {-1, -1, -1}, lower_leg[3] = {-1, -1, -1},
      foot[3] = {-1, -1, -1}, toes[3] = {-1, -1, -1};
};

// The long bones of a limb: the first joint on its main line whose bone is at least 0.6 of the
// longest of the first four (a thigh after CMU's short buttock bone, an arm after a clavicle).
int first_long_bone(const Tree& t, const std::vector<int>& line) {
  std::vector<double> len;
  for (size_t k = 0; k + 1 < line.size() && k < 4; ++k)
    len.push_back((t.rest[line[k + 1]] - t.rest[line[k]]).norm());
  if (len.empty()) return -1;
  const double longest = *std::max_element(len.begin(), len.end());
  for (size_t k = 0; k < len.size(); ++k)
    if (len[k] >= 0.6 * longest) return int(k);
  return 0;
}

int joint_at(const Tree& t, const std::vector<int>& line, size_t k) {
  return k < line.size() && !t.is_end_site(line[k]) ? line[k] : -1;
}

Humanoid find_humanoid(const Tree& t, const std::string& name) {
  Humanoid h;
  const int n = int(t.sk.parents.size());
  auto fail = [&](const std::string& what) {
    throw_bad_input(name, "cannot map the skeleton onto a humanoid rig: " + what +
                              "; give the map as a file (--rig-map, docs/export.md)");
  };
  // The hips: the first joint down from the root where the body branches (Bandai-Namco's
  // joint_Root, a floor projection, sits above them).
  int hips = -1;
  for (int i = 0; i < n; ++i)
    if (t.sk.parents[i] < 0) {
      hips = i;
      break;
    }
  while (hips >= 0 && t.children[hips].size() == 1) hips = t.children[hips][0];
  if (hips < 0 || t.children[hips].size() < 3) fail("no joint branches into a spine and two legs");
  h.hips = hips;

  // A branch's side, by its name or its first joint's (a "Pelvis_child" above "LeftUpLeg").
  auto branch_side = [&](int c) {
    int s = side_of(t.take.names[c]);
    if (s == kNone && t.children[c].size() == 1) s = side_of(t.take.names[t.children[c][0]]);
    return s;
  };
  // Of a joint's branches, the middle one (the spine above the hips, the neck above the chest):
  // the one no name puts on a side, the highest of those, else the highest.
  auto middle = [&](std::vector<int> branches) {
    std::sort(branches.begin(), branches.end(),
              [&](int a, int b) { return t.highest(a) > t.highest(b); });
    for (int c : branches)
      if (branch_side(c) == kNone) return c;
    return branches[0];
  };
  auto others = [&](int joint, int except) {
    std::vector<int> out;
    for (int c : t.children[joint])
      if (c != except) out.push_back(c);
    return out;
  };
  int up = middle(t.children[hips]);
  const std::vector<int> leg_branches = others(hips, up);
  // The spine: up to the joint where the arms leave (three or more children).
  while (true) {
    h.spine.push_back(up);
    if (t.children[up].size() >= 3) break;
    if (t.children[up].empty()) fail("no joint of the spine branches into a neck and two arms");
    up = *std::max_element(t.children[up].begin(), t.children[up].end(),
                           [&](int a, int b) { return t.size[a] < t.size[b]; });
  }
  const int chest = h.spine.back();
  const int neck = middle(t.children[chest]);
  const std::vector<int> arm_branches = others(chest, neck);
  // The head is the joint named so on the neck's line, or the line's last joint.
  {
    const std::vector<int> line = t.main_line(neck);
    int head = -1;
    for (int j : line)
      if (has_word(t.take.names[j], "head") && !t.is_end_site(j)) head = j;
    if (head < 0)
      for (int j : line)
        if (!t.is_end_site(j)) head = j;
    for (int j : line) {
      if (j == head) break;
      h.neck.push_back(j);
    }
    h.head = head;
  }
  auto sided = [&](const std::vector<int>& candidates, const char* what) {
    int by_side[3] = {-1, -1, -1};
    for (int c : candidates) {
      const int s = branch_side(c);
      if (s != kNone && by_side[s] < 0) by_side[s] = c;
    }
    if (by_side[kLeft] < 0 || by_side[kRight] < 0) {
      std::string names;
      for (int c : candidates) names += (names.empty() ? "" : ", ") + t.take.names[c];
      fail(fmt::format("cannot tell the left {} from the right by the names of {}", what, names));
    }
    return std::pair<int, int>(by_side[kLeft], by_side[kRight]);
  };
  const auto arms = sided(arm_branches, "arm");
  const auto legs = sided(leg_branches, "leg");
  for (int side : {kLeft, kRight}) {
    const std::vector<int> arm = t.main_line(side == kLeft ? arms.first : arms.second);
    const int u = first_long_bone(t, arm);
    if (u < 0 || arm.size() < size_t(u) + 3) fail("an arm has fewer than three bones");
    if (u > 0) h.shoulder[side] = arm[u - 1];
    h.upper_arm[side] = arm[u];
    h.lower_arm[side] = joint_at(t, arm, u + 1);
    h.hand[side] = joint_at(t, arm, u + 2);
    const std::vector<int> leg = t.main_line(side == kLeft ? legs.first : legs.second);
    const int l = first_long_bone(t, leg);
    if (l < 0 || leg.size() < size_t(l) + 3) fail("a leg has fewer than three bones");
    h.upper_leg[side] = leg[l];
    h.lower_leg[side] = joint_at(t, leg, l + 1);
    h.foot[side] = joint_at(t, leg, l + 2);
    h.toes[side] = joint_at(t, leg, l + 3);
  }
  return h;
}

// `slots` rig bones from a capture chain of any length, the first ones in order. A spine's last
// joint goes onto the last slot (the chest, where the arms leave, stays the chest).
std::vector<int> fit_chain(const std::vector<int>& chain, int slots, bool last_onto_last) {
  std::vector<int> out(slots, -1);
  if (chain.empty() || slots == 0) return out;
  const int k = int(chain.size());
  for (int i = 0; i < std::min(k, slots); ++i) out[i] = chain[i];
  if (last_onto_last) {
    if (k < slots) out[k - 1] = -1;
    out[slots - 1] = chain[k - 1];
  }
  return out;
}

}  // namespace

Rig parse_rig(const std::string& text) {
  if (text == "source") return Rig::Source;
  if (text == "mixamo") return Rig::Mixamo;
  if (text == "vrm") return Rig::Vrm;
  if (text == "ue5") return Rig::Ue5;
  throw_bad_argument("unknown rig '" + printable(text) + "'; expected source, mixamo, vrm or ue5");
}

const char* to_string(Rig rig) {
  switch (rig) {
    case Rig::Mixamo: return "mixamo";
    case Rig::Vrm: return "vrm";
    case Rig::Ue5: return "ue5";
    case Rig::Source: break;
  }
  return "source";
}

const std::vector<RigBone>& rig_bones(Rig rig) { return spec(rig).bones; }

RigMap find_rig_map(const Motion& take, Rig rig, const std::string& mapping_json,
                    const std::string& name, const std::string& mapping_name) {
  if (!take.skeleton)
    throw_bad_input(name, "has no skeleton to map onto a rig (a BVH has one; choreo export fits one "
                          "to Plug-in-Gait markers, or give --skeleton)");
  RigMap map;
  map.rig = rig;
  if (rig == Rig::Source) return map;
  const RigSpec& r = spec(rig);
  const int bones = int(r.bones.size());
  map.source.assign(bones, -1);

  std::map<std::string, int> given;  // rig bone -> source point, from the file
  if (!mapping_json.empty()) {
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(mapping_json);
    } catch (const nlohmann::json::parse_error& e) {
      throw_bad_input(mapping_name, fmt::format("byte {}: not JSON ({})", e.byte, e.what()));
    }
    if (!j.is_object())
      throw_bad_input(mapping_name, "expected an object from source joint names to rig bone names");
    for (const auto& [source, target] : j.items()) {
      if (!target.is_string())
        throw_bad_input(mapping_name, fmt::format("\"{}\": expected a rig bone name (a string)",
                                                  printable(source)));
      const int p = take.point_index(source);
      if (p < 0)
        throw_bad_input(mapping_name, fmt::format("\"{}\": {} has no joint of that name",
                                                  printable(source), name));
      const std::string bone = target.get<std::string>();
      bool known = false;
      for (const RigBone& b : r.bones) known = known || b.name == bone;
      if (!known) {
        std::string all;
        for (const RigBone& b : r.bones) all += (all.empty() ? "" : ", ") + b.name;
        throw_bad_input(mapping_name, fmt::format("\"{}\": '{}' is not a bone of the {} rig ({})",
                                                  printable(source), printable(bone),
                                                  to_string(rig), all));
      }
      given[bone] = p;
    }
  }

  // The automatic map, unless the file gives every bone.
  if (given.size() < size_t(bones)) {
    const Tree t(take, take);
    Humanoid h;
    try {
      h = find_humanoid(t, name);
    } catch (const Error&) {
      if (given.empty()) throw;
    }
    std::vector<int> spine_slots, neck_slots;
    for (int b = 0; b < bones; ++b) {
      if (r.slot[b] == Slot::Spine) spine_slots.push_back(b);
      if (r.slot[b] == Slot::Neck) neck_slots.push_back(b);
    }
    const std::vector<int> spine = fit_chain(h.spine, int(spine_slots.size()), true);
    const std::vector<int> neck = fit_chain(h.neck, int(neck_slots.size()), false);
    for (size_t i = 0; i < spine_slots.size(); ++i) map.source[spine_slots[i]] = spine[i];
    for (size_t i = 0; i < neck_slots.size(); ++i) map.source[neck_slots[i]] = neck[i];
    for (int b = 0; b < bones; ++b) {
      const int s = r.side[b];
      switch (r.slot[b]) {
        case Slot::Hips: map.source[b] = h.hips; break;
        case Slot::Head: map.source[b] = h.head; break;
        case Slot::Shoulder: map.source[b] = h.shoulder[s]; break;
        case Slot::UpperArm: map.source[b] = h.upper_arm[s]; break;
        case Slot::LowerArm: map.source[b] = h.lower_arm[s]; break;
        case Slot::Hand: map.source[b] = h.hand[s]; break;
        case Slot::UpperLeg: map.source[b] = h.upper_leg[s]; break;
        case Slot::LowerLeg: map.source[b] = h.lower_leg[s]; break;
        case Slot::Foot: map.source[b] = h.foot[s]; break;
        case Slot::Toes: map.source[b] = h.toes[s]; break;
        case Slot::Spine: case Slot::Neck: break;
      }
    }
  }
  // The file's entries win; a source joint it moves elsewhere is not taken twice.
  for (const auto& [bone, p] : given) {
    for (int b = 0; b < bones; ++b)
      if (map.source[b] == p) map.source[b] = -1;
    for (int b = 0; b < bones; ++b)
      if (r.bones[b].name == bone) map.source[b] = p;
  }
  if (map.source[0] < 0)
    throw_bad_input(name, fmt::format("no joint is mapped to the {} rig's root '{}'", to_string(rig),
                                      r.bones[0].name));

  std::vector<bool> taken(take.points, false);
  for (int b = 0; b < bones; ++b) {
    if (map.source[b] >= 0) taken[map.source[b]] = true;
    else map.missing.push_back(r.bones[b].name);
  }
  const Skeleton& sk = *take.skeleton;
  for (int p = 0; p < take.points; ++p) {
    const bool end_site = !sk.channels.empty() && sk.channels[p].names.empty() && sk.parents[p] >= 0;
    if (!taken[p] && !end_site) map.unmapped.push_back(take.names[p]);
  }
  return map;
}

Motion retarget_to_rig(const Motion& take, const RigMap& map, const std::string& name) {
  return retarget_to_rig(take, take, map, name);
}

Motion retarget_to_rig(const Motion& skeleton_take, const Motion& positions, const RigMap& map,
                       const std::string& name, const Motion* reference) {
  if (!skeleton_take.skeleton)
    throw_bad_input(name, "has no skeleton to map onto a rig");
  if (map.rig == Rig::Source) return positions;
  const RigSpec& r = spec(map.rig);
  const int bones = int(r.bones.size());
  if (int(map.source.size()) != bones) throw_bad_argument("retarget_to_rig: the map is for another rig");
  const Tree t(skeleton_take,
               reference ? *reference : skeleton_take.frames > 0 ? skeleton_take : positions);

  auto point_of = [&](int s) { return point_in(positions, skeleton_take, s); };

  // The rig's bones the capture supplies, each under its nearest supplied rig ancestor; then an
  // End Site for every further joint below a leaf (a head's eyes, a hand's fingers), so that
  // the leaf's rotation is seen.
  struct Out {
    std::string name;
    int parent;      // index into out
    int source;      // source point
    int bone;        // rig bone, -1 for an End Site
  };
  std::vector<Out> out;
  std::vector<int> out_of_bone(bones, -1);
  for (int b = 0; b < bones; ++b) {
    if (map.source[b] < 0) continue;
    int parent = r.bones[b].parent;
    while (parent >= 0 && out_of_bone[parent] < 0) parent = r.bones[parent].parent;
    if (parent < 0 && b != 0) continue;  // unreachable: bone 0 (the hips) is always mapped
    out_of_bone[b] = int(out.size());
    out.push_back({r.bones[b].name, parent >= 0 ? out_of_bone[parent] : -1, map.source[b], b});
  }
  const int joints = int(out.size());
  for (int o = 0; o < joints; ++o) {
    bool leaf = true;
    for (int k = 0; k < joints; ++k) leaf = leaf && out[k].parent != o;
    if (!leaf) continue;
    int count = 0;
    for (int c : t.children[out[o].source]) {
      if (point_of(c) < 0) continue;
      out.push_back({fmt::format("{}_end{}", out[o].name, count ? std::to_string(count + 1) : ""), o,
                     c, -1});
      ++count;
    }
  }
  const int n = int(out.size());

  // The T-pose: the capture's pose turned to face +Z (left along +X), then, parents first, the
  // hips, spine and neck swung to rise straight up and the thighs, shins, arms, forearms and
  // hands to point straight down or out; whatever hangs below a joint (a pelvis, a clavicle, a
  // foot, the fingers) keeps its shape in that joint's frame.
  Vec3d left = Vec3d::Zero();
  auto rest_of_bone = [&](Slot s, int side) -> const Vec3d* {
    for (int b = 0; b < bones; ++b)
      if (r.slot[b] == s && r.side[b] == side && map.source[b] >= 0) return &t.rest[map.source[b]];
    return nullptr;
  };
  for (Slot s : {Slot::UpperLeg, Slot::UpperArm}) {
    const Vec3d *l = rest_of_bone(s, kLeft), *rr = rest_of_bone(s, kRight);
    if (l && rr) left += *l - *rr;
  }
  left.y() = 0;
  const double turn = left.norm() > 1e-12 ? std::atan2(left.z(), left.x()) : 0.0;
  const Mat3 facing = axis_angle(Vec3d::UnitY(), turn);  // takes `left` onto +X
  auto in_chain = [&](int o) {
    if (out[o].bone < 0) return false;
    const Slot s = r.slot[out[o].bone];
    return s == Slot::Spine || s == Slot::Neck || s == Slot::Head;
  };
  std::vector<Mat3> frame(n, facing);
  std::vector<Vec3d> pose(n);
  for (int o = 0; o < n; ++o) {
    const int parent = out[o].parent;
    const Vec3d here = t.rest[out[o].source];
    pose[o] = parent < 0 ? Vec3d(facing * here)
                         : Vec3d(pose[parent] + frame[parent] * (here - t.rest[out[parent].source]));
    frame[o] = parent < 0 ? facing : frame[parent];
    if (out[o].bone < 0) continue;
    const Slot s = r.slot[out[o].bone];
    const double x = r.side[out[o].bone] == kLeft ? 1.0 : -1.0;
    Vec3d straight;
    bool chain = false;
    if (s == Slot::UpperArm || s == Slot::LowerArm || s == Slot::Hand) straight = Vec3d(x, 0, 0);
    else if (s == Slot::UpperLeg || s == Slot::LowerLeg) straight = Vec3d(0, -1, 0);
    else if (s == Slot::Hips || s == Slot::Spine || s == Slot::Neck) straight = Vec3d::UnitY(), chain = true;
    else continue;
    // The bone to straighten: towards the spine's next joint, or the mean of the joints below
    // (a hand's fingers).
    Vec3d bone = Vec3d::Zero();
    for (int k = o + 1; k < n; ++k)
      if (out[k].parent == o && (!chain || in_chain(k))) bone += t.rest[out[k].source] - here;
    bone = frame[o] * bone;
    if (bone.norm() < 1e-12) continue;
    frame[o] = swing_rotation(bone, straight) * frame[o];
  }

  Motion m(positions.frames, n, positions.fps);
  m.unit = positions.unit != Unit::Unknown ? positions.unit : skeleton_take.unit;
  m.up = skeleton_take.up;
  m.up_known = positions.up_known;
  Skeleton sk;
  for (int o = 0; o < n; ++o) {
    m.names[o] = out[o].name;
    sk.parents.push_back(out[o].parent);
    const Vec3d off = from_y_up(out[o].parent < 0 ? pose[o] : Vec3d(pose[o] - pose[out[o].parent]),
                                skeleton_take.up);
    sk.offsets.push_back({float(off[0]), float(off[1]), float(off[2])});
    JointChannels ch;
    if (out[o].bone >= 0) {
      ch.rotation_order = "ZXY";
      if (out[o].parent < 0) ch.names = {"Xposition", "Yposition", "Zposition"}, ch.has_translation = true;
      for (const char* c : {"Zrotation", "Xrotation", "Yrotation"}) ch.names.push_back(c);
    }
    sk.channels.push_back(ch);
  }
  // Offsets are in the skeleton take's unit; the copy keeps the positions' unit.
  const double from_mm = millimetres_per_unit(skeleton_take.unit), to_mm = millimetres_per_unit(m.unit);
  if (from_mm > 0 && to_mm > 0 && from_mm != to_mm)
    for (Vec3& off : sk.offsets)
      for (float& v : off) v = float(v * from_mm / to_mm);
  m.skeleton = sk;
  for (int o = 0; o < n; ++o) {
    const int p = point_of(out[o].source);
    if (p < 0)
      throw_bad_input(name, fmt::format("has no point '{}' (the rig's {})",
                                        skeleton_take.names[out[o].source], out[o].name));
    for (int f = 0; f < positions.frames; ++f) {
      std::copy_n(positions.at(f, p), 3, m.at(f, o));
      if (!positions.is_valid(f, p)) m.set_valid(f, o, false);
    }
  }
  return m;
}

}  // namespace choreo
