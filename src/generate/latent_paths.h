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

// The pose-AE trajectory of a phrase given in the room (e.g. a VAE sample or variation).
LatentTrajectory project_into_pose_space(const Model& ae, const Motion& phrase);

}  // namespace choreo
