#include <gtest/gtest.h>

#include <cmath>
#include <nlohmann/json.hpp>
#include <random>

#include "motion/error.h"
#include "preprocess/pca.h"
#include "preprocess_fixtures.h"

namespace choreo {
namespace {

// (rows, 5) data from 3 latent factors with very different scales, plus small noise.
std::vector<float> correlated(int rows) {
  std::mt19937 rng(11);
  std::normal_distribution<float> n(0.0f, 1.0f);
  std::vector<float> x;
  for (int r = 0; r < rows; ++r) {
    const float a = 10 * n(rng), b = 5 * n(rng), c = 0.5f * n(rng);
    for (float v : {a + b, a - b, 2 * a + c, b + c + 7, 0.01f * n(rng) - 3}) x.push_back(v);
  }
  return x;
}

double total_variance(const std::vector<float>& x, int rows, int dims) {
  double total = 0;
  for (int d = 0; d < dims; ++d) {
    double mean = 0, sq = 0;
    for (int r = 0; r < rows; ++r) mean += x[size_t(r) * dims + d];
    mean /= rows;
    for (int r = 0; r < rows; ++r) sq += std::pow(x[size_t(r) * dims + d] - mean, 2);
    total += sq / (rows - 1);
  }
  return total;
}

TEST(PreprocessPcaTest, KeepingEverythingInvertsExactly) {
  const std::vector<float> x = correlated(500);
  const Pca pca = fit_pca(x.data(), 500, 5, 1.0);
  // Four independent sources in five dims: the fifth direction has no variance to keep.
  EXPECT_EQ(pca.components, 4);
  EXPECT_NEAR(pca.explained, 1.0, 1e-9);
  const std::vector<float> codes = pca.transform(x.data(), 500);
  ASSERT_EQ(codes.size(), 500u * 4);
  EXPECT_LT(test::max_abs_diff(pca.inverse(codes.data(), 500), x), 1e-4);
}

TEST(PreprocessPcaTest, ComponentsAreSortedOrthonormalAndKeepTheAskedVariance) {
  const std::vector<float> x = correlated(500);
  const Pca pca = fit_pca(x.data(), 500, 5, 0.95);
  EXPECT_EQ(pca.components, 2);  // the two big factors carry > 99 % of the variance
  EXPECT_GE(pca.explained, 0.95);
  for (int k = 1; k < pca.components; ++k) EXPECT_GE(pca.variances[k - 1], pca.variances[k]);
  for (int i = 0; i < pca.components; ++i)
    for (int j = 0; j < pca.components; ++j) {
      double dot = 0;
      for (int d = 0; d < 5; ++d) dot += pca.basis[i * 5 + d] * pca.basis[j * 5 + d];
      EXPECT_NEAR(dot, i == j ? 1.0 : 0.0, 1e-5);
    }
  // The codes' variances are the component variances; their sum is the kept fraction.
  const std::vector<float> codes = pca.transform(x.data(), 500);
  const double kept = total_variance(codes, 500, pca.components);
  EXPECT_NEAR(kept / total_variance(x, 500, 5), pca.explained, 1e-4);
  EXPECT_NEAR(pca.mean[4], -3.0, 0.01);
}

TEST(PreprocessPcaTest, SurvivesJson) {
  const std::vector<float> x = correlated(100);
  const Pca pca = fit_pca(x.data(), 100, 5, 0.9);
  const Pca back = Pca::from_json(nlohmann::json::parse(pca.to_json().dump()));
  EXPECT_EQ(back.dims, 5);
  EXPECT_EQ(back.components, pca.components);
  EXPECT_EQ(back.basis, pca.basis);
  EXPECT_EQ(back.mean, pca.mean);
  EXPECT_EQ(back.variances, pca.variances);
  EXPECT_DOUBLE_EQ(back.explained, pca.explained);
}

TEST(PreprocessPcaTest, FromJsonNamesTheBadKey) {
  const std::vector<float> x = correlated(100);
  const nlohmann::json good = fit_pca(x.data(), 100, 5, 0.9).to_json();
  auto error = [&](const std::function<void(nlohmann::json&)>& edit) -> std::string {
    nlohmann::json j = good;
    edit(j);
    try {
      Pca::from_json(j);
    } catch (const Error& e) {
      return e.what();
    }
    return "no error";
  };
  EXPECT_EQ(error([](nlohmann::json& j) { j.erase("basis"); }), "pca: missing key 'basis'");
  EXPECT_EQ(error([](nlohmann::json& j) { j["mean"].push_back(1.0); }),
            "pca: key 'mean' holds 6 values, expected 5");
  EXPECT_EQ(error([](nlohmann::json& j) { j["dims"] = "five"; }),
            "pca: key 'dims' must be a non-negative integer, got \"five\"");
  EXPECT_EQ(error([](nlohmann::json& j) { j["components"] = 9; }),
            "pca: key 'components' (9) exceeds 'dims' (5)");
  EXPECT_EQ(error([](nlohmann::json& j) { j["variances"][0] = "x"; }),
            "pca: key 'variances' must be an array of numbers");
}

TEST(PreprocessPcaTest, RejectsBadArguments) {
  const std::vector<float> x = correlated(10);
  try {
    fit_pca(x.data(), 10, 5, 1.5);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_STREQ(e.what(), "fit_pca: the variance to keep must be in (0, 1], got 1.5");
  }
  EXPECT_THROW(fit_pca(x.data(), 1, 5, 0.9), Error);
}

}  // namespace
}  // namespace choreo
