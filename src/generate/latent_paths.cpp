#include "generate/latent_paths.h"

#include <fmt/format.h>

#include <Eigen/Dense>
#include <algorithm>
#include <climits>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <random>
#include <sstream>

#include "generate/rnn_generate.h"
#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/npy.h"

namespace choreo {

namespace {

void require_ae(const Model& ae, const char* what) {
  if (ae.family() != Family::PoseAe)
    throw_bad_argument(fmt::format("{} needs a pose-ae model, this is a {} model", what,
                                   to_string(ae.family())));
}

}  // namespace

std::string LatentPlane::to_json() const {
  nlohmann::json j;
  j["latent"] = latent;
  j["mean"] = mean;
  j["axes"] = {std::vector<float>(axes.begin(), axes.begin() + latent),
               std::vector<float>(axes.begin() + latent, axes.end())};
  return j.dump(2);
}

LatentPlane LatentPlane::from_json(const std::string& text, const std::string& what) {
  LatentPlane p;
  try {
    auto j = nlohmann::json::parse(text);
    p.latent = j.at("latent").get<int>();
    p.mean = j.at("mean").get<std::vector<float>>();
    auto axes = j.at("axes").get<std::vector<std::vector<float>>>();
    if (axes.size() != 2) throw_bad_input(what, "'axes' must hold 2 rows");
    for (auto& a : axes) {
      if (int(a.size()) != p.latent) throw_bad_input(what, fmt::format("an axis has {} values, expected {}", a.size(), p.latent));
      p.axes.insert(p.axes.end(), a.begin(), a.end());
    }
    if (int(p.mean.size()) != p.latent) throw_bad_input(what, fmt::format("'mean' has {} values, expected {}", p.mean.size(), p.latent));
  } catch (const nlohmann::json::exception& e) {
    throw_bad_input(what, fmt::format("not a latent plane file: {}", e.what()));
  }
  return p;
}

LatentPlane fit_latent_plane(const std::vector<float>& codes, int rows, int latent) {
  LatentPlane p;
  p.latent = latent;
  Eigen::MatrixXd x(rows, latent);
  for (int r = 0; r < rows; ++r)
    for (int d = 0; d < latent; ++d) x(r, d) = codes[size_t(r) * latent + d];
  Eigen::VectorXd mean = rows > 0 ? Eigen::VectorXd(x.colwise().mean().transpose()) : Eigen::VectorXd::Zero(latent);
  p.mean.assign(mean.data(), mean.data() + latent);
  p.axes.assign(size_t(2) * latent, 0.0f);
  if (rows >= 2 && latent >= 2) {
    Eigen::MatrixXd c = x.rowwise() - mean.transpose();
    Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> es(c.transpose() * c);
    for (int a = 0; a < 2; ++a) {
      Eigen::VectorXd v = es.eigenvectors().col(latent - 1 - a);  // eigenvalues ascend
      // A sign convention so the same take always draws the same way up.
      int big = 0;
      v.cwiseAbs().maxCoeff(&big);
      if (v(big) < 0) v = -v;
      for (int d = 0; d < latent; ++d) p.axes[size_t(a) * latent + d] = float(v(d));
    }
  } else {
    for (int a = 0; a < std::min(2, latent); ++a) p.axes[size_t(a) * latent + a] = 1.0f;
  }
  return p;
}

std::vector<float> project_to_plane(const LatentPlane& plane, const std::vector<float>& codes, int rows) {
  const int Z = plane.latent;
  std::vector<float> out(size_t(rows) * 2);
  for (int r = 0; r < rows; ++r)
    for (int a = 0; a < 2; ++a) {
      double s = 0;
      for (int d = 0; d < Z; ++d) s += double(plane.axes[size_t(a) * Z + d]) * (codes[size_t(r) * Z + d] - plane.mean[d]);
      out[size_t(r) * 2 + a] = float(s);
    }
  return out;
}

std::vector<float> lift_from_plane(const LatentPlane& plane, const std::vector<float>& points, int rows) {
  const int Z = plane.latent;
  std::vector<float> out(size_t(rows) * Z);
  for (int r = 0; r < rows; ++r)
    for (int d = 0; d < Z; ++d)
      out[size_t(r) * Z + d] = plane.mean[d] + points[size_t(r) * 2] * plane.axes[d] +
                               points[size_t(r) * 2 + 1] * plane.axes[size_t(Z) + d];
  return out;
}

LatentTrajectory encode_trajectory(const Model& ae, const Motion& take) {
  require_ae(ae, "latent encode");
  require_model_points(ae, take, "the input");
  Prepared p = apply_pipeline(ae.pipeline(), take);
  LatentTrajectory t;
  t.frames = take.frames;
  t.latent = ae.latent();
  t.codes = ae.encode(p.data.data(), p.frames);
  t.plane = fit_latent_plane(t.codes, t.frames, t.latent);
  t.projected = project_to_plane(t.plane, t.codes, t.frames);
  t.transforms = std::move(p.transforms);
  return t;
}

Motion decode_trajectory(const Model& ae, const std::vector<float>& codes, int rows,
                         const std::vector<FrameTransform>* transforms) {
  require_ae(ae, "latent decode");
  if (rows < 1) throw_bad_argument("latent decode: the path has no points");
  std::vector<float> x = ae.decode(codes.data(), rows);  // (rows, D)
  return invert_pipeline(ae.pipeline(), x.data(), rows, transforms, ae.like());
}

std::vector<float> resample_path(const std::vector<float>& pts, int rows, int dims, int frames) {
  if (rows < 1 || frames < 1) throw_bad_argument("resample_path: empty path");
  std::vector<float> out(size_t(frames) * dims);
  auto P = [&](int i, int d) { return pts[size_t(std::clamp(i, 0, rows - 1)) * dims + d]; };
  for (int k = 0; k < frames; ++k) {
    const double s = frames == 1 ? 0.0 : double(k) * (rows - 1) / double(frames - 1);
    int i = std::min(int(std::floor(s)), std::max(0, rows - 2));
    const double u = s - i;
    for (int d = 0; d < dims; ++d) {
      const double p0 = P(i - 1, d), p1 = P(i, d), p2 = P(i + 1, d), p3 = P(i + 2, d);
      out[size_t(k) * dims + d] = float(
          0.5 * (2 * p1 + (-p0 + p2) * u + (2 * p0 - 5 * p1 + 4 * p2 - p3) * u * u +
                 (-p0 + 3 * p1 - 3 * p2 + p3) * u * u * u));
    }
  }
  return out;
}

std::vector<float> perturb_trajectory(const std::vector<float>& codes, int rows, int latent,
                                      const Perturbation& p, float fps) {
  std::vector<int> dims = p.dims;
  if (dims.empty())
    for (int d = 0; d < latent; ++d) dims.push_back(d);
  for (int d : dims)
    if (d < 0 || d >= latent)
      throw_bad_argument(
          fmt::format("dims: dimension {} is outside the latent space [0, {})", d, latent));
  std::vector<float> out = codes;
  if (p.amplitude == 0.0f) return out;
  std::mt19937_64 rng(p.seed);
  std::uniform_real_distribution<double> phase(0.0, 2 * M_PI);
  for (int d : dims) {
    const double phi = phase(rng);
    for (int r = 0; r < rows; ++r)
      out[size_t(r) * latent + d] += float(p.amplitude * std::sin(2 * M_PI * p.frequency * r / fps + phi));
  }
  return out;
}

std::vector<float> interpolate_codes(const std::vector<float>& a, const std::vector<float>& b,
                                     int latent, int frames) {
  std::vector<float> out(size_t(frames) * latent);
  for (int t = 0; t < frames; ++t) {
    const float w = frames == 1 ? 0.0f : float(t) / float(frames - 1);
    for (int d = 0; d < latent; ++d) out[size_t(t) * latent + d] = (1 - w) * a[d] + w * b[d];
  }
  return out;
}

std::vector<float> read_path_file(const std::string& path, int* rows, int* dims) {
  const std::string bytes = read_file(path);
  if (bytes.size() >= 6 && std::memcmp(bytes.data(), "\x93NUMPY", 6) == 0) {
    NpyArray a = parse_npy_array(bytes, path);
    if (a.shape.size() != 2)
      throw_bad_input(
          path, fmt::format("expected a 2-D array (points, dims), got {} dims", a.shape.size()));
    if (a.shape[0] > size_t(INT32_MAX) || a.shape[1] > size_t(INT32_MAX))
      throw_bad_input(path, "the path array is too large");
    *rows = int(a.shape[0]);
    *dims = int(a.shape[1]);
    return std::move(a.data);
  }
  std::vector<float> out;
  // Text: one point per line, values separated by commas or whitespace.
  std::istringstream in(bytes);
  std::string line;
  size_t lineno = 0;
  *rows = 0;
  *dims = 0;
  while (std::getline(in, line)) {
    ++lineno;
    for (char& c : line)
      if (c == ',' || c == ';' || c == '\t' || c == '\r') c = ' ';
    std::istringstream ls(line);
    std::vector<float> vals;
    std::string tok;
    bool numeric = true;
    while (ls >> tok) {
      try {
        size_t used = 0;
        vals.push_back(std::stof(tok, &used));
        if (used != tok.size()) numeric = false;
      } catch (const std::exception&) {
        numeric = false;
      }
    }
    if (vals.empty() && numeric) continue;  // blank line
    if (!numeric) {
      if (*rows == 0 && lineno == 1) continue;  // a header
      throw_at_line(path, lineno, "expected numbers separated by commas or spaces");
    }
    if (*dims == 0) *dims = int(vals.size());
    if (int(vals.size()) != *dims)
      throw_at_line(path, lineno, fmt::format("expected {} values like the first row, got {}", *dims, vals.size()));
    out.insert(out.end(), vals.begin(), vals.end());
    ++*rows;
  }
  if (*rows == 0) throw_bad_input(path, "the path file holds no points");
  return out;
}

void write_path_file(const std::string& path, const std::vector<float>& data, int rows, int dims) {
  if (std::filesystem::path(path).extension() != ".csv") {
    write_npy_array(path, data, {size_t(rows), size_t(dims)});
    return;
  }
  std::string text;
  for (int r = 0; r < rows; ++r) {
    for (int d = 0; d < dims; ++d)
      text += fmt::format("{}{}", d ? "," : "", data[size_t(r) * dims + d]);
    text += "\n";
  }
  write_file_atomically(path, text);
}

LatentTrajectory project_into_pose_space(const Model& ae, const Motion& phrase) {
  return encode_trajectory(ae, phrase);
}

LatentMap fit_latent_map(const Model& ae, const std::vector<const Motion*>& takes) {
  LatentMap map;
  map.latent = ae.latent();
  for (const Motion* take : takes) {
    const LatentTrajectory tr = encode_trajectory(ae, *take);
    map.codes.insert(map.codes.end(), tr.codes.begin(), tr.codes.end());
    for (int f = 0; f < tr.frames; ++f)
      map.times.push_back(tr.frames > 1 ? float(f) / float(tr.frames - 1) : 0.0f);
    map.rows += tr.frames;
  }
  if (map.rows < 2)
    throw_bad_argument(fmt::format("a latent map needs at least two poses, got {}", map.rows));
  map.plane = fit_latent_plane(map.codes, map.rows, map.latent);
  map.points = project_to_plane(map.plane, map.codes, map.rows);
  float extent = 1e-6f;
  for (float v : map.points) extent = std::max(extent, std::abs(v));
  map.scale = 0.95f / extent;
  for (float& v : map.points) v *= map.scale;
  return map;
}

Motion decode_drawn_path(const Model& ae, const std::vector<float>& points, int rows, int dims,
                         int frames, const LatentPlane* plane) {
  const int latent = ae.latent();
  if (plane && plane->latent != latent)
    throw_bad_argument(fmt::format("the plane is {}-D, the model's latent space is {}-D",
                                   plane->latent, latent));
  const int expected = plane ? 2 : latent;
  if (dims != expected)
    throw_bad_argument(plane ? fmt::format("path points have {} values, expected 2 (points in "
                                           "the plane)", dims)
                             : fmt::format("path points have {} values, expected {} (the "
                                           "model's latent size)", dims, latent));
  if (rows < 1 || frames < 1)
    throw_bad_argument(fmt::format("a drawn path needs at least 1 point and 1 frame, got {} "
                                   "and {}", rows, frames));
  if (points.size() != size_t(rows) * size_t(dims))
    throw_bad_argument(fmt::format("a path of {} x {} needs {} values, got {}", rows, dims,
                                   size_t(rows) * size_t(dims), points.size()));
  std::vector<float> smooth = resample_path(points, rows, dims, frames);
  if (plane) smooth = lift_from_plane(*plane, smooth, frames);
  return decode_trajectory(ae, smooth, frames, nullptr);
}

}  // namespace choreo
