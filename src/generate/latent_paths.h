// The pose autoencoder's latent space as a drawing surface: a take's trajectory (and its 2-D PCA
// plane, for plotting and for drawing), decoding a drawn path into a dance, the paper's
// sinusoidal perturbation, interpolation, and the projection of VAE phrases into this space
// (the paper's Figures 5, 7, 9, 11). Torch-free header: the CLI (`choreo latent ...`) and the
// studio (/api/latent) call these.
//
//   Model ae = Model::load("poses.choreo");
//   LatentTrajectory tr = encode_trajectory(ae, take);          // (T, Z) + plane + (T, 2)
//   Motion back = decode_trajectory(ae, tr.codes, tr.frames, &tr.transforms);
//   std::vector<float> wavy = perturb_trajectory(tr.codes, tr.frames, ae.latent(), {...}, fps);
//   std::vector<float> path = resample_path(points, rows, dims, frames);   // Catmull-Rom
//   LatentMap map = fit_latent_map(ae, {&take_a, &take_b});           // a plane for many takes
//   Motion drawn = decode_drawn_path(ae, xy, rows, 2, frames, &map.plane);
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "models/model.h"
#include "motion/motion.h"

namespace choreo {

// The plane of the two leading principal axes of a set of latent codes: p2 = axes · (z − mean);
// a 2-D point lifts back to z = mean + axesᵀ p2.
struct LatentPlane {
  int latent = 0;
  std::vector<float> mean;  // Z
  std::vector<float> axes;  // 2 * Z, unit rows
  std::string to_json() const;
  // Throws choreo::Error naming `what` for a malformed file.
  static LatentPlane from_json(const std::string& text, const std::string& what);
};

struct LatentTrajectory {
  int frames = 0;
  int latent = 0;
  std::vector<float> codes;       // (T, Z)
  std::vector<float> projected;   // (T, 2) in `plane`
  LatentPlane plane;
  std::vector<FrameTransform> transforms;  // the take's, to put a decoded path back in its room
};

LatentPlane fit_latent_plane(const std::vector<float>& codes, int rows, int latent);
std::vector<float> project_to_plane(const LatentPlane& plane, const std::vector<float>& codes, int rows);
std::vector<float> lift_from_plane(const LatentPlane& plane, const std::vector<float>& points, int rows);

// Throws for a model that is not a pose AE or points that differ from it.
LatentTrajectory encode_trajectory(const Model& ae, const Motion& take);
// (rows, Z) -> a take of `rows` frames; transforms null = at the origin facing forward.
Motion decode_trajectory(const Model& ae, const std::vector<float>& codes, int rows,
                         const std::vector<FrameTransform>* transforms);

// A path of `rows` points of `dims` values passing through every point, resampled to `frames`
// evenly spaced samples with centripetal-free uniform Catmull-Rom splines (the ends repeat the
// first and last point), so a few points drawn by hand become a smooth curve.
std::vector<float> resample_path(const std::vector<float>& points, int rows, int dims, int frames);

struct Perturbation {
  float amplitude = 0.0f;   // a, in latent units
  float frequency = 1.0f;   // f, Hz
  std::vector<int> dims;    // perturbed dimensions; empty = all
  uint64_t seed = 0;        // phases φ_d drawn uniformly in [0, 2π) from this seed
};
// z_d(t) + a · sin(2π f t + φ_d) for t = frame / fps; amplitude 0 returns the codes unchanged.
// Throws for a dimension outside [0, latent).
std::vector<float> perturb_trajectory(const std::vector<float>& codes, int rows, int latent,
                                      const Perturbation& p, float fps);

// Linear interpolation between two latent points over `frames` frames (both ends included).
std::vector<float> interpolate_codes(const std::vector<float>& a, const std::vector<float>& b,
                                     int latent, int frames);

// Reads a path file: NPY (rows, dims) of any dtype parse_npy_array reads, or CSV / whitespace
// text of numbers (a first line that is not numeric is taken as a header). Throws naming the
// file and line (or byte).
std::vector<float> read_path_file(const std::string& path, int* rows, int* dims);
// Writes (rows, dims) as read_path_file reads it: CSV text for a .csv path, else NPY float32.
void write_path_file(const std::string& path, const std::vector<float>& data, int rows, int dims);

// The map of a dancer's poses: every frame of `takes` encoded, the plane of their two leading
// axes fitted to all of them, and each pose's place in it scaled so the farthest lies at 0.95
// (a drawing surface of [-1, 1]²). The studio draws it; a drawn path comes back through
// decode_drawn_path with `plane` and points divided by `scale`.
struct LatentMap {
  int rows = 0;                 // poses, all takes in order
  int latent = 0;
  std::vector<float> codes;     // (rows, Z)
  std::vector<float> points;    // (rows, 2) in the plane, times `scale`
  std::vector<float> times;     // (rows) each pose's place in its take, 0 .. 1
  LatentPlane plane;
  float scale = 1.0f;
};
// Throws choreo::Error (BadArgument) with fewer than two poses in all, or as encode_trajectory.
LatentMap fit_latent_map(const Model& ae, const std::vector<const Motion*>& takes);

// A path drawn by hand into a dance, the one composition the CLI (`latent decode`) and the
// studio (/api/latent/decode) share: `rows` points of `dims` values — latent codes (dims = the
// model's latent size) or 2-D points in `plane` (dims = 2) — resampled to `frames` with
// resample_path, lifted to latent codes when in a plane, decoded at the origin. Resampling
// before lifting is the same curve (a Catmull-Rom spline commutes with the affine lift) on two
// values instead of Z. Throws choreo::Error (BadArgument) naming what was expected for dims
// that fit neither, a plane of another latent size, rows < 1 or frames < 1.
Motion decode_drawn_path(const Model& ae, const std::vector<float>& points, int rows, int dims,
                         int frames, const LatentPlane* plane);

// The pose-AE trajectory of a phrase given in the room (e.g. a VAE sample or variation).
LatentTrajectory project_into_pose_space(const Model& ae, const Motion& phrase);

}  // namespace choreo
