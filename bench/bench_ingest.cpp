// `choreo-bench ingest FILE...`: reads every file through choreo::read_motion (so any format
// with a reader counts) into world positions for every frame, in-process and single-threaded,
// and prints one JSON line. The BVH half is compared against the three.js peer in
// bench/run_ingest.sh; results are in docs/benchmarks.md ("Ingest").
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_commands.h"
#include "motion/io.h"

namespace choreo::bench {
namespace {

struct IngestOptions {
  std::vector<std::string> paths;  // files or directories (expanded recursively)
  int repeat = 1;                  // passes over all files; the fastest pass is reported
  bool end_sites = false;          // BVH: also compute End Site positions
};

struct Pass {
  double seconds = 0;
  long frames = 0;
  double checksum = 0;  // sum of every up-axis coordinate, so no work can be skipped
};

Pass run_pass(const std::vector<std::string>& files, const ReadOptions& read_options) {
  Pass pass;
  const auto start = std::chrono::steady_clock::now();
  for (const std::string& f : files) {
    const Motion m = read_motion(f, read_options);
    pass.frames += m.frames;
    const int up = m.up == UpAxis::Y ? 1 : 2;
    for (size_t i = up; i < m.positions.size(); i += 3) pass.checksum += m.positions[i];
  }
  pass.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return pass;
}

void run_ingest(const IngestOptions& options) {
  const std::vector<std::string> files = expand_motion_paths(options.paths);
  uint64_t bytes = 0;
  std::map<std::string, int> formats;
  for (const std::string& f : files) {
    bytes += std::filesystem::file_size(f);
    ++formats[to_string(format_from_path(f))];
  }
  ReadOptions read_options;
  read_options.bvh_end_sites = options.end_sites;

  Pass best;
  double total_seconds = 0;
  for (int r = 0; r < options.repeat; ++r) {
    const Pass pass = run_pass(files, read_options);
    total_seconds += pass.seconds;
    if (r == 0 || pass.seconds < best.seconds) best = pass;
  }
  nlohmann::ordered_json out = {
      {"files", files.size()},
      {"bytes", bytes},
      {"frames", best.frames},
      {"seconds", best.seconds},
      {"mb_per_s", bytes / 1e6 / best.seconds},
      {"frames_per_s", best.frames / best.seconds},
      {"repeat", options.repeat},
      {"timing", options.repeat > 1 ? "best pass" : "single pass"},
      {"total_seconds", total_seconds},
      {"formats", formats},
      {"checksum", best.checksum},
  };
  std::printf("%s\n", out.dump().c_str());
}

}  // namespace

void register_ingest(CLI::App& app) {
  auto options = std::make_shared<IngestOptions>();
  CLI::App* cmd = app.add_subcommand(
      "ingest", "Read motion files into per-frame world positions; print throughput as JSON");
  cmd->add_option("files", options->paths, "Motion files or directories (.bvh .c3d .npy .json .csv)")
      ->required();
  cmd->add_option("--repeat", options->repeat, "Passes over all files; the fastest is reported")
      ->check(CLI::PositiveNumber);
  cmd->add_flag("--end-sites", options->end_sites, "BVH: also compute End Site positions");
  cmd->callback([options] { run_ingest(*options); });
}

}  // namespace choreo::bench
