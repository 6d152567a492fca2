#include "train/corpus.h"

#include <fmt/format.h>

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
                   const PipelineOptions& pipeline, const PipelineState* fitted) {
  Corpus c;
  c.files = expand_motion_paths(paths);
  std::vector<Motion> takes;
  takes.reserve(c.files.size());
  uint64_t h = 14695981039346656037ull;
  nlohmann::json files = nlohmann::json::array();
  for (const std::string& f : c.files) {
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
    Prepared p = apply_pipeline(c.pipeline, m);
    c.offsets.push_back(c.rows);
    c.frames_per_take.push_back(p.frames);
    c.rows += p.frames;
    c.data.insert(c.data.end(), p.data.begin(), p.data.end());
  }
  c.like = takes.front().slice(0, 0);
  c.like.valid.clear();
  c.fingerprint = {{"files", files}, {"frames", c.rows},
                   {"fingerprint", fmt::format("fnv1a64:{:016x}", h)}};
  return c;
}

}  // namespace choreo
