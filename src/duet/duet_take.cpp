#include "duet/duet_take.h"

#include <fmt/format.h>

#include <algorithm>

#include "motion/error.h"

namespace choreo {
namespace {

bool starts_with(const std::string& s, const std::string& prefix) {
  return s.compare(0, prefix.size(), prefix) == 0;
}

// The role a point's name gives it; false when neither.
bool role_of_name(const std::string& name, DuetRole* role) {
  if (starts_with(name, "lead:")) return *role = DuetRole::Lead, true;
  if (starts_with(name, "follow:")) return *role = DuetRole::Follow, true;
  return false;
}

std::string describe_length(const Motion& m) { return fmt::format("{} frames at {:g} fps", m.frames, m.fps); }

}  // namespace

const char* to_string(DuetRole role) { return role == DuetRole::Lead ? "lead" : "follow"; }

DuetRole parse_duet_role(const std::string& text, const std::string& what) {
  if (text == "lead") return DuetRole::Lead;
  if (text == "follow") return DuetRole::Follow;
  throw_bad_argument(fmt::format("{} must be lead or follow, not '{}'", what, printable(text)));
}

DuetRole other_role(DuetRole role) { return role == DuetRole::Lead ? DuetRole::Follow : DuetRole::Lead; }

bool is_duet(const Motion& take) {
  bool lead = false, follow = false;
  for (const std::string& name : take.names) {
    DuetRole role;
    if (!role_of_name(name, &role)) return false;
    (role == DuetRole::Lead ? lead : follow) = true;
  }
  return lead && follow;
}

Motion join_duet(const Motion& lead, const Motion& follow, const std::string& lead_what,
                 const std::string& follow_what) {
  for (const auto* m : {&lead, &follow}) {
    const std::string& what = m == &lead ? lead_what : follow_what;
    if (is_duet(*m)) throw_bad_argument(what + " is already a duet take (its points are lead:… and follow:…)");
    if (m->frames == 0) throw_bad_argument(what + " has no frames");
  }
  if (lead.frames != follow.frames || lead.fps != follow.fps)
    throw_bad_argument(fmt::format(
        "{} has {}, {} {}: a duet's dancers must be frame-synchronised{}", lead_what,
        describe_length(lead), follow_what, describe_length(follow),
        lead.fps != follow.fps ? " (--fps F resamples both to one rate)" : ""));
  if (lead.up != follow.up)
    throw_bad_argument(fmt::format("{} is {}-up, {} is {}-up: convert one first (choreo convert --up)",
                                   lead_what, to_string(lead.up), follow_what, to_string(follow.up)));
  if (lead.unit != follow.unit)
    throw_bad_argument(fmt::format("{} is in {}, {} in {}: convert one first (choreo convert --unit)",
                                   lead_what, to_string(lead.unit), follow_what, to_string(follow.unit)));

  Motion duet(lead.frames, lead.points + follow.points, lead.fps);
  duet.up = lead.up;
  duet.unit = lead.unit;
  duet.up_known = lead.up_known && follow.up_known;
  duet.names.clear();
  for (const std::string& n : lead.names) duet.names.push_back("lead:" + n);
  for (const std::string& n : follow.names) duet.names.push_back("follow:" + n);
  for (int f = 0; f < duet.frames; ++f) {
    std::copy_n(lead.at(f, 0), size_t(lead.points) * 3, duet.at(f, 0));
    std::copy_n(follow.at(f, 0), size_t(follow.points) * 3, duet.at(f, lead.points));
  }
  if (lead.has_mask() || follow.has_mask())
    for (int f = 0; f < duet.frames; ++f) {
      for (int p = 0; p < lead.points; ++p) duet.set_valid(f, p, lead.is_valid(f, p));
      for (int p = 0; p < follow.points; ++p) duet.set_valid(f, lead.points + p, follow.is_valid(f, p));
    }
  if (lead.skeleton && follow.skeleton) {
    Skeleton s = *lead.skeleton;
    const Skeleton& b = *follow.skeleton;
    for (int p = 0; p < follow.points; ++p) {
      s.parents.push_back(b.parents[p] < 0 ? -1 : b.parents[p] + lead.points);
      s.offsets.push_back(b.offsets[p]);
    }
    // Channels only when both have them, so the forest stays consistent.
    if (!s.channels.empty() && !b.channels.empty())
      s.channels.insert(s.channels.end(), b.channels.begin(), b.channels.end());
    else
      s.channels.clear();
    duet.skeleton = s;
  }
  duet.edges = lead.edges;
  for (Edge e : follow.edges) {
    for (int& i : e.from) i += lead.points;
    for (int& i : e.to) i += lead.points;
    duet.edges.push_back(e);
  }
  duet.validate("duet take");
  return duet;
}

std::string duet_dancer_path(const std::string& path, DuetRole role) {
  const size_t slash = path.find_last_of('/');
  const size_t dot = path.find_last_of('.');
  const bool has_ext = dot != std::string::npos && (slash == std::string::npos || dot > slash);
  const std::string stem = has_ext ? path.substr(0, dot) : path, ext = has_ext ? path.substr(dot) : "";
  return stem + "_" + to_string(role) + ext;
}

DuetPair split_duet(const Motion& duet, const std::string& what) {
  std::vector<int> parts[2];
  for (int p = 0; p < duet.points; ++p) {
    DuetRole role;
    if (!role_of_name(duet.names[p], &role))
      throw_bad_input(what, fmt::format("not a duet take: point {} '{}' is neither lead:… nor follow:… "
                                        "(choreo duet join makes one)", p, printable(duet.names[p])));
    parts[role == DuetRole::Lead ? 0 : 1].push_back(p);
  }
  for (DuetRole role : {DuetRole::Lead, DuetRole::Follow})
    if (parts[role == DuetRole::Lead ? 0 : 1].empty())
      throw_bad_input(what, fmt::format("not a duet take: no {} points", to_string(role)));
  DuetPair pair{duet.select_points(parts[0]), duet.select_points(parts[1])};
  for (Motion* m : {&pair.lead, &pair.follow}) {
    const size_t cut = m == &pair.lead ? 5 : 7;
    for (std::string& n : m->names) n = n.substr(cut);
    if (m->has_mask()) {  // a dancer whose own samples are all observed needs no mask
      bool all = true;
      for (uint8_t v : m->valid) all = all && v;
      if (all) m->valid.clear();
    }
  }
  return pair;
}

}  // namespace choreo
