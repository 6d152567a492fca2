#include "train/corpus.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "motion/error.h"

namespace choreo {
namespace {

uint64_t fnv1a(uint64_t h, const void* p, size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (size_t i = 0; i < n; ++i) h = (h ^ b[i]) * 1099511628211ull;
  return h;
}

}  // namespace

Corpus load_corpus(const std::vector<std::string>& paths, const ReadOptions& read,
                   const PipelineOptions& pipeline, const PipelineState* fitted,
                   const std::atomic<bool>* stop) {
  const auto stopped = [&] { return stop && stop->load(); };
  Corpus c;
  c.files = expand_motion_paths(paths);
  std::vector<Motion> takes;
  takes.reserve(c.files.size());
  uint64_t h = 14695981039346656037ull;
  nlohmann::json files = nlohmann::json::array();
  for (const std::string& f : c.files) {
    if (stopped()) return c;
    takes.push_back(read_motion(f, read));
    const Motion& m = takes.back();
    if (m.points != takes.front().points)
      throw_bad_input(f, fmt::format("has {} points, but {} has {}: all training takes need the "
                                     "same points", m.points, c.files.front(), takes.front().points));
    uint64_t bytes = std::filesystem::file_size(f);
    std::string name = std::filesystem::path(f).filename().string();
    h = fnv1a(h, name.data(), name.size());
    h = fnv1a(h, &bytes, sizeof bytes);
    int64_t frames = m.frames;
    h = fnv1a(h, &frames, sizeof frames);
    files.push_back({{"path", f}, {"bytes", bytes}, {"frames", m.frames}});
  }
  c.pipeline = fitted ? *fitted : fit_pipeline(takes, pipeline);
  c.points = takes.front().points;
  c.dims = c.points * 3;
  if (fitted && fitted->points != c.points)
    throw_bad_input(c.files.front(), fmt::format("has {} points, the model was trained on {}",
                                                 c.points, fitted->points));
  long long total = 0;
  for (const Motion& m : takes) total += m.frames;
  c.data.reserve(size_t(total) * c.dims);
  for (const Motion& m : takes) {
    if (stopped()) return c;
    Prepared p = apply_pipeline(c.pipeline, m);
    c.offsets.push_back(c.rows);
    c.frames_per_take.push_back(p.frames);
    c.rows += p.frames;
    c.data.insert(c.data.end(), p.data.begin(), p.data.end());
    c.transforms.insert(c.transforms.end(), p.transforms.begin(), p.transforms.end());
  }
  c.like = takes.front().slice(0, 0);
  c.like.valid.clear();
  c.fingerprint = {{"files", files}, {"frames", c.rows},
                   {"fingerprint", fmt::format("fnv1a64:{:016x}", h)}};
  return c;
}

std::vector<float> corpus_travel_steps(const Corpus& c, int point) {
  std::vector<float> steps;
  steps.reserve(size_t(c.rows) * 2);
  for (size_t k = 0; k < c.frames_per_take.size(); ++k) {
    const long long first = c.offsets[k];
    const std::vector<FrameTransform> take(c.transforms.begin() + first,
                                           c.transforms.begin() + first + c.frames_per_take[k]);
    const std::vector<float> s = travel_steps(c.pipeline, take, c.data.data() + size_t(first) * c.dims, point);
    steps.insert(steps.end(), s.begin(), s.end());
  }
  return steps;
}

float longest_step(const std::vector<float>& steps) {
  std::vector<float> lengths(steps.size() / 2);
  for (size_t t = 0; t < lengths.size(); ++t) lengths[t] = std::hypot(steps[t * 2], steps[t * 2 + 1]);
  if (lengths.empty()) return 0.0f;
  const size_t k = std::min(lengths.size() - 1, size_t(0.999 * double(lengths.size())));
  std::nth_element(lengths.begin(), lengths.begin() + long(k), lengths.end());
  return lengths[k];
}

float fit_step_gain(const Corpus& c, const std::vector<float>& steps) {
  double pose = 0, step = 0;
  long long pose_n = 0, step_n = 0;
  for (size_t k = 0; k < c.frames_per_take.size(); ++k) {
    const long long first = c.offsets[k];
    for (long long t = first + 2; t < first + c.frames_per_take[k]; ++t) {
      for (int d = 0; d < c.dims; ++d) {
        const double a = double(c.data[size_t(t) * c.dims + d]) -
                         2.0 * c.data[size_t(t - 1) * c.dims + d] + c.data[size_t(t - 2) * c.dims + d];
        pose += a * a;
      }
      pose_n += c.dims;
      for (int d = 0; d < 2; ++d) {
        const double a = double(steps[size_t(t) * 2 + d]) - steps[size_t(t - 1) * 2 + d];
        step += a * a;
      }
      step_n += 2;
    }
  }
  if (pose_n == 0 || step_n == 0 || pose <= 0 || step <= 0) return 1.0f;
  return float(std::sqrt((pose / double(pose_n)) / (step / double(step_n))));
}

}  // namespace choreo
