// `choreo sample --model VAE --count K [--sigma s] --out OUT`: unprompted phrases from the
// sequence VAE, z ~ N(0, s² I) (src/generate/vae_vary.h).
#include <fmt/format.h>

#include <filesystem>

#include "cli/character_flags.h"
#include "cli/commands.h"
#include "cli/output_flags.h"
#include "motion/error.h"
#include "generate/take_output.h"
#include "generate/vae_vary.h"

namespace choreo::cli {

void register_sample(CLI::App& app) {
  auto* cmd = app.add_subcommand("sample", "Sample unprompted phrases from a sequence-VAE model");
  struct Args {
    std::string model, out, format = "npy", device = "cpu";
    int count = 1;
    float sigma = 1.0f;
    uint64_t seed = 0;
    bool free_body = false, clean_feet = false;
    CharacterFlags character;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--model", args->model, "A seq-vae model file")->required();
  cmd->add_option("--count", args->count, "Phrases")->capture_default_str();
  cmd->add_option("--sigma", args->sigma, "Standard deviation of z")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Phrase k uses seed + k")->capture_default_str();
  cmd->add_flag("--free-body", args->free_body,
                "Keep the decoder's raw positions (default: every frame on the dancer's bone lengths)");
  add_take_output_flags(cmd, args->out, args->format, args->device);
  add_rig_flags(cmd, args->character);
  add_clean_feet_flag(cmd, args->clean_feet);
  cmd->callback([args] {
    validate_sigma(args->sigma);  // before the model loads
    const Model model = Model::load(args->model, args->device);
    if (args->clean_feet) require_feet(model.like(), args->model);
    auto takes = sample_phrases(model, args->count, args->sigma, args->seed, !args->free_body);
    std::vector<nlohmann::json> settings;
    for (int k = 0; k < args->count; ++k)
      settings.push_back({{"kind", "vae-sample"},
                          {"model", std::filesystem::absolute(args->model).string()},
                          {"seed", args->seed + uint64_t(k)},
                          {"sigma", args->sigma},
                          {"source", nullptr},
                          {"start", nullptr}});
    if (args->clean_feet) clean_takes_feet(takes, settings, args->model);
    auto paths = write_takes(args->out, args->format, takes, settings,
                             character_options(args->character));
    fmt::print("sampled {} phrase(s) of {} frames (sigma {:g}): {}\n", takes.size(), model.seq_len(),
               args->sigma, paths.front());
  });
}

}  // namespace choreo::cli
