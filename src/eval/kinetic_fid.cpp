// Kinetic features per window and the Fréchet distance between their Gaussians (Eigen for the
// symmetric matrix square roots).
#include "eval/kinetic_fid.h"

#include <Eigen/Dense>
#include <algorithm>
#include <cmath>

#include "motion/error.h"
#include "preprocess/axes.h"

namespace choreo {

namespace {

// Features of frames [begin, end) of one take: 3 per point, see the header.
void window_features(const Motion& m, int begin, int end, double* out) {
  const int up = up_index(m.up);
  const double fps = m.fps > 0 ? m.fps : 30.0;
  for (int p = 0; p < m.points; ++p) {
    double eh = 0, ev = 0, acc = 0;
    int nv = 0, na = 0;
    for (int f = begin; f + 1 < end; ++f) {
      if (!m.is_valid(f, p) || !m.is_valid(f + 1, p)) continue;
      const float* a = m.at(f, p);
      const float* b = m.at(f + 1, p);
      double h2 = 0;
      for (int k = 0; k < 3; ++k) {
        const double v = (double(b[k]) - a[k]) * fps;
        if (k == up)
          ev += 0.5 * v * v;
        else
          h2 += v * v;
      }
      eh += 0.5 * h2;
      ++nv;
      if (f + 2 < end && m.is_valid(f + 2, p)) {
        const float* c = m.at(f + 2, p);
        double a2 = 0;
        for (int k = 0; k < 3; ++k) {
          const double d = (double(c[k]) - 2.0 * b[k] + a[k]) * fps * fps;
          a2 += d * d;
        }
        acc += std::sqrt(a2);
        ++na;
      }
    }
    out[3 * p + 0] = nv ? eh / nv : 0.0;
    out[3 * p + 1] = nv ? ev / nv : 0.0;
    out[3 * p + 2] = na ? acc / na : 0.0;
  }
}

using Mat = Eigen::MatrixXd;
using Vec = Eigen::VectorXd;

// Symmetric PSD square root; tiny negative eigenvalues from rounding are clamped to zero.
Mat sqrt_psd(const Mat& a) {
  Eigen::SelfAdjointEigenSolver<Mat> es(0.5 * (a + a.transpose()));
  Vec ev = es.eigenvalues().cwiseMax(0.0).cwiseSqrt();
  return es.eigenvectors() * ev.asDiagonal() * es.eigenvectors().transpose();
}

void mean_cov(const Mat& x, Vec* mu, Mat* cov) {
  *mu = x.colwise().mean().transpose();
  Mat c = x.rowwise() - mu->transpose();
  *cov = x.rows() > 1 ? Mat((c.transpose() * c) / double(x.rows() - 1))
                      : Mat::Zero(x.cols(), x.cols());
}

}  // namespace

KineticFeatures kinetic_features(const std::vector<const Motion*>& takes,
                                 const KineticOptions& options) {
  KineticFeatures out;
  if (takes.empty()) return out;
  out.dims = 3 * takes.front()->points;
  for (const Motion* m : takes) {
    if (3 * m->points != out.dims)
      throw_bad_argument("kinetic features: takes have different point counts (" +
                         std::to_string(out.dims / 3) + " and " + std::to_string(m->points) + ")");
    const double fps = m->fps > 0 ? m->fps : 30.0;
    const int window = std::max(4, int(std::lround(options.window_seconds * fps)));
    const int stride = std::max(1, int(std::lround(options.stride_seconds * fps)));
    std::vector<int> starts;
    if (m->frames >= window)
      for (int s = 0; s + window <= m->frames; s += stride) starts.push_back(s);
    else if (m->frames >= 4)
      starts.push_back(0);
    for (int s : starts) {
      out.rows.resize(out.rows.size() + out.dims);
      window_features(*m, s, std::min(m->frames, s + window), &out.rows[out.rows.size() - out.dims]);
      ++out.windows;
    }
  }
  return out;
}

double frechet_distance(const std::vector<double>& mu1, const std::vector<double>& cov1,
                        const std::vector<double>& mu2, const std::vector<double>& cov2) {
  const int n = int(mu1.size());
  Eigen::Map<const Vec> m1(mu1.data(), n), m2(mu2.data(), n);
  Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> c1(
      cov1.data(), n, n),
      c2(cov2.data(), n, n);
  const Mat s2 = sqrt_psd(c2);
  const Mat cross = sqrt_psd(s2 * Mat(c1) * s2);
  const double d = (m1 - m2).squaredNorm() + c1.trace() + c2.trace() - 2.0 * cross.trace();
  return std::max(0.0, d);
}

double kinetic_fid(const KineticFeatures& generated, const KineticFeatures& reference) {
  if (generated.dims != reference.dims)
    throw_bad_argument("FID_k: generated and reference features differ in size (" +
                       std::to_string(generated.dims) + " vs " + std::to_string(reference.dims) +
                       ")");
  if (generated.windows == 0 || reference.windows == 0)
    throw_bad_argument("FID_k: need at least one feature window on each side (takes of >= 4 frames)");
  const int n = reference.dims;
  Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>> r(
      reference.rows.data(), reference.windows, n),
      g(generated.rows.data(), generated.windows, n);
  // Standardise by the reference so that features in m²/s² and m/s² weigh alike.
  const Vec mean = r.colwise().mean().transpose();
  Vec sd = ((r.rowwise() - mean.transpose()).array().square().colwise().sum() /
            std::max(1.0, double(reference.windows - 1)))
               .sqrt()
               .transpose();
  const double floor = std::max(1e-12, 1e-6 * sd.maxCoeff());
  sd = sd.cwiseMax(floor);
  const Mat rs = (r.rowwise() - mean.transpose()).array().rowwise() / sd.transpose().array();
  const Mat gs = (g.rowwise() - mean.transpose()).array().rowwise() / sd.transpose().array();
  Vec mu_r, mu_g;
  Mat cov_r, cov_g;
  mean_cov(rs, &mu_r, &cov_r);
  mean_cov(gs, &mu_g, &cov_g);
  const Mat s_r = sqrt_psd(cov_r);
  const Mat cross = sqrt_psd(s_r * cov_g * s_r);
  const double d = (mu_g - mu_r).squaredNorm() + cov_g.trace() + cov_r.trace() - 2.0 * cross.trace();
  return std::max(0.0, d);
}

}  // namespace choreo
