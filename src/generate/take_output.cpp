#include "generate/take_output.h"

#include <fmt/format.h>

#include <filesystem>

#include "motion/atomic_file.h"
#include "motion/error.h"
#include "motion/io.h"

namespace choreo {

namespace fs = std::filesystem;

bool is_motion_file_path(const std::string& out) {
  try {
    format_from_path(out);
    return true;
  } catch (const Error&) {
    return false;
  }
}

std::vector<std::string> write_takes(const std::string& out, const std::string& format,
                                     const std::vector<Motion>& takes,
                                     const std::vector<nlohmann::json>& settings) {
  if (takes.size() != settings.size())
    throw_bad_argument("write_takes: one settings entry per take");
  if (out.empty()) throw_bad_argument("--out is required");
  std::vector<std::string> paths;
  const bool single = is_motion_file_path(out);
  if (single) {
    const fs::path p(out);
    for (size_t k = 0; k < takes.size(); ++k)
      paths.push_back(takes.size() == 1 ? out
                                        : (p.parent_path() / fmt::format("{}_{:03d}{}", p.stem().string(), k,
                                                                         p.extension().string()))
                                              .string());
  } else {
    const std::string ext = "." + format;
    format_from_path("x" + ext);  // throws naming the unknown extension before anything is written
    fs::create_directories(out);
    for (size_t k = 0; k < takes.size(); ++k)
      paths.push_back((fs::path(out) / fmt::format("take_{:03d}{}", k, ext)).string());
  }
  nlohmann::json index;
  index["takes"] = nlohmann::json::array();
  for (size_t k = 0; k < takes.size(); ++k) {
    write_motion(paths[k], takes[k]);
    nlohmann::json e = settings[k];
    e["file"] = fs::path(paths[k]).filename().string();
    e["frames"] = takes[k].frames;
    e["fps"] = takes[k].fps;
    index["takes"].push_back(e);
  }
  if (!single) write_file_atomically((fs::path(out) / "takes.json").string(), index.dump(2) + "\n");
  return paths;
}

}  // namespace choreo
