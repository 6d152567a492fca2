// `choreo info MODEL [--json]`: what a model file holds (family, options, preprocessing, data
// fingerprint, training history), read from its metadata without loading the weights.
#include <fmt/format.h>

#include <nlohmann/json.hpp>

#include "cli/commands.h"
#include "models/model_file.h"

namespace choreo::cli {

void register_info(CLI::App& app) {
  struct Flags {
    std::string model;
    bool json = false;
  };
  auto f = std::make_shared<Flags>();
  CLI::App* cmd = app.add_subcommand("info", "Describe a model file");
  cmd->add_option("model", f->model, "Model file")->required();
  cmd->add_flag("--json", f->json, "Print the metadata as one JSON object");
  cmd->callback([f] {
    ModelInfo info = read_model_info(f->model);
    if (f->json) {
      nlohmann::json j = info.meta;
      j["format_version"] = info.format_version;
      j["weight_bytes"] = info.weight_bytes;
      j["optimizer_bytes"] = info.optimizer_bytes;
      fmt::print("{}\n", j.dump(2));
    } else {
      fmt::print("{}\n{}", f->model, describe_model(info));
    }
  });
}

}  // namespace choreo::cli
