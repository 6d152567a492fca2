// `choreo sample --model VAE --count K [--frames N] [--sigma s] --out OUT`: unprompted phrases
// from the sequence VAE, z ~ N(0, s² I) (src/generate/vae_vary.h), as long as asked: longer than
// one phrase, phrases chained with generated seams (src/generate/phrase_chain.h).
#include <fmt/format.h>

#include <cmath>
#include <filesystem>
#include <optional>

#include "cli/character_flags.h"
#include "cli/commands.h"
#include "cli/output_flags.h"
#include "generate/phrase_chain.h"
#include "generate/sampling_controls.h"
#include "generate/take_output.h"
#include "generate/vae_vary.h"
#include "motion/error.h"

namespace choreo::cli {

void register_sample(CLI::App& app) {
  auto* cmd = app.add_subcommand("sample", "Sample unprompted phrases from a sequence-VAE model");
  struct Args {
    std::string model, out, format = "npy", device = "cpu";
    int count = 1;
    std::optional<int> frames;
    float sigma = 1.0f;
    uint64_t seed = 0;
    bool free_body = false, clean_feet = false;
    CharacterFlags character;
  };
  auto args = std::make_shared<Args>();
  cmd->add_option("--model", args->model, "A seq-vae model file")->required();
  cmd->add_option("--count", args->count, "Phrases")->capture_default_str();
  cmd->add_option("--frames", args->frames,
                  "Frames per phrase (default: 4 s at the model's fps); longer than the model's own "
                  "phrase, phrases are chained with seams the model generates");
  cmd->add_option("--sigma", args->sigma, "Standard deviation of z")->capture_default_str();
  cmd->add_option("--seed", args->seed, "Phrase k uses seed + k")->capture_default_str();
  cmd->add_flag("--free-body", args->free_body,
                "Keep the decoder's raw positions (default: every frame on the dancer's bone lengths)");
  add_take_output_flags(cmd, args->out, args->format, args->device);
  add_rig_flags(cmd, args->character);
  add_clean_feet_flag(cmd, args->clean_feet);
  cmd->callback([args] {
    check_control(kSigma, args->sigma);  // before the model loads
    if (args->frames && *args->frames < 1)
      throw_bad_argument(fmt::format("--frames must be >= 1, got {}", *args->frames));
    const Model model = Model::load(args->model, args->device);
    if (args->clean_feet) require_feet(model.like(), args->model);
    ChainOptions chain;
    chain.frames = args->frames ? *args->frames : int(std::lround(kDefaultChainSeconds * model.like().fps));
    chain.count = args->count;
    chain.sigma = args->sigma;
    chain.seed = args->seed;
    chain.keep_body = !args->free_body;
    auto takes = sample_chained(model, chain);
    std::vector<GeneratedTakeRecord> settings;
    for (int k = 0; k < args->count; ++k) {
      GeneratedTakeRecord r;
      r.kind = TakeKind::Sample;
      r.model = std::filesystem::absolute(args->model).string();
      r.seed = args->seed + uint64_t(k);
      r.sigma = args->sigma;
      r.extra["phrase_frames"] = model.seq_len();
      settings.push_back(std::move(r));
    }
    if (args->clean_feet) clean_takes_feet(takes, settings, args->model);
    auto paths = write_takes(args->out, args->format, takes, settings,
                             character_options(args->character));
    fmt::print("sampled {} phrase(s) of {} frames (sigma {:g}{}): {}\n", takes.size(), chain.frames, args->sigma,
               chain.frames > model.seq_len()
                   ? fmt::format("; the model's phrases of {} frames chained with generated seams", model.seq_len())
                   : "",
               paths.front());
  });
}

}  // namespace choreo::cli
