// PCA fitted to keep a chosen fraction of the variance (the paper: 95 %), with transform and
// inverse. Works on flat row-major (rows, dims) float arrays.
#pragma once

#include <nlohmann/json_fwd.hpp>
#include <vector>

namespace choreo {

struct Pca {
  int dims = 0;                    // input dimension D
  int components = 0;              // kept components K
  std::vector<float> mean;         // D
  std::vector<float> basis;        // K * D, row k = k-th principal axis (unit length)
  std::vector<float> variances;    // K, descending
  double explained = 0.0;          // fraction of the total variance kept

  // (rows, D) -> (rows, K)
  std::vector<float> transform(const float* data, int rows) const;
  // (rows, K) -> (rows, D)
  std::vector<float> inverse(const float* codes, int rows) const;

  nlohmann::json to_json() const;
  static Pca from_json(const nlohmann::json& j);
};

// keep_variance in (0, 1]: the smallest K whose cumulative explained variance reaches it.
Pca fit_pca(const float* data, int rows, int dims, double keep_variance);

}  // namespace choreo
