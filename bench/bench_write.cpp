// `choreo-bench write EXT OUT_DIR FILE...`: converts inputs into another format (through
// choreo::read_motion / write_motion), to make corpora for `ingest` in formats that have no
// large real sample here (NPY, JSON, CSV, and C3D beyond the three 89-frame c3d.org files).
#include <cstdio>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "bench_commands.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo::bench {
namespace {

struct WriteOptions {
  std::string extension;           // "npy", "c3d", "json" or "csv"
  std::string out_dir;             // must exist
  std::vector<std::string> paths;  // files or directories
};

void run_write(const WriteOptions& options) {
  if (!std::filesystem::is_directory(options.out_dir))
    throw_bad_argument(options.out_dir + ": output directory does not exist");
  const std::string ext = "." + options.extension;
  format_from_path("out" + ext);  // throws naming the unknown extension
  size_t files = 0, frames = 0;
  for (const std::string& in : expand_motion_paths(options.paths)) {
    const Motion m = read_motion(in);
    const std::filesystem::path out =
        std::filesystem::path(options.out_dir) / std::filesystem::path(in).stem();
    write_motion(out.string() + ext, m);
    ++files;
    frames += m.frames;
  }
  std::printf("%s\n", nlohmann::ordered_json{{"files", files}, {"frames", frames}}.dump().c_str());
}

}  // namespace

void register_write(CLI::App& app) {
  auto options = std::make_shared<WriteOptions>();
  CLI::App* cmd = app.add_subcommand("write", "Convert motion files into another format (corpora for ingest)");
  cmd->add_option("extension", options->extension, "Output format: npy, c3d, json or csv")->required();
  cmd->add_option("out_dir", options->out_dir, "Existing output directory")->required();
  cmd->add_option("files", options->paths, "Input files or directories")->required();
  cmd->callback([options] { run_write(*options); });
}

}  // namespace choreo::bench
