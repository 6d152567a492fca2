// FID_k: the Fréchet distance between the statistics (mean, covariance) of kinetic features of
// generated and real motion, after AIST++ (Li et al. 2021, "AI Choreographer"). Torch-free.
//
//   KineticFeatures ref = kinetic_features(real_takes, {});       // (windows, 3 * points)
//   KineticFeatures gen = kinetic_features({generated}, {});
//   double fid = kinetic_fid(gen, ref);                            // 0 for identical sets
//
// Features of one window, per point p (units of the take, per second):
//   mean horizontal kinetic energy  ½ mean |v_h|²
//   mean vertical kinetic energy    ½ mean v_up²
//   mean energy expenditure         mean |a|
// Each feature is standardised by the reference's mean and standard deviation before the
// distance is taken, so the number is unit-free and comparable across datasets.
#pragma once

#include <vector>

#include "motion/motion.h"

namespace choreo {

struct KineticOptions {
  double window_seconds = 1.0;  // length of one feature window
  double stride_seconds = 0.5;  // between window starts
};

struct KineticFeatures {
  int dims = 0;               // 3 * points
  int windows = 0;            // rows
  std::vector<double> rows;   // windows * dims
};

// Windows of every take (all takes must have the same point count); a take shorter than one
// window contributes one window over its whole length (if it has at least 4 frames).
KineticFeatures kinetic_features(const std::vector<const Motion*>& takes,
                                 const KineticOptions& options);

// Fréchet distance |μg − μr|² + tr(Σg + Σr − 2 (Σr^½ Σg Σr^½)^½) between the two feature sets,
// both standardised by `reference`'s per-feature mean and standard deviation (a standard
// deviation below 1e-6 × the largest one is floored there so that constant features do not blow
// up). Both sets need the same dims and at least one window; a single window has zero covariance.
double kinetic_fid(const KineticFeatures& generated, const KineticFeatures& reference);

// The Fréchet distance between two Gaussians given as means (n) and covariances (n × n,
// row-major). Exposed for tests.
double frechet_distance(const std::vector<double>& mu1, const std::vector<double>& cov1,
                        const std::vector<double>& mu2, const std::vector<double>& cov2);

}  // namespace choreo
