#include "export/marker_skeleton.h"

#include <fmt/format.h>

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <unordered_map>

#include "motion/error.h"

namespace choreo {

namespace {

using V3 = Eigen::Vector3d;

std::vector<std::string> words(const char* s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Hip joint centres from the pelvis (Harrington et al. 2007 regression, simplified): a third of
// the pelvis width to each side of the pelvis centre and 0.3 of it downwards.
constexpr double kHipLateral = 0.33;
constexpr double kHipDown = 0.30;

MarkerJointRule rule(const char* joint, const char* parent, std::vector<const char*> groups,
                     const char* part, bool upper, bool optional = false) {
  MarkerJointRule r{joint, parent, {}, part, upper, optional};
  for (const char* g : groups) r.groups.push_back(words(g));
  return r;
}

}  // namespace

const std::vector<MarkerJointRule>& marker_joint_rules() {
  // Pelvis groups are ordered left-front, right-front, left-back, right-back.
  static const std::vector<MarkerJointRule> rules = {
      rule("Hips", "", {"LFWT RFWT LBWT RBWT", "LASI RASI LPSI RPSI"}, "the pelvis", false),
      rule("LeftUpLeg", "Hips", {}, "the hips", false),
      rule("LeftLeg", "LeftUpLeg", {"LKNE LKNI", "LKNE"}, "the knees", false),
      rule("LeftFoot", "LeftLeg", {"LANK"}, "the ankles", false),
      rule("LeftToeBase", "LeftFoot", {"LTOE"}, "the toes", false, true),
      rule("RightUpLeg", "Hips", {}, "the hips", false),
      rule("RightLeg", "RightUpLeg", {"RKNE RKNI", "RKNE"}, "the knees", false),
      rule("RightFoot", "RightLeg", {"RANK"}, "the ankles", false),
      rule("RightToeBase", "RightFoot", {"RTOE"}, "the toes", false, true),
      rule("Spine", "Hips", {"STRN T10"}, "the chest", true),
      rule("Neck", "Spine", {"CLAV C7"}, "the neck", true),
      rule("Head", "Neck", {"LFHD RFHD LBHD RBHD"}, "the head", true),
      rule("HeadTop", "Head", {"ARIEL"}, "the top of the head", true, true),
      rule("LeftArm", "Neck", {"LFSH LBSH", "LSHO"}, "the shoulders", true),
      rule("LeftForeArm", "LeftArm", {"LELB LIEL", "LELB"}, "the elbows", true),
      rule("LeftHand", "LeftForeArm", {"LOWR LIWR", "LWRA LWRB"}, "the wrists", true),
      rule("LeftHandEnd", "LeftHand", {"LIHAND LOHAND", "LFIN"}, "the hands", true, true),
      rule("RightArm", "Neck", {"RFSH RBSH", "RSHO"}, "the shoulders", true),
      rule("RightForeArm", "RightArm", {"RELB RIEL", "RELB"}, "the elbows", true),
      rule("RightHand", "RightForeArm", {"ROWR RIWR", "RWRA RWRB"}, "the wrists", true),
      rule("RightHandEnd", "RightHand", {"RIHAND ROHAND", "RFIN"}, "the hands", true, true),
  };
  return rules;
}

Motion joints_from_markers(const Motion& markers, const std::string& name) {
  const auto& rules = marker_joint_rules();
  std::unordered_map<std::string, int> index;
  for (int p = 0; p < markers.points; ++p) index.emplace(markers.names[p], p);
  auto has = [&](const std::string& m) { return index.count(m) > 0; };
  bool any_marker = false;
  for (const auto& r : rules)
    for (const auto& g : r.groups)
      for (const auto& m : g) any_marker = any_marker || has(m);
  if (!any_marker)
    throw_bad_input(name, "has no skeleton and no Plug-in-Gait marker names (LFWT, LKNE, ...): "
                          "pass --skeleton FROM.bvh to name its joints' hierarchy");

  bool any_upper = false;
  for (const auto& r : rules)
    if (r.upper_body)
      for (const auto& g : r.groups)
        for (const auto& m : g) any_upper = any_upper || has(m);

  // Which naming: the paper's 53 markers (LFWT ...) or Plug-in-Gait (LASI ...). Each rule's
  // groups[variant] is used (a rule with one group serves both).
  const auto& pig_pelvis = rules[0].groups[1];
  const bool plug_in_gait = std::any_of(pig_pelvis.begin(), pig_pelvis.end(), has) &&
                            !std::all_of(rules[0].groups[0].begin(), rules[0].groups[0].end(), has);
  const size_t variant = plug_in_gait ? 1 : 0;

  // Pick each joint's marker group; collect what is missing, grouped by body part.
  std::vector<const MarkerJointRule*> used;
  std::vector<std::vector<int>> group_of;
  std::vector<std::pair<std::string, std::vector<std::string>>> missing;  // part -> markers
  auto note_missing = [&](const std::string& part, const std::vector<std::string>& ms) {
    auto it = std::find_if(missing.begin(), missing.end(), [&](auto& e) { return e.first == part; });
    if (it == missing.end()) missing.push_back({part, {}}), it = missing.end() - 1;
    for (const auto& m : ms)
      if (std::find(it->second.begin(), it->second.end(), m) == it->second.end())
        it->second.push_back(m);
  };
  for (const auto& r : rules) {
    if (r.upper_body && !any_upper) continue;
    if (r.groups.empty()) {  // hips: computed from the pelvis group
      used.push_back(&r), group_of.push_back({});
      continue;
    }
    const std::vector<std::string>& g = r.groups[std::min(variant, r.groups.size() - 1)];
    if (!std::all_of(g.begin(), g.end(), has)) {
      if (r.optional) continue;
      std::vector<std::string> absent;
      for (const auto& m : g)
        if (!has(m)) absent.push_back(m);
      note_missing(r.part, absent);
      continue;
    }
    std::vector<int> ids;
    for (const auto& m : g) ids.push_back(index[m]);
    used.push_back(&r), group_of.push_back(ids);
  }
  if (!missing.empty()) {
    std::string text;
    for (size_t k = 0; k < missing.size(); ++k) {
      if (k) text += "; ";
      for (size_t i = 0; i < missing[k].second.size(); ++i)
        text += (i ? ", " : "") + missing[k].second[i];
      text += " (needed for " + missing[k].first + ")";
    }
    throw_bad_input(name, "cannot build a skeleton: missing markers " + text);
  }

  const int joints = int(used.size());
  Motion out(markers.frames, joints, markers.fps);
  out.up = markers.up;
  out.unit = markers.unit;
  Skeleton sk;
  std::unordered_map<std::string, int> joint_index;
  for (int j = 0; j < joints; ++j) {
    out.names[j] = used[j]->joint;
    joint_index[used[j]->joint] = j;
    sk.parents.push_back(used[j]->parent.empty() ? -1 : joint_index.at(used[j]->parent));
  }
  const std::vector<int>& pelvis = group_of[0];  // LF, RF, LB, RB

  auto marker = [&](int f, int p) {
    const float* v = markers.at(f, p);
    return V3(v[0], v[1], v[2]);
  };
  auto marker_ok = [&](int f, int p) {
    const float* v = markers.at(f, p);
    return markers.is_valid(f, p) && std::isfinite(v[0]) && std::isfinite(v[1]) &&
           std::isfinite(v[2]);
  };
  for (int f = 0; f < markers.frames; ++f) {
    bool pelvis_ok = true;
    for (int p : pelvis) pelvis_ok = pelvis_ok && marker_ok(f, p);
    V3 centre = V3::Zero(), left = V3::Zero(), right = V3::Zero(), front = V3::Zero(),
       back = V3::Zero();
    if (pelvis_ok) {
      const V3 lf = marker(f, pelvis[0]), rf = marker(f, pelvis[1]), lb = marker(f, pelvis[2]),
               rb = marker(f, pelvis[3]);
      centre = (lf + rf + lb + rb) / 4.0;
      left = (lf + lb) / 2.0, right = (rf + rb) / 2.0;
      front = (lf + rf) / 2.0, back = (lb + rb) / 2.0;
    }
    const V3 lateral = left - right;  // towards the subject's left
    const double width = lateral.norm();
    V3 forward = front - back;
    const V3 side = lateral.normalized();
    forward = (forward - forward.dot(side) * side).normalized();
    const V3 up = forward.cross(side);  // forward × left = up (right-handed)
    const bool frame_ok = pelvis_ok && width > 0 && forward.allFinite() && up.allFinite();
    for (int j = 0; j < joints; ++j) {
      V3 v = V3::Zero();
      bool ok = true;
      const std::string& jn = used[j]->joint;
      if (jn == "LeftUpLeg" || jn == "RightUpLeg") {
        ok = frame_ok;
        const double sign = jn == "LeftUpLeg" ? 1.0 : -1.0;
        if (ok) v = centre + sign * kHipLateral * width * side - kHipDown * width * up;
      } else {
        for (int p : group_of[j]) {
          ok = ok && marker_ok(f, p);
          if (ok) v += marker(f, p);
        }
        if (ok) v /= double(group_of[j].size());
      }
      float* dst = out.at(f, j);
      for (int k = 0; k < 3; ++k) dst[k] = ok ? float(v[k]) : 0.0f;
      if (!ok) out.set_valid(f, j, false);
    }
  }

  // Rest offsets: median bone length, direction of the first fully observed frame.
  int rest_frame = -1;
  for (int f = 0; f < out.frames && rest_frame < 0; ++f) {
    bool all = true;
    for (int j = 0; j < joints; ++j) all = all && out.is_valid(f, j);
    if (all) rest_frame = f;
  }
  if (rest_frame < 0)
    throw_bad_input(name, "cannot build a skeleton: no frame has every joint's markers observed");
  sk.offsets.assign(joints, Vec3{0, 0, 0});
  for (int j = 1; j < joints; ++j) {
    const int p = sk.parents[j];
    std::vector<double> lengths;
    for (int f = 0; f < out.frames; ++f) {
      if (!out.is_valid(f, j) || !out.is_valid(f, p)) continue;
      const float *a = out.at(f, j), *b = out.at(f, p);
      lengths.push_back(V3(a[0] - b[0], a[1] - b[1], a[2] - b[2]).norm());
    }
    std::nth_element(lengths.begin(), lengths.begin() + lengths.size() / 2, lengths.end());
    const double length = lengths[lengths.size() / 2];
    const float *a = out.at(rest_frame, j), *b = out.at(rest_frame, p);
    V3 dir(a[0] - b[0], a[1] - b[1], a[2] - b[2]);
    dir = dir.norm() > 0 ? V3(dir.normalized()) : V3::UnitY();
    for (int k = 0; k < 3; ++k) sk.offsets[j][k] = float(dir[k] * length);
  }
  out.skeleton = sk;
  return out;
}

}  // namespace choreo
