// Flags shared by every subcommand that writes generated takes (generate, sample, vary, fill).
#pragma once

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "motion/error.h"
#include "motion/formats.h"
#include "motion/motion.h"
#include "motion/take_record.h"

namespace choreo::cli {

// A --format check from the format table (motion/formats.h): the formats `use` allows, named
// in the help ({bvh,glb,...}) and in the error ("unknown format 'gif', expected ...").
inline CLI::Validator format_check(FormatUse use) {
  return CLI::Validator(
      [use](std::string& value) -> std::string {
        try {
          parse_format(value, use);
          return "";
        } catch (const Error& e) {
          return e.what();
        }
      },
      "{" + format_names(use, ",", ",") + "}");
}

inline void add_take_output_flags(CLI::App* cmd, std::string& out, std::string& format,
                                  std::string& device) {
  cmd->add_option("--out", out, "FILE.ext (that format) or a directory")->required();
  cmd->add_option("--format", format, "File format inside an --out directory")
      ->capture_default_str()
      ->check(format_check(FormatUse::Write));
  cmd->add_option("--device", device, "cpu or cuda")->capture_default_str();
}

// --clean-feet: each take's planted feet locked in place (edit/clean_feet.h) before it is written.
void add_clean_feet_flag(CLI::App* cmd, bool& clean_feet);

// Throws choreo::Error naming `what` (the model or the input whose shape the takes have) when
// takes shaped like `like` have no feet to clean: called before generating, so a bad request
// costs no model time and writes nothing.
void require_feet(const Motion& like, const std::string& what);

// Cleans every take's feet (only the frames of `spans` where given: a fill's gaps), adds what
// was done to its takes.json record ("clean_feet") and prints one line about it all.
void clean_takes_feet(std::vector<Motion>& takes, std::vector<GeneratedTakeRecord>& records,
                      const std::string& what, const std::vector<std::pair<int, int>>& spans = {});

}  // namespace choreo::cli
