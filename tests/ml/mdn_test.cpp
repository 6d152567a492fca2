// The MDN negative log-likelihood against a brute-force reference computed in double by a
// plain loop, and its stability for targets far from every component.
#include <gtest/gtest.h>
#include <torch/torch.h>

#include <cmath>

#include "models/mdn.h"

namespace choreo {
namespace {

// -log Σ_i α_i N(t; μ_i, σ_i² I), computed directly from the appendix formula in double.
double reference_nll(const std::vector<double>& logits, const std::vector<std::vector<double>>& mu,
                     const std::vector<double>& sigma, const std::vector<double>& t) {
  double zsum = 0;
  for (double l : logits) zsum += std::exp(l);
  double p = 0;
  const double c = double(t.size());
  for (size_t i = 0; i < logits.size(); ++i) {
    double sq = 0;
    for (size_t d = 0; d < t.size(); ++d) sq += (t[d] - mu[i][d]) * (t[d] - mu[i][d]);
    double phi = std::exp(-sq / (2 * sigma[i] * sigma[i])) /
                 (std::pow(2 * M_PI, c / 2) * std::pow(sigma[i], c));
    p += std::exp(logits[i]) / zsum * phi;
  }
  return -std::log(p);
}

TEST(Mdn, NllEqualsBruteForceReference) {
  // Hand-picked: 3 components in 4 dims.
  std::vector<double> logits = {0.3, -1.2, 0.7};
  std::vector<std::vector<double>> mu = {{0.1, 0.2, -0.3, 0.4}, {1.0, -1.0, 0.5, 0.0}, {-0.2, 0.0, 0.1, 0.3}};
  std::vector<double> sigma = {0.5, 1.5, 0.8};
  std::vector<double> t = {0.0, 0.1, -0.2, 0.5};
  MdnParams p;
  p.logits = torch::tensor(std::vector<float>(logits.begin(), logits.end()));
  std::vector<float> flat;
  for (auto& r : mu) flat.insert(flat.end(), r.begin(), r.end());
  p.means = torch::tensor(flat).view({3, 4});
  std::vector<float> ls;
  for (double s : sigma) ls.push_back(float(std::log(s)));
  p.log_sigma = torch::tensor(ls);
  torch::Tensor target = torch::tensor(std::vector<float>(t.begin(), t.end()));
  double got = mdn_nll(p, target).item<double>();
  EXPECT_NEAR(got, reference_nll(logits, mu, sigma, t), 1e-5);
}

TEST(Mdn, PerDimensionSigmaMatchesIsotropicWhenEqual) {
  torch::manual_seed(3);
  MdnParams iso{torch::randn({2, 3}), torch::randn({2, 3, 5}), torch::randn({2, 3}) * 0.3};
  MdnParams per{iso.logits, iso.means, iso.log_sigma.unsqueeze(-1).expand({2, 3, 5}).contiguous()};
  torch::Tensor t = torch::randn({2, 5});
  EXPECT_TRUE(torch::allclose(mdn_nll(iso, t), mdn_nll(per, t), 1e-5, 1e-5));
}

TEST(Mdn, FarAwayTargetStaysFinite) {
  // 159 dims (53 markers), target 1e3 away from every mean: each density is 0 in float and in
  // double, yet the log-sum-exp NLL is finite and has finite gradients.
  MdnParams p;
  p.logits = torch::zeros({3}, torch::requires_grad());
  p.means = torch::zeros({3, 159}, torch::requires_grad());
  p.log_sigma = torch::zeros({3}, torch::requires_grad());
  torch::Tensor target = torch::full({159}, 1e3);
  torch::Tensor nll = mdn_nll(p, target);
  ASSERT_TRUE(std::isfinite(nll.item<double>()));
  EXPECT_GT(nll.item<double>(), 1e7);  // ≈ 159e6 / 2
  nll.backward();
  EXPECT_TRUE(torch::isfinite(p.means.grad()).all().item<bool>());
  EXPECT_TRUE(torch::isfinite(p.log_sigma.grad()).all().item<bool>());
}

TEST(Mdn, HeadShapes) {
  MdnHead head(16, /*outputs=*/6, /*mixtures=*/3, /*per_dim_sigma=*/false);
  MdnParams p = head->forward(torch::randn({2, 5, 16}));  // (B, T, H)
  EXPECT_EQ(p.logits.sizes(), (std::vector<int64_t>{2, 5, 3}));
  EXPECT_EQ(p.means.sizes(), (std::vector<int64_t>{2, 5, 3, 6}));
  EXPECT_EQ(p.log_sigma.sizes(), (std::vector<int64_t>{2, 5, 3}));
  MdnHead per(16, 6, 3, true);
  EXPECT_EQ(per->forward(torch::randn({4, 16})).log_sigma.sizes(), (std::vector<int64_t>{4, 3, 6}));
}

}  // namespace
}  // namespace choreo
