#include "preprocess/pca.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <cmath>
#include <nlohmann/json.hpp>

#include "motion/error.h"

namespace choreo {

Pca fit_pca(const float* data, int rows, int dims, double keep_variance) {
  if (rows < 2 || dims < 1)
    throw_bad_argument("fit_pca: needs at least 2 rows and 1 dimension, got " +
                       std::to_string(rows) + " x " + std::to_string(dims));
  if (!(keep_variance > 0 && keep_variance <= 1))
    throw_bad_argument("fit_pca: the variance to keep must be in (0, 1], got " +
                       fmt::format("{}", keep_variance));
  // Covariance in double: (D, D) from the centred (rows, D) data.
  Eigen::Map<const Eigen::Matrix<float, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> x(
      data, rows, dims);
  const Eigen::MatrixXd xd = x.cast<double>();
  const Eigen::RowVectorXd mean = xd.colwise().mean();
  const Eigen::MatrixXd centred = xd.rowwise() - mean;
  const Eigen::MatrixXd cov = (centred.transpose() * centred) / double(rows - 1);
  Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(cov);
  if (eig.info() != Eigen::Success) throw_bad_argument("fit_pca: the eigen decomposition failed");
  // Eigen sorts ascending; walk from the largest.
  const Eigen::VectorXd values = eig.eigenvalues().cwiseMax(0.0);
  const double total = values.sum();
  Pca pca;
  pca.dims = dims;
  pca.mean.assign(mean.data(), mean.data() + dims);
  double kept = 0;
  for (int k = dims - 1; k >= 0; --k) {
    if (pca.components > 0 && kept >= keep_variance * total * (1 - 1e-12)) break;
    Eigen::VectorXd axis = eig.eigenvectors().col(k);
    // A fixed sign (largest-magnitude entry positive) so refits give the same codes.
    Eigen::Index big;
    axis.cwiseAbs().maxCoeff(&big);
    if (axis[big] < 0) axis = -axis;
    for (int d = 0; d < dims; ++d) pca.basis.push_back(float(axis[d]));
    pca.variances.push_back(float(values[k]));
    kept += values[k];
    ++pca.components;
  }
  pca.explained = total > 0 ? kept / total : 1.0;
  return pca;
}

std::vector<float> Pca::transform(const float* data, int rows) const {
  std::vector<float> out(size_t(rows) * components);
  for (int r = 0; r < rows; ++r) {
    const float* x = data + size_t(r) * dims;
    for (int k = 0; k < components; ++k) {
      const float* axis = &basis[size_t(k) * dims];
      double acc = 0;
      for (int d = 0; d < dims; ++d) acc += double(x[d] - mean[d]) * axis[d];
      out[size_t(r) * components + k] = float(acc);
    }
  }
  return out;
}

std::vector<float> Pca::inverse(const float* codes, int rows) const {
  std::vector<float> out(size_t(rows) * dims);
  std::vector<double> acc(dims);
  for (int r = 0; r < rows; ++r) {
    acc.assign(mean.begin(), mean.end());
    for (int k = 0; k < components; ++k) {
      const double c = codes[size_t(r) * components + k];
      const float* axis = &basis[size_t(k) * dims];
      for (int d = 0; d < dims; ++d) acc[d] += c * axis[d];
    }
    for (int d = 0; d < dims; ++d) out[size_t(r) * dims + d] = float(acc[d]);
  }
  return out;
}

nlohmann::json Pca::to_json() const {
  return {{"dims", dims},   {"components", components}, {"mean", mean},
          {"basis", basis}, {"variances", variances},   {"explained", explained}};
}

Pca Pca::from_json(const nlohmann::json& j) {
  auto need = [&](const char* key) -> const nlohmann::json& {
    if (!j.is_object() || !j.contains(key))
      throw_bad_input("pca", std::string("missing key '") + key + "'");
    return j[key];
  };
  auto count = [&](const char* key) {
    const nlohmann::json& v = need(key);
    if (!v.is_number_integer() || v.get<int>() < 0)
      throw_bad_input(
          "pca", std::string("key '") + key + "' must be a non-negative integer, got " + v.dump());
    return v.get<int>();
  };
  auto floats = [&](const char* key, size_t expected) {
    const nlohmann::json& v = need(key);
    std::vector<float> out;
    if (v.is_array())
      for (const auto& e : v) {
        if (!e.is_number()) break;
        out.push_back(e.get<float>());
      }
    if (!v.is_array() || out.size() != v.size())
      throw_bad_input("pca", std::string("key '") + key + "' must be an array of numbers");
    if (out.size() != expected)
      throw_bad_input("pca", std::string("key '") + key + "' holds " + std::to_string(out.size()) +
                                 " values, expected " + std::to_string(expected));
    return out;
  };
  Pca p;
  p.dims = count("dims");
  p.components = count("components");
  if (p.components > p.dims)
    throw_bad_input("pca", "key 'components' (" + std::to_string(p.components) +
                               ") exceeds 'dims' (" + std::to_string(p.dims) + ")");
  p.mean = floats("mean", size_t(p.dims));
  p.basis = floats("basis", size_t(p.components) * p.dims);
  p.variances = floats("variances", size_t(p.components));
  const nlohmann::json& e = need("explained");
  if (!e.is_number()) throw_bad_input("pca", "key 'explained' must be a number, got " + e.dump());
  p.explained = e.get<double>();
  return p;
}

}  // namespace choreo
