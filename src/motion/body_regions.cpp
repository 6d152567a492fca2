#include "motion/body_regions.h"

#include <algorithm>
#include <cctype>
#include <set>

#include "motion/error.h"

namespace choreo {

namespace {

enum class Part { Unknown, Arm, Leg, Head, Collar, Pelvis, Spine };
enum class Side { None, Left, Right };

struct Label {
  Part part = Part::Unknown;
  Side side = Side::None;
};

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

bool upper_at(const std::string& s, size_t i) {
  return i < s.size() && (std::isupper(static_cast<unsigned char>(s[i])) || std::isdigit(static_cast<unsigned char>(s[i])));
}

// The side a name says, and the name without it (lower case): "lShldr" -> Left "shldr",
// "UpperArm_L" -> Left "upperarm", "LeftHandIndex1" -> Left "handindex1", "LFHD" -> Left "fhd".
std::pair<Side, std::string> split_side(std::string name) {
  if (const size_t colon = name.rfind(':'); colon != std::string::npos) name = name.substr(colon + 1);
  std::string low = lower(name);
  for (const char* prefix : {"joint_", "bip01_", "bip01 "})
    if (low.rfind(prefix, 0) == 0) name = name.substr(std::string(prefix).size()), low = lower(name);
  for (auto [word, side] : {std::pair{"left", Side::Left}, std::pair{"right", Side::Right}})
    if (const size_t at = low.find(word); at != std::string::npos)
      return {side, low.substr(0, at) + low.substr(at + std::string(word).size())};
  const size_t n = name.size();
  // A side letter before a capital (lCollar, LFHD, RightArm is above) or after a separator.
  if (n >= 3 && (name[0] == 'L' || name[0] == 'l' || name[0] == 'R' || name[0] == 'r') &&
      (upper_at(name, 1) || name[1] == '_' || name[1] == '.'))
    return {low[0] == 'l' ? Side::Left : Side::Right, low.substr(name[1] == '_' || name[1] == '.' ? 2 : 1)};
  if (n >= 3 && (low[n - 1] == 'l' || low[n - 1] == 'r') &&
      (name[n - 2] == '_' || name[n - 2] == '.' || name[n - 2] == ' '))
    return {low[n - 1] == 'l' ? Side::Left : Side::Right, low.substr(0, n - 2)};
  return {Side::None, low};
}

bool has_any(const std::string& s, std::initializer_list<const char*> words) {
  for (const char* w : words)
    if (s.find(w) != std::string::npos) return true;
  return false;
}

bool is_any(const std::string& s, std::initializer_list<const char*> words) {
  for (const char* w : words)
    if (s == w) return true;
  return false;
}

Label label_of(const std::string& name) {
  auto [side, s] = split_side(name);
  Label l{Part::Unknown, side};
  // Marker codes are often numbered (c3d.org's RTH1 RTH2 RTH3 on the thigh): read the code.
  std::string code = s;
  while (!code.empty() && std::isdigit(static_cast<unsigned char>(code.back()))) code.pop_back();
  // Order matters: "UpperLeg" before "upper", "HipJoint" is the pelvis, CMU's "Shldr" is the
  // upper arm while a rig's "Shoulder" is its collar bone.
  if (has_any(s, {"upleg", "upperleg", "thigh", "knee", "shin", "calf", "ankle", "foot", "toe",
                  "heel", "lowerleg"}) ||
      (s.find("leg") != std::string::npos) ||
      is_any(s, {"thi", "kne", "kni", "tib", "shn", "ank", "hel", "hee", "mt1", "mt5"}) ||
      (side != Side::None && is_any(code, {"th", "sk", "ft", "tb", "kn"})))
    l.part = Part::Leg;
  else if (has_any(s, {"collar", "clavicle", "shoulder"}))
    l.part = Part::Collar;
  else if (has_any(s, {"arm", "shldr", "elbow", "wrist", "hand", "finger", "thumb", "index",
                       "middle", "ring", "pinky", "palm", "humerus"}) ||
           (s.rfind("mid", 0) == 0 && side != Side::None) ||
           is_any(s, {"sho", "fsh", "bsh", "upa", "elb", "iel", "frm", "wra", "wrb", "owr", "iwr",
                      "fin", "ihand", "ohand"}) ||
           (side != Side::None && is_any(code, {"ar", "fa", "ua", "wr", "hd"})))
    l.part = Part::Arm;
  else if (has_any(s, {"head", "neck", "eye", "jaw", "skull", "nose"}) ||
           is_any(s, {"fhd", "bhd", "ariel"}))
    l.part = Part::Head;
  else if (has_any(s, {"hip", "pelvis", "root", "buttock", "sacrum"}) ||
           is_any(s, {"asi", "psi", "fwt", "bwt", "mfwt", "mbwt", "sacr"}) || is_any(code, {"pv"}))
    l.part = Part::Pelvis;
  else if (has_any(s, {"spine", "chest", "abdomen", "back", "torso", "waist", "belly", "stomach"}) ||
           is_any(s, {"c7", "t10", "clav", "strn", "rbak", "bak"}) || is_any(code, {"ta", "tr"}))
    l.part = Part::Spine;
  return l;
}

// The paper's 15 unnamed points (motion/presets.h, web-15): which vertex is which, from the
// stick figure its web page draws (a five-point head, a neck from which two arms hang, a pelvis
// from which two legs hang). Their sides are not known, so no left or right group resolves.
std::vector<Label> web15_labels() {
  std::vector<Label> l(15);
  for (int v : {0, 2, 4, 8, 10}) l[v].part = Part::Head;
  l[1].part = Part::Spine;
  l[14].part = Part::Pelvis;
  for (int v : {9, 11, 3, 5}) l[v].part = Part::Arm;
  for (int v : {12, 13, 6, 7}) l[v].part = Part::Leg;
  return l;
}

bool is_web15(const Motion& take) {
  if (take.points != 15) return false;
  for (int i = 0; i < 15; ++i)
    if (take.names[i] != "v" + std::to_string(i) && take.names[i] != "p" + std::to_string(i)) return false;
  return true;
}

std::vector<Label> labels_of(const Motion& take) {
  if (is_web15(take)) return web15_labels();
  std::vector<Label> labels(size_t(take.points));
  for (int i = 0; i < take.points; ++i) labels[i] = label_of(take.names[i]);
  if (take.skeleton) {
    const std::vector<int>& parents = take.skeleton->parents;
    // parents[i] < i: one pass root first hands a part and a side down to the joints below.
    for (int i = 0; i < take.points; ++i) {
      const int p = parents[size_t(i)];
      if (p < 0) continue;
      Label& l = labels[i];
      const Label& up = labels[size_t(p)];
      // Below an arm or a leg everything is that limb (a hand's fingers, an End Site), and below
      // a collar the first unnamed joint is the arm.
      if (up.part == Part::Arm || up.part == Part::Leg) l.part = up.part;
      if (l.part == Part::Unknown) l.part = up.part == Part::Collar ? Part::Arm : up.part;
      if (l.side == Side::None) l.side = up.side;
    }
  }
  return labels;
}

struct Group {
  const char* name;
  std::vector<Part> parts;
  Side side;  // None: both sides and the midline
};

const std::vector<Group>& groups() {
  static const std::vector<Group> g = {
      {"arms", {Part::Arm}, Side::None},
      {"left-arm", {Part::Arm}, Side::Left},
      {"right-arm", {Part::Arm}, Side::Right},
      {"legs", {Part::Leg}, Side::None},
      {"left-leg", {Part::Leg}, Side::Left},
      {"right-leg", {Part::Leg}, Side::Right},
      {"head", {Part::Head}, Side::None},
      {"torso", {Part::Collar, Part::Pelvis, Part::Spine}, Side::None},
      {"upper", {Part::Arm, Part::Head, Part::Collar, Part::Spine}, Side::None},
      {"lower", {Part::Leg, Part::Pelvis}, Side::None},
  };
  return g;
}

std::vector<int> group_points(const std::vector<Label>& labels, const Group& g) {
  std::vector<int> out;
  for (int i = 0; i < int(labels.size()); ++i) {
    const Label& l = labels[size_t(i)];
    if (std::find(g.parts.begin(), g.parts.end(), l.part) == g.parts.end()) continue;
    if (g.side != Side::None && l.side != g.side) continue;
    out.push_back(i);
  }
  return out;
}

std::string trim(const std::string& s) {
  const size_t a = s.find_first_not_of(" \t"), b = s.find_last_not_of(" \t");
  return a == std::string::npos ? "" : s.substr(a, b - a + 1);
}

}  // namespace

const std::vector<std::string>& region_group_names() {
  static const std::vector<std::string> names = [] {
    std::vector<std::string> n;
    for (const Group& g : groups()) n.push_back(g.name);
    n.push_back("all");
    return n;
  }();
  return names;
}

std::vector<std::string> regions_of(const Motion& take) {
  const std::vector<Label> labels = labels_of(take);
  std::vector<std::string> out;
  for (const Group& g : groups())
    if (!group_points(labels, g).empty()) out.push_back(g.name);
  if (take.points > 0) out.push_back("all");
  return out;
}

std::vector<int> resolve_region(const Motion& take, const std::string& spec) {
  const std::vector<Label> labels = labels_of(take);
  std::set<int> chosen;
  size_t begin = 0;
  bool any = false;
  while (begin <= spec.size()) {
    const size_t comma = std::min(spec.find(',', begin), spec.size());
    const std::string entry = trim(spec.substr(begin, comma - begin));
    begin = comma + 1;
    if (entry.empty()) continue;
    any = true;
    if (lower(entry) == "all") {
      for (int i = 0; i < take.points; ++i) chosen.insert(i);
      continue;
    }
    bool done = false;
    for (const Group& g : groups())
      if (lower(entry) == g.name) {
        const std::vector<int> pts = group_points(labels, g);
        if (pts.empty()) break;  // a group this take lacks: reported below with the others
        chosen.insert(pts.begin(), pts.end());
        done = true;
      }
    if (done) continue;
    if (const int j = take.point_index(entry); j >= 0) {
      chosen.insert(j);
      if (take.skeleton) {  // a joint selects its subtree
        const std::vector<char> below = subtree_of(*take.skeleton, j);
        for (int i = 0; i < int(below.size()); ++i)
          if (below[size_t(i)]) chosen.insert(i);
      }
      continue;
    }
    // The data layer stays free of fmt (the fuzz targets link it alone): plain strings.
    std::string examples, groups;
    for (int i = 0; i < std::min(take.points, 3); ++i)
      examples += (i ? ", '" : "'") + printable(take.names[size_t(i)]) + "'";
    for (const std::string& g : regions_of(take)) groups += (groups.empty() ? "" : ", ") + g;
    throw_bad_argument("unknown body region or joint '" + printable(entry) + "': this take has the groups " +
                       groups + " or any of its " + std::to_string(take.points) +
                       " joint names (e.g. " + examples + ")");
  }
  if (!any) throw_bad_argument("empty body region: name a group (e.g. arms, legs, head) or a joint");
  return {chosen.begin(), chosen.end()};
}

std::vector<char> subtree_of(const Skeleton& skeleton, int joint) {
  const std::vector<int>& parents = skeleton.parents;
  std::vector<char> in(parents.size(), 0);
  for (size_t i = 0; i < parents.size(); ++i) {
    // Up from i until the joint or the root; a cycle (malformed) ends after every point.
    int a = int(i);
    for (size_t steps = 0; a >= 0 && a != joint && steps <= parents.size(); ++steps) a = parents[size_t(a)];
    in[i] = a == joint;
  }
  return in;
}

std::vector<LegChain> leg_chains(const Motion& take) {
  if (!take.skeleton || int(take.skeleton->parents.size()) != take.points) return {};
  const std::vector<Label> labels = labels_of(take);
  const std::vector<int>& parents = take.skeleton->parents;
  auto is_leg = [&](int i) { return i >= 0 && labels[size_t(i)].part == Part::Leg; };
  std::vector<std::vector<int>> children(size_t(take.points));
  for (int i = 0; i < take.points; ++i)
    if (parents[size_t(i)] >= 0) children[size_t(parents[size_t(i)])].push_back(i);
  // Joints below each joint (itself included), leaves first (parents[i] < i).
  std::vector<int> below(size_t(take.points), 1);
  for (int i = take.points - 1; i >= 0; --i)
    if (parents[size_t(i)] >= 0) below[size_t(parents[size_t(i)])] += below[size_t(i)];
  std::vector<LegChain> out;
  for (int top = 0; top < take.points; ++top) {
    if (!is_leg(top) || is_leg(parents[size_t(top)])) continue;
    std::vector<int> chain = {top};
    while (chain.size() < 4) {
      int next = -1;
      for (int c : children[size_t(chain.back())])
        if (is_leg(c) && (next < 0 || below[size_t(c)] > below[size_t(next)])) next = c;
      if (next < 0) break;
      chain.push_back(next);
    }
    if (chain.size() < 3) continue;
    LegChain leg;
    leg.hip = chain[0], leg.knee = chain[1], leg.ankle = chain[2];
    leg.toe = chain.size() > 3 ? chain[3] : -1;
    const Side side = labels[size_t(top)].side;
    leg.side = side == Side::Left ? "left" : side == Side::Right ? "right" : "";
    out.push_back(leg);
  }
  auto rank = [](const LegChain& l) { return l.side == "left" ? 0 : l.side == "right" ? 1 : 2; };
  std::stable_sort(out.begin(), out.end(),
                   [&](const LegChain& a, const LegChain& b) { return rank(a) < rank(b); });
  return out;
}

}  // namespace choreo
