// glTF 2.0 binary (GLB) writer: the fitted hierarchy of bvh_export.h as named nodes in their rest
// pose, one animation (a rotation channel for every joint, translation for the root and for
// joints that move freely) at the take's frame rate, and — unless `mesh` is off — a simple
// skinned figure (a capsule along every bone, a larger one for the head, one material) so it
// shows as a body in any viewer. Written by hand with nlohmann-json for the JSON chunk: the
// format is small, no Debian package writes glTF, and the npm writers would put Node.js between
// choreo and its output. Checked by the Khronos glTF validator and three.js's GLTFLoader
// (tests/export/gltf_*).
//
//   BvhExport fitted = fit_bvh(take, take, {.unit = Unit::Metre});   // glTF is metres, Y up
//   write_file_atomically("dance.glb", format_glb(fitted.take, {}));
#pragma once

#include <string>

#include "export/bvh_writer.h"

namespace choreo {

struct GlbOptions {
  bool mesh = true;              // false: the bare skeleton (--no-mesh)
  std::string generator = "choreo";
  std::string animation = "dance";  // the animation's name
};

// The GLB file's bytes. `take` must be in metres and Y up, the fit's convention (glTF's axes
// and unit). Throws (BadArgument) for a non-finite value, a parent after its child, or no frame.
std::string format_glb(const BvhTake& take, const GlbOptions& options);

}  // namespace choreo
