#include "motion/presets.h"

#include <algorithm>
#include <sstream>

namespace choreo {

namespace {

std::vector<std::string> split_words(const std::string& s) {
  std::istringstream in(s);
  std::vector<std::string> out;
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

using GroupPair = std::pair<std::vector<std::string>, std::vector<std::string>>;

// The paper's marker groups (shared/reference/vicon-53-markers.md, from the authors' code).
std::vector<GroupPair> vicon53_groups() {
  const char* rows[][2] = {
      {"LHEL", "LTOE"}, {"RHEL", "RTOE"},
      {"LKNE LKNI", "LHEL"}, {"RKNE RKNI", "RHEL"},
      {"LKNE LKNI", "LFWT RFWT LBWT RBWT"}, {"RKNE RKNI", "LFWT RFWT LBWT RBWT"},
      {"LFWT RFWT LBWT RBWT", "STRN T10"}, {"STRN T10", "CLAV C7"},
      {"CLAV C7", "LFSH LBSH"}, {"CLAV C7", "RFSH RBSH"},
      {"LFSH LBSH", "LELB LIEL"}, {"RFSH RBSH", "RELB RIEL"},
      {"LELB LIEL", "LOWR LIWR"}, {"RELB RIEL", "ROWR RIWR"},
      {"LFHD", "LBHD"}, {"LBHD", "RBHD"}, {"RBHD", "RFHD"}, {"RFHD", "LFHD"},
      {"LFHD", "ARIEL"}, {"LBHD", "ARIEL"}, {"RBHD", "ARIEL"}, {"RFHD", "ARIEL"},
  };
  std::vector<GroupPair> out;
  for (auto& r : rows) out.push_back({split_words(r[0]), split_words(r[1])});
  return out;
}

PointPreset make_vicon53() {
  PointPreset p;
  p.name = "vicon-53";
  p.names = split_words(
      "ARIEL C7 CLAV LANK LBHD LBSH LBWT LELB LFHD LFRM LFSH LFWT LHEL LIEL LIHAND LIWR LKNE "
      "LKNI LMT1 LMT5 LOHAND LOWR LSHN LTHI LTOE LUPA MBWT MFWT RANK RBHD RBSH RBWT RELB RFHD "
      "RFRM RFSH RFWT RHEL RIEL RIHAND RIWR RKNE RKNI RMT1 RMT5 ROHAND ROWR RSHN RTHI RTOE RUPA "
      "STRN T10");
  Motion names_only;
  names_only.points = int(p.names.size());
  names_only.names = p.names;
  p.edges = edges_from_groups(names_only, vicon53_groups());
  return p;
}

PointPreset make_web15() {
  PointPreset p;
  p.name = "web-15";
  for (int i = 0; i < 15; ++i) p.names.push_back("v" + std::to_string(i));
  const int pairs[][2] = {{0, 10}, {0, 8},  {0, 4},  {0, 2},  {10, 8}, {10, 4}, {10, 2},
                          {8, 4},  {8, 2},  {4, 2},  {0, 1},  {1, 9},  {9, 11}, {1, 3},
                          {3, 5},  {1, 14}, {14, 12}, {12, 13}, {14, 6}, {6, 7}};
  for (auto& e : pairs) p.edges.push_back(Edge{{e[0]}, {e[1]}});
  return p;
}

bool names_are_default(const Motion& m) {
  for (int i = 0; i < m.points; ++i)
    if (m.names[i] != "p" + std::to_string(i)) return false;
  return true;
}

}  // namespace

const PointPreset& vicon53_preset() {
  static const PointPreset p = make_vicon53();
  return p;
}

const PointPreset& web15_preset() {
  static const PointPreset p = make_web15();
  return p;
}

std::vector<Edge> edges_from_skeleton(const Skeleton& skeleton) {
  std::vector<Edge> out;
  for (int i = 0; i < int(skeleton.parents.size()); ++i)
    if (skeleton.parents[i] >= 0) out.push_back(Edge{{skeleton.parents[i]}, {i}});
  return out;
}

std::vector<Edge> edges_from_groups(const Motion& m, const std::vector<GroupPair>& groups) {
  std::vector<Edge> out;
  auto resolve = [&](const std::vector<std::string>& names) {
    std::vector<int> idx;
    for (auto& n : names)
      if (int i = m.point_index(n); i >= 0) idx.push_back(i);
    return idx;
  };
  for (auto& [from, to] : groups) {
    Edge e{resolve(from), resolve(to)};
    if (!e.from.empty() && !e.to.empty()) out.push_back(e);
  }
  return out;
}

std::string apply_matching_preset(Motion& m) {
  if (!m.edges.empty()) return "";
  if (m.skeleton) {
    m.edges = edges_from_skeleton(*m.skeleton);
    return "";
  }
  // Marker data: the paper's groups need most of the 53 labels present (C3D files often carry
  // a subset or extra helper markers).
  const auto& vicon = vicon53_preset();
  int found = 0;
  for (auto& n : vicon.names) found += m.point_index(n) >= 0;
  if (found >= 40) {
    m.edges = edges_from_groups(m, vicon53_groups());
    return vicon.name;
  }
  if (names_are_default(m) && m.points == 53) {
    m.names = vicon.names;
    m.edges = vicon.edges;
    return vicon.name;
  }
  const auto& web = web15_preset();
  bool web_names = m.points == 15;
  for (int i = 0; web_names && i < 15; ++i) web_names = m.names[i] == web.names[i];
  if (m.points == 15 && (names_are_default(m) || web_names)) {
    m.names = web.names;
    m.edges = web.edges;
    return web.name;
  }
  return "";
}

}  // namespace choreo
