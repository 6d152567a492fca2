#include "preprocess/facing.h"

#include <cctype>
#include <cmath>

#include "motion/error.h"
#include "preprocess/axes.h"

namespace choreo {

namespace {

using NamePairs = std::vector<std::pair<const char*, const char*>>;

// Every pair whose two names are present; one candidate layout per list.
FacingGroups groups_from_pairs(const Motion& m, const NamePairs& pairs, const char* source) {
  FacingGroups g;
  for (const auto& [l, r] : pairs) {
    const int li = m.point_index(l), ri = m.point_index(r);
    if (li >= 0 && ri >= 0) g.left.push_back(li), g.right.push_back(ri);
  }
  if (!g.left.empty()) g.source = source;
  return g;
}

std::string lower(std::string s) {
  for (char& c : s) c = char(std::tolower(static_cast<unsigned char>(c)));
  return s;
}

// Names this left-side name could mirror to; empty when it does not look like a left name.
std::vector<std::string> right_candidates(const std::string& name) {
  std::vector<std::string> out;
  const std::string low = lower(name);
  if (const size_t at = low.find("left"); at != std::string::npos) {
    const bool cap = std::isupper(static_cast<unsigned char>(name[at]));
    const bool all_caps = cap && std::isupper(static_cast<unsigned char>(name[at + 1]));
    out.push_back(name.substr(0, at) +
                  (all_caps ? "RIGHT"
                   : cap    ? "Right"
                            : "right") +
                  name.substr(at + 4));
  }
  const size_t n = name.size();
  if (n >= 2 && (name[0] == 'L' || name[0] == 'l'))  // LFWT, lThigh
    out.push_back((name[0] == 'L' ? "R" : "r") + name.substr(1));
  if (n >= 2 && (name[n - 1] == 'L' || name[n - 1] == 'l'))  // UpperLeg_L, Hip.L, HipL
    out.push_back(name.substr(0, n - 1) + (name[n - 1] == 'L' ? "R" : "r"));
  return out;
}

}  // namespace

FacingGroups find_facing_groups(const Motion& m) {
  static const NamePairs hips = {
      {"UpperLeg_L", "UpperLeg_R"}, {"lThigh", "rThigh"}, {"LFWT", "RFWT"}, {"LBWT", "RBWT"},
      {"LeftUpLeg", "RightUpLeg"},  {"LHip", "RHip"}};
  static const NamePairs shoulders = {{"Shoulder_L", "Shoulder_R"},
                                      {"lShldr", "rShldr"},
                                      {"LFSH", "RFSH"},
                                      {"LBSH", "RBSH"},
                                      {"LeftShoulder", "RightShoulder"}};
  if (FacingGroups g = groups_from_pairs(m, hips, "hips"); g.found()) return g;
  if (FacingGroups g = groups_from_pairs(m, shoulders, "shoulders"); g.found()) return g;
  FacingGroups g;
  for (int i = 0; i < m.points; ++i)
    for (const std::string& r : right_candidates(m.names[i]))
      if (const int j = m.point_index(r); j >= 0 && j != i) {
        g.left.push_back(i);
        g.right.push_back(j);
        break;
      }
  if (g.found()) g.source = "mirrored names";
  return g;
}

std::vector<int> mirror_partners(const Motion& m) {
  std::vector<int> out(m.points);
  for (int i = 0; i < m.points; ++i) out[i] = i;
  bool any = false;
  for (int i = 0; i < m.points; ++i)
    for (const std::string& r : right_candidates(m.names[i]))
      if (const int j = m.point_index(r); j >= 0 && j != i && out[i] == i && out[j] == j) {
        out[i] = j, out[j] = i, any = true;
        break;
      }
  if (!any) out.clear();
  return out;
}

FacingGroups require_facing_groups(const Motion& m, const std::string& what) {
  FacingGroups g = find_facing_groups(m);
  if (!g.found())
    throw_bad_input(what,
                    "cannot remove orientation: no left/right points found; expected hip points "
                    "(UpperLeg_L/UpperLeg_R, lThigh/rThigh, LFWT+LBWT/RFWT+RBWT), shoulder points "
                    "(Shoulder_L/Shoulder_R, lShldr/rShldr, LFSH/RFSH) or mirrored names "
                    "(Left*/Right*, L*/R*, *_L/*_R)");
  return g;
}

std::vector<float> facing_yaws(const Motion& m, const std::vector<int>& left,
                               const std::vector<int>& right) {
  const auto [a, b] = rotation_plane(m.up);
  std::vector<float> yaws(m.frames, 0.0f);
  double previous = 0.0;
  int first_measured = -1;
  for (int f = 0; f < m.frames; ++f) {
    // Lateral vector (left - right) in the rotation plane, from valid samples only.
    double side[2][2] = {{0, 0}, {0, 0}};
    int count[2] = {0, 0};
    for (int s = 0; s < 2; ++s)
      for (int p : s == 0 ? left : right)
        if (m.is_valid(f, p)) {
          side[s][0] += m.at(f, p)[a];
          side[s][1] += m.at(f, p)[b];
          ++count[s];
        }
    double yaw = previous;
    if (count[0] && count[1]) {
      const double la = side[0][0] / count[0] - side[1][0] / count[1];
      const double lb = side[0][1] / count[0] - side[1][1] / count[1];
      // Facing = lateral × up = (lb, -la) in the (a, b) plane, since a × b = up.
      if (la * la + lb * lb > 1e-20) {
        yaw = std::atan2(-la, lb) - forward_angle(m.up);
        if (first_measured >= 0)
          yaw -= 2 * M_PI * std::round((yaw - previous) / (2 * M_PI));
        else
          first_measured = f;
      }
    }
    yaws[f] = float(yaw);
    previous = yaw;
  }
  // Frames before the first measurable one take its yaw rather than 0.
  for (int f = 0; f < first_measured; ++f) yaws[f] = yaws[first_measured];
  return yaws;
}

}  // namespace choreo
