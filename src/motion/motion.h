// Motion: the one in-memory type every reader produces and every writer, model and the studio
// consume. Positions are frames × points × 3 float32, row-major (frame-major), in `unit` with
// `up` as the vertical axis. Nothing here depends on LibTorch.
//
//   choreo::Motion m = choreo::read_motion("take.bvh");   // see motion/io.h
//   float* p = m.at(frame, point);                          // p[0], p[1], p[2] = x, y, z
//   if (!m.is_valid(frame, point)) { ... }                  // C3D gaps
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace choreo {

using Vec3 = std::array<float, 3>;

enum class UpAxis { Y, Z };
enum class Unit { Unknown, Millimetre, Centimetre, Metre };

// Rotation order of one BVH joint, as written in its CHANNELS line ("ZXY" = Zrotation, then
// Xrotation, then Yrotation: R = Rz * Rx * Ry applied to column vectors).
struct JointChannels {
  std::string rotation_order;       // e.g. "ZXY"; empty when the joint has no rotation channels
  bool has_translation = false;     // Xposition/Yposition/Zposition present
  std::vector<std::string> names;   // channel names in file order, e.g. {"Xposition", ...}
};

// A hierarchy, kept when the source has one (BVH). parents[i] < i, -1 for the root.
struct Skeleton {
  std::vector<int> parents;
  std::vector<Vec3> offsets;               // rest offset of each point from its parent
  std::vector<JointChannels> channels;     // per point; empty when not from a BVH
};

// A stick-figure line between the *average* positions of two groups of points, as the paper's
// figures draw them (a group of one is a plain joint-to-joint bone).
struct Edge {
  std::vector<int> from;
  std::vector<int> to;
};

struct Motion {
  int frames = 0;
  int points = 0;
  float fps = 30.0f;
  std::vector<std::string> names;   // one per point
  std::vector<float> positions;     // frames * points * 3
  std::vector<uint8_t> valid;       // frames * points, 1 = observed; empty means all valid
  std::optional<Skeleton> skeleton;
  std::vector<Edge> edges;
  UpAxis up = UpAxis::Y;
  Unit unit = Unit::Unknown;
  // What a reader could not tell or chose to leave out, for reports (`choreo inspect`); no
  // writer stores these.
  bool up_known = true;           // false: `up` is the format's convention, the data did not say
  int skipped_model_outputs = 0;  // C3D: model outputs (angles, forces ...) not read as points

  Motion() = default;
  Motion(int frames, int points, float fps);  // zero positions, names "p0".."pN-1"

  float* at(int frame, int point) { return &positions[(size_t(frame) * points + point) * 3]; }
  const float* at(int frame, int point) const {
    return &positions[(size_t(frame) * points + point) * 3];
  }
  bool has_mask() const { return !valid.empty(); }
  bool is_valid(int frame, int point) const {
    return valid.empty() || valid[size_t(frame) * points + point] != 0;
  }
  void set_valid(int frame, int point, bool ok);  // allocates the mask on first invalid sample
  size_t missing_samples() const;
  double duration_seconds() const { return fps > 0 ? frames / double(fps) : 0.0; }
  int point_index(const std::string& name) const;  // -1 when absent

  // A copy holding frames [begin, end).
  Motion slice(int begin, int end) const;
  // A copy holding only the listed points (skeleton dropped unless every parent is kept).
  Motion select_points(const std::vector<int>& indices) const;
  // Checks internal consistency (sizes, parents, edges); throws choreo::Error naming `what`.
  void validate(const std::string& what = "motion") const;
};

const char* to_string(UpAxis up);
const char* to_string(Unit unit);
UpAxis parse_up_axis(const std::string& text);  // "y" | "z"
Unit parse_unit(const std::string& text);       // "mm" | "cm" | "m" | "unknown"
// Millimetres per one unit (1 for mm, 10 for cm, 1000 for m); 0 when unknown.
double millimetres_per_unit(Unit unit);

// `names` with every repeat made unique: the first keeps its name, the k-th repeat becomes
// "NAME~k" (k = 2, 3 ...; a k whose name is already taken is skipped). Unique lists come back
// unchanged.
std::vector<std::string> unique_names(const std::vector<std::string>& names);

// The one same-points check (generation against a model, metrics against a reference): throws
// choreo::Error (BadArgument) unless `take` has `points` points named as `names`, e.g.
//   "the prompt has 43 points, the model has 15"
//   "generated take: point 1 is 'RTOE', the reference's is 'LTOE'"
// Names are compared only when neither side has the default names p0, p1, ... (NPY).
void require_same_points(const Motion& take, int points, const std::vector<std::string>& names,
                         const std::string& what, const std::string& other);

// A float32 as the decimal it was written from: the double whose shortest text is the float's
// shortest text (29.97f gives 29.97, not 29.969999313354492), for JSON reports and indexes.
double as_written(float value);

}  // namespace choreo
