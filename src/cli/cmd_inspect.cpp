// `choreo inspect FILE...`: what is in a take, for people (a short report) and for scripts
// (--json, one object per file).
#include <fmt/format.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <limits>
#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "cli/read_flags.h"
#include "motion/io.h"

namespace choreo::cli {

namespace {

struct Gap {
  int start = 0;
  int length = 0;
};

// Runs of invalid samples per point.
std::vector<std::vector<Gap>> find_gaps(const Motion& m) {
  std::vector<std::vector<Gap>> gaps(m.points);
  if (!m.has_mask()) return gaps;
  for (int p = 0; p < m.points; ++p)
    for (int f = 0; f < m.frames; ++f) {
      if (m.is_valid(f, p)) continue;
      if (!gaps[p].empty() && gaps[p].back().start + gaps[p].back().length == f)
        ++gaps[p].back().length;
      else
        gaps[p].push_back({f, 1});
    }
  return gaps;
}

nlohmann::json describe(const std::string& path, const Motion& m) {
  nlohmann::json j;
  j["file"] = path;
  j["format"] = to_string(format_from_path(path));
  j["bytes"] = std::filesystem::file_size(path);
  j["frames"] = m.frames;
  j["fps"] = as_written(m.fps);  // 29.97, not the float's 29.969999313354492
  j["duration_s"] = m.duration_seconds();
  j["point_count"] = m.points;
  j["points"] = m.names;
  j["parents"] = m.skeleton ? nlohmann::json(m.skeleton->parents) : nlohmann::json(nullptr);
  j["edges"] = m.edges.size();
  j["unit"] = to_string(m.unit);
  j["up"] = m.up_known ? to_string(m.up) : "unknown";
  j["model_outputs_skipped"] = m.skipped_model_outputs;
  std::array<float, 3> lo, hi;
  lo.fill(std::numeric_limits<float>::infinity());
  hi.fill(-std::numeric_limits<float>::infinity());
  for (int f = 0; f < m.frames; ++f)
    for (int p = 0; p < m.points; ++p) {
      if (!m.is_valid(f, p)) continue;
      const float* v = m.at(f, p);
      for (int k = 0; k < 3; ++k) lo[k] = std::min(lo[k], v[k]), hi[k] = std::max(hi[k], v[k]);
    }
  if (std::isfinite(lo[0]))
    j["bounds"] = {{"min", lo}, {"max", hi}};
  else
    j["bounds"] = nullptr;
  j["missing_samples"] = m.missing_samples();
  nlohmann::json gaps = nlohmann::json::object();
  auto all = find_gaps(m);
  // Keys are point names; a format that allows repeated names still gets one key per point.
  const std::vector<std::string> keys = unique_names(m.names);
  for (int p = 0; p < m.points; ++p) {
    if (all[p].empty()) continue;
    nlohmann::json list = nlohmann::json::array();
    for (auto& g : all[p]) list.push_back({g.start, g.length});
    gaps[keys[p]] = list;
  }
  j["gaps"] = gaps;  // name -> [[first_frame, length], ...]
  return j;
}

void print_human(const nlohmann::json& j, bool all_names) {
  fmt::print("{}\n", j["file"].get<std::string>());
  fmt::print("  format    {} ({} bytes)\n", j["format"].get<std::string>(),
             j["bytes"].get<uint64_t>());
  fmt::print("  frames    {} at {:g} fps ({:.2f} s)\n", j["frames"].get<int>(),
             j["fps"].get<double>(), j["duration_s"].get<double>());
  fmt::print("  space     up {}, unit {}\n", j["up"].get<std::string>(),
             j["unit"].get<std::string>());
  if (const int skipped = j["model_outputs_skipped"].get<int>(); skipped > 0)
    fmt::print("  skipped   {} model outputs (angles, forces ...; --model-outputs reads them)\n",
               skipped);
  auto names = j["points"].get<std::vector<std::string>>();
  std::string shown;
  for (size_t i = 0; i < names.size(); ++i) {
    if (!all_names && i == 12) {
      shown += fmt::format(" … (+{} more; --all-names)", names.size() - 12);
      break;
    }
    shown += (i ? " " : "") + names[i];
  }
  fmt::print("  points    {}: {}\n", names.size(), shown);
  if (!j["parents"].is_null()) {
    auto parents = j["parents"].get<std::vector<int>>();
    std::string tree;
    for (size_t i = 0; i < parents.size(); ++i)
      tree += fmt::format("{}{}<-{}", i ? " " : "", names[i],
                          parents[i] < 0 ? std::string("root") : names[parents[i]]);
    fmt::print("  skeleton  {}\n", all_names ? tree : fmt::format("{} joints", parents.size()));
  } else {
    fmt::print("  skeleton  none\n");
  }
  fmt::print("  edges     {}\n", j["edges"].get<size_t>());
  if (!j["bounds"].is_null()) {
    auto lo = j["bounds"]["min"].get<std::array<float, 3>>();
    auto hi = j["bounds"]["max"].get<std::array<float, 3>>();
    fmt::print("  bounds    x [{:.4g}, {:.4g}]  y [{:.4g}, {:.4g}]  z [{:.4g}, {:.4g}]\n", lo[0],
               hi[0], lo[1], hi[1], lo[2], hi[2]);
  }
  const size_t missing = j["missing_samples"].get<size_t>();
  const size_t total = size_t(j["frames"].get<int>()) * names.size();
  fmt::print("  missing   {} of {} samples\n", missing, total);
  for (auto& [name, list] : j["gaps"].items()) {
    int frames = 0;
    for (auto& g : list) frames += g[1].get<int>();
    fmt::print("    {:<10} {} gap(s), {} frames, first at frame {}\n", name, list.size(), frames,
               list[0][0].get<int>());
  }
}

}  // namespace

void register_inspect(CLI::App& app) {
  auto* cmd = app.add_subcommand("inspect", "Describe motion files: frames, fps, points, skeleton, "
                                            "bounds, units and missing-marker gaps");
  struct Args {
    std::vector<std::string> files;
    bool json = false;
    bool all_names = false;
    ReadOptions read;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("files", args->files,
                  "Motion files (" + format_extensions(FormatUse::Read, " ", " ") + ")")
      ->required();
  cmd->add_flag("--json", args->json,
                "Print a JSON array, one object per file (file, frames, fps, points, parents, "
                "unit, up (y, z or unknown), model_outputs_skipped, bounds, gaps ...)");
  cmd->add_flag("--all-names", args->all_names, "List every point name and the whole hierarchy");
  add_read_flags(cmd, args->read);
  cmd->callback([args] {
    nlohmann::json out = nlohmann::json::array();
    for (const auto& file : args->files) out.push_back(describe(file, read_motion(file, args->read)));
    if (args->json) {
      fmt::print("{}\n", out.dump(2));
      return;
    }
    for (auto& j : out) print_human(j, args->all_names);
  });
}

}  // namespace choreo::cli
