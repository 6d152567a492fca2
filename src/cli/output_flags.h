// Flags shared by every subcommand that writes generated takes (generate, sample, vary).
#pragma once

#include <CLI/CLI.hpp>
#include <string>

namespace choreo::cli {

inline void add_take_output_flags(CLI::App* cmd, std::string& out, std::string& format,
                                  std::string& device) {
  cmd->add_option("--out", out, "FILE.ext (that format) or a directory")->required();
  cmd->add_option("--format", format, "File format inside an --out directory")
      ->capture_default_str()
      ->check(CLI::IsMember({"npy", "bvh", "glb", "json", "csv"}));
  cmd->add_option("--device", device, "cpu or cuda")->capture_default_str();
}

}  // namespace choreo::cli
