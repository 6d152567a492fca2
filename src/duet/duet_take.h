// A duet take: two dancers in one Motion, every point named "lead:NAME" or "follow:NAME", the
// lead's points first. So every format that carries point names carries a couple as it is (JSON,
// NPY with its takes.json, C3D, CSV); BVH, which holds one figure, is written one file per dancer
// (export/bvh_export.h). The two skeletons sit side by side as two roots of one forest. Torch-free.
//
//   Motion duet = join_duet(lead, follow, "60_02.bvh", "61_02.bvh");   // frame-synchronised
//   DuetPair pair = split_duet(duet, "duet.json");                    // back to two solo takes
#pragma once

#include <string>
#include <vector>

#include "motion/motion.h"

namespace choreo {

enum class DuetRole { Lead, Follow };

const char* to_string(DuetRole role);  // "lead" | "follow"
// "lead" | "follow"; throws choreo::Error (BadArgument) naming `what` and the two words.
DuetRole parse_duet_role(const std::string& text, const std::string& what = "--role");
DuetRole other_role(DuetRole role);

struct DuetPair {
  Motion lead;
  Motion follow;
  const Motion& dancer(DuetRole role) const { return role == DuetRole::Lead ? lead : follow; }
};

// True when every point is named lead:… or follow:… and both roles have points.
bool is_duet(const Motion& take);

// The two dancers as one take. Both must have the same frame count, frame rate, up axis and
// unit; throws choreo::Error (BadArgument) naming `lead_what` / `follow_what` and what differs
// ("60_02.bvh has 2101 frames at 120 fps, 61_02.bvh 2090: a duet's dancers must be
// frame-synchronised"). A take that is already a duet is refused. The skeleton is kept when both
// have one, edges and validity masks always.
Motion join_duet(const Motion& lead, const Motion& follow, const std::string& lead_what,
                 const std::string& follow_what);

// The inverse of join_duet, exactly: names lose their prefix. Throws choreo::Error (BadInput)
// naming `what` for a take that is not a duet ("duet.json: not a duet take: point 3 'hip' is
// neither lead:… nor follow:…").
DuetPair split_duet(const Motion& duet, const std::string& what);

// Where one dancer of a duet goes when a format holds one figure (BVH, GLB): "out.bvh" ->
// "out_lead.bvh" / "out_follow.bvh".
std::string duet_dancer_path(const std::string& path, DuetRole role);

}  // namespace choreo
